#include "control/canopen/units.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <numbers>

namespace krhr::canopen {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr Units kEc90{};

// Hand values: 16384 counts per turn; 1 per mille = 0.513 mN m; 1 unit = 0.001 rpm.
static_assert(kEc90.counts_to_rad(16384) == 2 * kPi);
static_assert(kEc90.rad_to_counts(kPi / 2) == 4096);
static_assert(kEc90.Nm_to_permille(0.513) == 1000);

TEST(Units, CountsToRadiansMatchHandValues) {
  EXPECT_DOUBLE_EQ(kEc90.counts_to_rad(0), 0.0);
  EXPECT_DOUBLE_EQ(kEc90.counts_to_rad(4096), kPi / 2);
  EXPECT_DOUBLE_EQ(kEc90.counts_to_rad(-8192), -kPi);
  EXPECT_DOUBLE_EQ(kEc90.counts_to_rad(1), 2 * kPi / 16384);  // 383.5 urad per count
  EXPECT_NEAR(kEc90.counts_to_rad(1), 3.8349519697141e-4, 1e-15);
}

TEST(Units, RadiansToCountsRoundToTheNearestCount) {
  EXPECT_EQ(kEc90.rad_to_counts(kPi), 8192);
  EXPECT_EQ(kEc90.rad_to_counts(-kPi / 2), -4096);
  const double lsb = 2 * kPi / 16384;
  EXPECT_EQ(kEc90.rad_to_counts(10.4 * lsb), 10);
  EXPECT_EQ(kEc90.rad_to_counts(10.6 * lsb), 11);
  EXPECT_EQ(kEc90.rad_to_counts(-10.6 * lsb), -11);
}

TEST(Units, CountsSurviveTheRoundTripThroughRadians) {
  for (std::int32_t c : {0, 1, -1, 4095, 16384, -16385, 123456789, -987654321}) {
    EXPECT_EQ(kEc90.rad_to_counts(kEc90.counts_to_rad(c)), c) << c;
  }
}

TEST(Units, RadiansSurviveTheRoundTripWithinHalfACount) {
  const double lsb = kEc90.rad_per_count();
  for (double a : {0.0, 0.1, -0.1, 1.2219305, -2.9, 100.0}) {
    EXPECT_NEAR(kEc90.counts_to_rad(kEc90.rad_to_counts(a)), a, 0.5 * lsb) << a;
  }
}

TEST(Units, PerMilleToNewtonMetresUsesTheRatedTorque) {
  EXPECT_DOUBLE_EQ(kEc90.permille_to_Nm(1000), 0.513);
  EXPECT_DOUBLE_EQ(kEc90.permille_to_Nm(1), 0.000513);
  EXPECT_DOUBLE_EQ(kEc90.permille_to_Nm(-2008), -1.030104);  // about the peak torque
  EXPECT_DOUBLE_EQ(kEc90.torque_lsb_Nm(), 0.000513);
}

TEST(Units, NewtonMetresToPerMilleRoundsAndSaturates) {
  EXPECT_EQ(kEc90.Nm_to_permille(1.03), 2008);     // 2007.8 -> 2008
  EXPECT_EQ(kEc90.Nm_to_permille(-0.2565), -500);  // exactly -500
  EXPECT_EQ(kEc90.Nm_to_permille(0.000256), 0);    // below half an LSB
  EXPECT_EQ(kEc90.Nm_to_permille(0.000257), 1);
  EXPECT_EQ(kEc90.Nm_to_permille(1e6), std::numeric_limits<std::int16_t>::max());
  EXPECT_EQ(kEc90.Nm_to_permille(-1e6), std::numeric_limits<std::int16_t>::min());
  EXPECT_EQ(kEc90.Nm_to_permille(std::numeric_limits<double>::quiet_NaN()), 0);
}

TEST(Units, TorqueSurvivesTheRoundTripBothWays) {
  for (std::int16_t p : {0, 1, -1, 999, -2008, 2008, 32767, -32768}) {
    EXPECT_EQ(kEc90.Nm_to_permille(kEc90.permille_to_Nm(p)), p) << p;
  }
  for (double t : {0.0, 0.25, -0.7, 1.0}) {
    EXPECT_NEAR(kEc90.permille_to_Nm(kEc90.Nm_to_permille(t)), t, 0.5 * 0.000513) << t;
  }
}

TEST(Units, DriveVelocityUnitIsOneThousandthRpm) {
  // 60 rpm = 1 turn/s = 2 pi rad/s = 60000 units.
  EXPECT_DOUBLE_EQ(Units::velocity_to_rad_s(60000), 2 * kPi);
  EXPECT_DOUBLE_EQ(Units::velocity_to_rad_s(-1), -2 * kPi / 60000.0);
  EXPECT_EQ(Units::rad_s_to_velocity(2 * kPi), 60000);
  EXPECT_EQ(Units::rad_s_to_velocity(1.0), 9549);  // 9549.297 units per rad/s
  EXPECT_EQ(kVelocityUnitMilliRpm, 0xFDB44700u);
}

TEST(Units, VelocitySurvivesTheRoundTripBothWays) {
  for (std::int32_t v : {0, 1, -1, 9549, -600000, 2'000'000'000}) {
    EXPECT_EQ(Units::rad_s_to_velocity(Units::velocity_to_rad_s(v)), v) << v;
  }
  for (double w : {0.0, 0.001, -3.3, 50.0}) {
    EXPECT_NEAR(Units::velocity_to_rad_s(Units::rad_s_to_velocity(w)), w,
                0.5 * kRadPerSecondPerMilliRpm)
        << w;
  }
}

TEST(Units, OtherEncodersAndMotorsScaleAccordingly) {
  constexpr Units u{4000, 2.0};
  EXPECT_DOUBLE_EQ(u.counts_to_rad(1000), kPi / 2);
  EXPECT_DOUBLE_EQ(u.permille_to_Nm(500), 1.0);
  EXPECT_EQ(u.Nm_to_permille(-1.0), -500);
}

}  // namespace
}  // namespace krhr::canopen
