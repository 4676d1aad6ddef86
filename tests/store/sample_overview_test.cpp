// The samples' overview buckets: written by the session writer, read by the review queries of
// long ranges instead of every row, with the same result as decimating every row.
#include "server/store/sample_overview.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// `n` samples at 256 Hz (times are exact binary fractions, so bucket edges are exact), with a
// one-sample spike of p_x every 997 rows.
std::vector<rt::Sample> samples_256hz(std::size_t n) {
  std::vector<rt::Sample> out;
  for (std::size_t k = 0; k < n; ++k) {
    rt::Sample s = test::synthetic_sample(k, static_cast<double>(k) / 256.0);
    if (k % 997 == 500) s.p_m[0] = (k % 2 == 0 ? 1.0 : -1.0) * (10.0 + static_cast<double>(k));
    out.push_back(s);
  }
  return out;
}

void expect_same(const SampleSeries& a, const SampleSeries& b) {
  ASSERT_EQ(a.t, b.t);
  ASSERT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.source_rows, b.source_rows);
  EXPECT_EQ(a.decimated, b.decimated);
  ASSERT_EQ(a.columns.size(), b.columns.size());
  for (std::size_t c = 0; c < a.columns.size(); ++c) {
    EXPECT_EQ(a.columns[c].name, b.columns[c].name);
    ASSERT_EQ(a.columns[c].values.size(), b.columns[c].values.size()) << a.columns[c].name;
    for (std::size_t i = 0; i < a.columns[c].values.size(); ++i) {
      ASSERT_EQ(a.columns[c].values[i], b.columns[c].values[i])
          << a.columns[c].name << " at point " << i;
    }
  }
}

class SampleOverviewTest : public ::testing::Test {
 protected:
  SampleOverviewTest() : store_(folder_.file("overview.db")) {
    id_ = store_.begin_session("v", "{}", 256);
  }
  std::int64_t buckets() {
    return store_.database().query_int("SELECT COUNT(*) FROM sample_overview WHERE session_id = " +
                                       std::to_string(id_));
  }
  test::TempFolder folder_;
  SessionStore store_;
  std::int64_t id_ = 0;
};

TEST(OverviewBucket, TheExtremesBlobRoundTrips) {
  OverviewBuilder builder;
  std::vector<OverviewBucket> done;
  for (std::uint64_t k = 0; k < 200; ++k)
    builder.add(test::synthetic_sample(k, static_cast<double>(k) / 256.0), done);
  ASSERT_EQ(done.size(), 3u);  // 64 rows per 0.25 s bucket; the fourth is still open
  ASSERT_TRUE(builder.open().has_value());
  EXPECT_EQ(builder.open()->rows, 200 - 3 * 64);
  const OverviewBucket& b = done[1];
  EXPECT_EQ(b.bucket, 1);
  EXPECT_EQ(b.rows, 64);
  EXPECT_EQ(b.t_first, 64 / 256.0);
  EXPECT_EQ(b.t_last, 127 / 256.0);
  OverviewBucket back;
  ASSERT_TRUE(back.decode_extremes(b.encode_extremes()));
  EXPECT_EQ(back.min, b.min);
  EXPECT_EQ(back.max, b.max);
  EXPECT_EQ(back.min_first, b.min_first);
  EXPECT_FALSE(back.decode_extremes("short"));
  // Brute force over the bucket's rows: the extremes of p_x and which came first.
  double lo = kInf, hi = -kInf;
  std::size_t lo_at = 0, hi_at = 0;
  for (std::uint64_t k = 64; k < 128; ++k) {
    const double v = test::synthetic_sample(k, 0).p_m[0];
    if (v < lo) lo = v, lo_at = k;
    if (v > hi) hi = v, hi_at = k;
  }
  const std::size_t px = 27;  // p_x in kValueColumns
  ASSERT_EQ(kValueColumns[px], "p_x");
  EXPECT_EQ(b.min[px], lo);
  EXPECT_EQ(b.max[px], hi);
  EXPECT_EQ(b.min_first[px], lo_at <= hi_at);
}

