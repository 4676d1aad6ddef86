// SessionStore::read_samples: pages from a cursor give every sample of the range exactly once,
// in time order (equal times in insertion order), whole and with their values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "server/store/sample_columns.hpp"
#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class SamplePagesTest : public ::testing::Test {
 protected:
  SamplePagesTest() : store_(folder_.file("pages.db")) {
    id_ = store_.begin_session("v", "{}", 1000);
  }
  std::vector<rt::Sample> read_all(double from_t, double to_t, std::size_t page) {
    SampleCursor cursor;
    std::vector<rt::Sample> out;
    while (store_.read_samples(id_, from_t, to_t, cursor, page, out) == page) {
    }
    return out;
  }
  test::TempFolder folder_;
  SessionStore store_;
  std::int64_t id_ = 0;
};

TEST_F(SamplePagesTest, PagesOfAnySizeGiveEverySampleOnceInOrderWithItsValues) {
  auto samples = test::synthetic_samples(1000, 1000);
  // Equal times (a stalled loop logs none, but a clock may repeat): kept in insertion order.
  samples[500].t_s = samples[499].t_s;
  samples[501].t_s = samples[499].t_s;
  samples[10].theta_rad[3] = std::nan("");
  test::write_session_data(store_.path(), id_, samples);
  for (const std::size_t page : {1u, 7u, 512u, 5000u}) {
    const auto got = read_all(-kInf, kInf, page);
    ASSERT_EQ(got.size(), samples.size()) << "page " << page;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      ASSERT_EQ(got[k].seq, samples[k].seq) << "page " << page << ", row " << k;
      ASSERT_EQ(got[k].t_s, samples[k].t_s);
      ASSERT_EQ(got[k].mode, samples[k].mode);
      const SampleValues a = sample_values(got[k]), b = sample_values(samples[k]);
      for (std::size_t c = 0; c < a.size(); ++c) {
        ASSERT_TRUE(a[c] == b[c] || (std::isnan(a[c]) && std::isnan(b[c]))) << k << " " << c;
      }
    }
  }
}

TEST_F(SamplePagesTest, TheRangeIsInclusiveAndOtherSessionsAreNotRead) {
  test::write_session_data(store_.path(), id_, test::synthetic_samples(100, 1000));
  store_.end_session(id_, EndReason::kStopped);
  const std::int64_t other = store_.begin_session("v", "{}", 1000);
  test::write_session_data(store_.path(), other, test::synthetic_samples(100, 1000));
  const auto got = read_all(0.010, 0.020, 3);
  ASSERT_EQ(got.size(), 11u);
  EXPECT_EQ(got.front().seq, 10u);
  EXPECT_EQ(got.back().seq, 20u);
}

TEST_F(SamplePagesTest, ABadRangeIsABadRequest) {
  SampleCursor cursor;
  std::vector<rt::Sample> out;
  EXPECT_THROW((void)store_.read_samples(id_, 2, 1, cursor, 10, out), BadRequestError);
  EXPECT_THROW((void)store_.read_samples(id_, std::nan(""), 1, cursor, 10, out), BadRequestError);
}

}  // namespace
}  // namespace krhr::store
