#include "control/sim/sim_drive_encoder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>

namespace krhr::sim {
namespace {

constexpr double kCount = 2.0 * std::numbers::pi / 16384.0;  // rad per count

TEST(SimEncoder, CountsWholeEdgesOfAFixedGridFromPowerUp) {
  SimEncoder e(16384, 0);
  e.power_up(0.25 * kCount);  // inside the first cell
  EXPECT_EQ(e.counts(), 0);
  e.set_position(0.99 * kCount);
  EXPECT_EQ(e.counts(), 0);
  e.set_position(1.01 * kCount);
  EXPECT_EQ(e.counts(), 1);
  e.set_position(-0.01 * kCount);
  EXPECT_EQ(e.counts(), -1);
  e.set_position(2.0 * std::numbers::pi + 0.5 * kCount);
  EXPECT_EQ(e.counts(), 16384) << "one turn";
  e.set_position(-std::numbers::pi + 0.5 * kCount);
  EXPECT_EQ(e.counts(), -8192);
}

TEST(SimEncoder, AddsTheConfiguredOffsetToTheCountsSincePowerUp) {
  SimEncoder e(16384, 100000);
  e.power_up(1.0);
  EXPECT_EQ(e.counts(), 100000);
  e.set_position(1.0 + 0.5 * std::numbers::pi);
  EXPECT_NEAR(e.counts(), 100000 + 4096, 1);
  e.power_up(3.0);
  EXPECT_EQ(e.counts(), 100000) << "power-up restarts the count";
}

TEST(SimEncoder, WrapsLikeAnInt32Counter) {
  SimEncoder e(16384, 2147483647);
  e.power_up(0.5 * kCount);
  e.set_position(1.5 * kCount);
  EXPECT_EQ(e.counts(), -2147483647 - 1);
}

TEST(SimEncoder, LosesTheCountsMissedWhileStuck) {
  SimEncoder e(16384, 0);
  e.power_up(0.5 * kCount);
  e.set_position(10.5 * kCount);
  e.set_stuck(true);
  e.set_position(110.5 * kCount);
  EXPECT_EQ(e.counts(), 10) << "frozen";
  e.set_stuck(false);
  EXPECT_EQ(e.counts(), 10) << "resumes from the frozen value";
  e.set_position(115.5 * kCount);
  EXPECT_EQ(e.counts(), 15);
}

TEST(VelocityUnit, ConvertsRadiansPerSecondToRpmAndMilliRpm) {
  const double one_rpm = 2.0 * std::numbers::pi / 60.0;
  EXPECT_EQ(velocity_in_unit(100.0 * one_rpm, kVelocityUnitRpm), 100);
  EXPECT_EQ(velocity_in_unit(1.0, kVelocityUnitRpm), 10);  // 9.549 rpm rounds to 10
  EXPECT_EQ(velocity_in_unit(1.0, kVelocityUnitMilliRpm), 9549);
  EXPECT_EQ(velocity_in_unit(-1.0, kVelocityUnitMilliRpm), -9549);
  EXPECT_EQ(velocity_in_unit(1.0, 0xFFB44700), 95);   // 0.1 rpm
  EXPECT_EQ(velocity_in_unit(1.0, 0xFEB44700), 955);  // 0.01 rpm
  EXPECT_EQ(velocity_in_unit(1e9, kVelocityUnitMilliRpm), 2147483647) << "saturates";
}

TEST(VelocityUnit, AcceptsOnlyRpmWithDecimalPrefixesDownToMilli) {
  EXPECT_TRUE(is_supported_velocity_unit(0x00B44700));
  EXPECT_TRUE(is_supported_velocity_unit(0xFDB44700));
  EXPECT_FALSE(is_supported_velocity_unit(0xFCB44700));  // 1e-4 rpm
  EXPECT_FALSE(is_supported_velocity_unit(0x01B44700));  // 10 rpm
  EXPECT_FALSE(is_supported_velocity_unit(0x00B40300));  // rev/s
  EXPECT_FALSE(is_supported_velocity_unit(0));
}

TEST(VelocityNoise, IsReproducibleFromItsSeedWithTheConfiguredSpread) {
  VelocityNoise a(0.01, 42);
  VelocityNoise b(0.01, 42);
  VelocityNoise c(0.01, 43);
  double sum = 0.0;
  double sum_sq = 0.0;
  bool differs = false;
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) {
    const double x = a.sample();
    EXPECT_EQ(x, b.sample());
    differs = differs || x != c.sample();
    sum += x;
    sum_sq += x * x;
  }
  EXPECT_TRUE(differs);
  const double mean = sum / kN;
  const double sd = std::sqrt(sum_sq / kN - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4.0 * 0.01 / std::sqrt(kN));
  EXPECT_NEAR(sd, 0.01, 0.0003);
  VelocityNoise none(0.0, 1);
  EXPECT_EQ(none.sample(), 0.0);
}

}  // namespace
}  // namespace krhr::sim