TEST_F(SampleOverviewTest, AWholeSessionFromTheBucketsEqualsDecimatingEveryRow) {
  // 20 s at 256 Hz: 80 buckets of 64 rows and the last row alone; 20 output buckets of 1 s,
  // whose edges are bucket edges.
  const auto samples = samples_256hz(20 * 256 + 1);
  test::write_session_data(store_.path(), id_, samples);
  EXPECT_EQ(buckets(), 81);
  const SampleSeries fast = store_.samples(id_, -kInf, kInf, {}, 40);
  // The buckets are what was read: a damaged one is reported.
  store_.database().exec("UPDATE sample_overview SET extremes = x'00' WHERE bucket = 7");
  EXPECT_THROW((void)store_.samples(id_, -kInf, kInf, {}, 40), StoreError);
  // Without buckets (a session recorded before them) every row is read: the same series.
  store_.database().exec("DELETE FROM sample_overview");
  const SampleSeries rows = store_.samples(id_, -kInf, kInf, {}, 40);
  expect_same(fast, rows);
  EXPECT_TRUE(fast.decimated);
  EXPECT_EQ(fast.source_rows, samples.size());
  EXPECT_EQ(fast.t.size(), 40u);
}

TEST_F(SampleOverviewTest, ARangeReadsItsEdgesRowByRowAndKeepsEverySpike) {
  const auto samples = samples_256hz(60 * 256);
  test::write_session_data(store_.path(), id_, samples);
  const double from = 3.1, to = 47.7;  // not on bucket edges
  const SampleSeries fast =
      store_.samples(id_, from, to, std::vector<std::string>{"p", "mode"}, 100);
  std::size_t in_range = 0;
  double lo = kInf, hi = -kInf;
  for (const rt::Sample& s : samples) {
    if (s.t_s < from || s.t_s > to) continue;
    ++in_range;
    lo = std::min(lo, s.p_m[0]);
    hi = std::max(hi, s.p_m[0]);
  }
  EXPECT_EQ(fast.source_rows, in_range);
  EXPECT_LE(fast.t.size(), 100u);
  EXPECT_GE(fast.t.front(), from);
  EXPECT_LE(fast.t.back(), to);
  EXPECT_EQ(fast.t.front(), std::ceil(from * 256) / 256);  // the first row of the range
  const auto& px = fast.columns[0].values;
  EXPECT_EQ(*std::min_element(px.begin(), px.end()), lo);
  EXPECT_EQ(*std::max_element(px.begin(), px.end()), hi);
  for (const rt::Sample& s : samples) {
    if (s.t_s >= from && s.t_s <= to && std::abs(s.p_m[0]) >= 10) {
      EXPECT_NE(std::find(px.begin(), px.end(), s.p_m[0]), px.end()) << "spike at " << s.t_s;
    }
  }
  EXPECT_TRUE(std::is_sorted(fast.t.begin(), fast.t.end()));
  EXPECT_EQ(fast.mode.size(), fast.t.size());
}

TEST_F(SampleOverviewTest, ARunningSessionCountsTheRowsOfItsOpenBucketOnce) {
  const auto samples = samples_256hz(40 * 256);
  rt::SpscRing<rt::Sample> ring(samples.size() + 1);
  rt::SpscRing<rt::Event> events(4);
  SessionWriter writer(store_.path(), id_, ring, events, {.log_hz = 0});
  // Two batches that end in the middle of a bucket.
  const std::size_t half = 20 * 256 + 30;
  for (std::size_t k = 0; k < half; ++k)
    (void)ring.push(samples[k]);
  writer.write_batch();
  const SampleSeries first = store_.samples(id_, -kInf, kInf, {}, 40);
  EXPECT_EQ(first.source_rows, half);
  EXPECT_EQ(first.t.back(), samples[half - 1].t_s);
  for (std::size_t k = half; k < samples.size(); ++k)
    (void)ring.push(samples[k]);
  writer.write_batch();
  const SampleSeries all = store_.samples(id_, -kInf, kInf, {}, 40);
  EXPECT_EQ(all.source_rows, samples.size());
  EXPECT_EQ(all.t.back(), samples.back().t_s);
  EXPECT_EQ(buckets(), 160);
  writer.stop();
}

}  // namespace
}  // namespace krhr::store
