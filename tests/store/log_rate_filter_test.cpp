#include "server/store/log_rate_filter.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace krhr::store {
namespace {

int kept(LogRateFilter& filter, int cycles, double rate_hz) {
  int n = 0;
  for (int k = 0; k < cycles; ++k)
    n += filter.keep(static_cast<double>(k) / rate_hz) ? 1 : 0;
  return n;
}

TEST(LogRateFilter, KeepsEveryFourthCycleOf1kHzAt250Hz) {
  LogRateFilter filter(250);
  for (int k = 0; k < 4000; ++k) {
    EXPECT_EQ(filter.keep(static_cast<double>(k) / 1000.0), k % 4 == 0) << "cycle " << k;
  }
}

TEST(LogRateFilter, KeepsOneSamplePerIntervalOfAJitteryClock) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> jitter(-0.0002, 0.0002);
  LogRateFilter filter(100);
  int n = 0;
  for (int k = 0; k < 10000; ++k)
    n += filter.keep(k * 0.001 + jitter(rng)) ? 1 : 0;
  EXPECT_NEAR(n, 1000, 2);
}

TEST(LogRateFilter, KeepsAllWhenTheLogRateIsZeroOrAboveTheSampleRate) {
  LogRateFilter all(0);
  EXPECT_EQ(kept(all, 1000, 1000), 1000);
  LogRateFilter fast(4000);
  EXPECT_EQ(kept(fast, 1000, 1000), 1000);
}

TEST(LogRateFilter, DropsSamplesWithoutAFiniteTime) {
  LogRateFilter filter(0);
  EXPECT_FALSE(filter.keep(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(filter.keep(std::numeric_limits<double>::infinity()));
}

}  // namespace
}  // namespace krhr::store
