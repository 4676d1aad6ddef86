#include "control/rt/timing_stats.hpp"

#include <gtest/gtest.h>

namespace {

TEST(MicrosHistogram, ReportsMinMeanMaxOfWhatItSaw) {
  krhr::rt::MicrosHistogram h;
  for (double v : {10.0, 20.0, 30.0, 40.0})
    h.add(v);
  EXPECT_DOUBLE_EQ(h.min_us(), 10.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 40.0);
  EXPECT_DOUBLE_EQ(h.mean_us(), 25.0);
  EXPECT_EQ(h.count(), 4u);
}

TEST(MicrosHistogram, FindsTheNinetyNinthPercentileToOneBin) {
  krhr::rt::MicrosHistogram h;
  for (int i = 0; i < 990; ++i)
    h.add(12.0);  // bin [10, 15)
  for (int i = 0; i < 10; ++i)
    h.add(812.0);  // bin [810, 815)
  EXPECT_DOUBLE_EQ(h.quantile_us(0.99), 15.0);
  EXPECT_DOUBLE_EQ(h.quantile_us(0.999), 812.0);  // capped at the observed max
  EXPECT_DOUBLE_EQ(h.quantile_us(1.0), 812.0);
}

TEST(MicrosHistogram, PutsHugeValuesInTheLastBinAndKeepsTheExactMax) {
  krhr::rt::MicrosHistogram h;
  h.add(1e6);
  EXPECT_EQ(h.bins().back(), 1u);
  EXPECT_DOUBLE_EQ(h.max_us(), 1e6);
}

}  // namespace
