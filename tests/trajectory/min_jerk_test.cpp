#include "control/controller/trajectory/min_jerk.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using krhr::trajectory::MinJerk;

TEST(MinJerk, StartsAndEndsAtRest) {
  EXPECT_DOUBLE_EQ(MinJerk::position(0), 0);
  EXPECT_DOUBLE_EQ(MinJerk::position(1), 1);
  EXPECT_DOUBLE_EQ(MinJerk::velocity(0), 0);
  EXPECT_DOUBLE_EQ(MinJerk::velocity(1), 0);
  EXPECT_DOUBLE_EQ(MinJerk::position(-1), 0);
  EXPECT_DOUBLE_EQ(MinJerk::position(2), 1);
}

TEST(MinJerk, VelocityIsTheDerivativeAndPeaksMatchTheConstants) {
  const double h = 1e-6;
  double peak_v = 0;
  double peak_a = 0;
  for (int i = 1; i < 1000; ++i) {
    const double x = i / 1000.0;
    const double fd = (MinJerk::position(x + h) - MinJerk::position(x - h)) / (2 * h);
    EXPECT_NEAR(MinJerk::velocity(x), fd, 1e-6);
    peak_v = std::max(peak_v, MinJerk::velocity(x));
    const double a = (MinJerk::velocity(x + h) - MinJerk::velocity(x - h)) / (2 * h);
    peak_a = std::max(peak_a, std::abs(a));
  }
  EXPECT_NEAR(peak_v, MinJerk::kPeakVelocity, 1e-4);
  EXPECT_NEAR(peak_a, MinJerk::kPeakAcceleration, 1e-3);
}

TEST(MinJerk, InverseRoundTrips) {
  for (double s : {0.0, 0.01, 0.25, 0.5, 0.9, 0.999, 1.0}) {
    EXPECT_NEAR(MinJerk::position(MinJerk::inverse(s)), s, 1e-12);
  }
}

}  // namespace
