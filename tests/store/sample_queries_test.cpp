#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

class SampleQueriesTest : public ::testing::Test {
 protected:
  SampleQueriesTest() : store_(folder_.file("queries.db")) {
    id_ = store_.begin_session("v", "{}", 1000);
  }
  test::TempFolder folder_;
  SessionStore store_;
  std::int64_t id_ = 0;
};

TEST_F(SampleQueriesTest, DecimationKeepsTheMinAndMaxOfEveryBucketSoSpikesSurvive) {
  // 10 s at 1 kHz of a slow wave with single-sample spikes up and down at seeded places.
  std::vector<rt::Sample> samples = test::synthetic_samples(10000, 1000);
  // At most one spike per bucket of 100 samples, away from the bucket edges.
  std::vector<std::size_t> buckets_with_spike(100);
  for (std::size_t b = 0; b < buckets_with_spike.size(); ++b)
    buckets_with_spike[b] = b;
  std::mt19937 rng(7);
  std::shuffle(buckets_with_spike.begin(), buckets_with_spike.end(), rng);
  std::uniform_int_distribution<std::size_t> offset(10, 89);
  std::vector<double> spikes;
  for (int i = 0; i < 40; ++i) {
    const double spike = (i % 2 == 0 ? 1.0 : -1.0) * (5.0 + i);
    samples[100 * buckets_with_spike[static_cast<std::size_t>(i)] + offset(rng)].p_m[0] = spike;
    spikes.push_back(spike);
  }
  for (auto& s : samples) {
    if (std::abs(s.p_m[0]) < 5.0) s.p_m[0] = 0.1 * std::sin(s.t_s);
  }
  test::write_session_data(store_.path(), id_, samples);

  const std::size_t buckets = 100;
  const SampleSeries series = store_.samples(id_, -std::numeric_limits<double>::infinity(),
                                             std::numeric_limits<double>::infinity(),
                                             std::vector<std::string>{"p"}, 2 * buckets);
  EXPECT_TRUE(series.decimated);
  EXPECT_EQ(series.source_rows, samples.size());
  ASSERT_EQ(series.t.size(), 2 * buckets);
  const auto& px = series.columns[0].values;
  for (double spike : spikes) {
    EXPECT_NE(std::find(px.begin(), px.end(), spike), px.end()) << "spike " << spike << " lost";
  }
  // Brute force: the extremes of each 0.09999 s bucket, in time order.
  const double width = (samples.back().t_s - samples.front().t_s) / buckets;
  for (std::size_t b = 0; b < buckets; ++b) {
    std::size_t min_at = 0, max_at = 0;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const auto bucket = std::min(buckets - 1, static_cast<std::size_t>(samples[k].t_s / width));
      if (bucket != b) continue;
      if (samples[k].p_m[0] < lo) lo = samples[k].p_m[0], min_at = k;
      if (samples[k].p_m[0] > hi) hi = samples[k].p_m[0], max_at = k;
    }
    EXPECT_EQ(px[2 * b], min_at <= max_at ? lo : hi) << "bucket " << b;
    EXPECT_EQ(px[2 * b + 1], min_at <= max_at ? hi : lo) << "bucket " << b;
  }
  EXPECT_TRUE(std::is_sorted(series.t.begin(), series.t.end()));
}

TEST_F(SampleQueriesTest, FewerRowsThanMaxPointsComeBackUnchanged) {
  test::write_session_data(store_.path(), id_, test::synthetic_samples(3000, 1000));
  const SampleSeries series =
      store_.samples(id_, 1.0, 2.0, std::vector<std::string>{"theta", "mode"}, 5000);
  EXPECT_FALSE(series.decimated);
  ASSERT_EQ(series.t.size(), 1001u);  // 1.000 s to 2.000 s inclusive
  EXPECT_EQ(series.t.front(), 1.0);
  EXPECT_EQ(series.t.back(), 2.0);
  ASSERT_EQ(series.columns.size(), 9u);
  EXPECT_EQ(series.columns[0].name, "theta_1");
  EXPECT_EQ(series.columns[0].unit, "rad");
  ASSERT_EQ(series.mode.size(), series.t.size());
  const rt::Sample want = test::synthetic_sample(1500, 1.5);
  EXPECT_EQ(series.columns[4].values[500], want.theta_rad[4]);
  EXPECT_EQ(series.mode[500], controller::to_string(want.mode));
}

TEST_F(SampleQueriesTest, NoFieldsMeansEveryGroup) {
  test::write_session_data(store_.path(), id_, test::synthetic_samples(10, 1000));
  const SampleSeries series = store_.samples(id_, 0, 1, {}, 0);
  EXPECT_EQ(series.columns.size(), kValueColumns.size());
  EXPECT_EQ(series.mode.size(), 10u);
  EXPECT_EQ(series.columns[0].values[3], test::synthetic_sample(3, 0.003).p_m[0]);
}

TEST_F(SampleQueriesTest, AnEmptyRangeGivesNoRows) {
  test::write_session_data(store_.path(), id_, test::synthetic_samples(10, 1000));
  const SampleSeries series = store_.samples(id_, 5, 6, std::vector<std::string>{"p"}, 100);
  EXPECT_EQ(series.source_rows, 0u);
  EXPECT_TRUE(series.t.empty());
  EXPECT_TRUE(series.columns[0].values.empty());
}

TEST_F(SampleQueriesTest, AnUnknownFieldIsABadRequestNamingItAndTheAllowedOnes) {
  try {
    (void)store_.samples(id_, 0, 1, std::vector<std::string>{"p", "velocity"}, 0);
    FAIL() << "accepted the field 'velocity'";
  } catch (const BadRequestError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'velocity'"), std::string::npos) << message;
    EXPECT_NE(message.find("p, q, theta, theta_dot, torque, gripper, beta, margins, timing, mode"),
              std::string::npos)
        << message;
  }
}

TEST_F(SampleQueriesTest, BadRangesAreBadRequests) {
  const std::vector<std::string> p{"p"};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)store_.samples(id_, 2.0, 1.0, p, 0), BadRequestError);
  EXPECT_THROW((void)store_.samples(id_, nan, 1.0, p, 0), BadRequestError);
  EXPECT_THROW((void)store_.samples(id_, 0.0, nan, p, 0), BadRequestError);
  EXPECT_THROW((void)store_.samples(id_, 0.0, 1.0, p, 1), BadRequestError);
  try {
    (void)store_.samples(id_, 2.0, 1.0, p, 0);
  } catch (const BadRequestError& e) {
    EXPECT_NE(std::string(e.what()).find("after"), std::string::npos) << e.what();
  }
}

TEST_F(SampleQueriesTest, AnUnknownSessionIsNotFound) {
  try {
    (void)store_.samples(id_ + 1, 0, 1, std::vector<std::string>{"p"}, 0);
    FAIL() << "found session " << id_ + 1;
  } catch (const NotFoundError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(id_ + 1)), std::string::npos);
  }
  // NotFoundError and BadRequestError are distinct types for the 404 / 400 mapping.
  EXPECT_THROW((void)store_.samples(id_ + 1, 0, 1, {}, 0), NotFoundError);
}

}  // namespace
}  // namespace krhr::store
