#pragma once

#include <cstdint>
#include <limits>
#include <numbers>

namespace krhr::canopen {

// The one table of conversions between drive units and SI. Drive units:
//   position  0x6064  int32 counts (counts_per_turn per motor turn, quadrature included);
//   velocity  0x606C  int32 in 0.001 rpm (the host sets SI unit 0x60A9 = kVelocityUnitMilliRpm);
//   torque    0x6071/0x6077  int16 per mille of the rated torque 0x6076.
// Conversions to drive integers round to nearest and saturate; a NaN becomes 0.

// 0x60A9 value: prefix 10^-3 (0xFD), numerator revolution (0xB4), denominator minute (0x47).
inline constexpr std::uint32_t kVelocityUnitMilliRpm = 0xFDB44700u;
inline constexpr double kRadPerSecondPerMilliRpm = 2.0 * std::numbers::pi / 60.0 / 1000.0;

inline constexpr std::int32_t kEc90FlatCountsPerTurn = 16384;
inline constexpr std::uint32_t kEc90FlatRatedTorque_mNm = 513;

namespace detail {
template <typename Int>
constexpr Int round_saturate(double x) noexcept {
  if (x != x) return 0;  // NaN
  constexpr double lo = static_cast<double>(std::numeric_limits<Int>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<Int>::max());
  if (x <= lo) return std::numeric_limits<Int>::min();
  if (x >= hi) return std::numeric_limits<Int>::max();
  // Round half away from zero, without std::lround (not constexpr in C++20).
  const double r = x >= 0.0 ? x + 0.5 : x - 0.5;
  return static_cast<Int>(r);
}
}  // namespace detail

struct Units {
  std::int32_t counts_per_turn = kEc90FlatCountsPerTurn;
  double rated_torque_Nm = kEc90FlatRatedTorque_mNm * 1e-3;

  [[nodiscard]] constexpr double rad_per_count() const noexcept {
    return 2.0 * std::numbers::pi / static_cast<double>(counts_per_turn);
  }
  [[nodiscard]] constexpr double counts_to_rad(std::int32_t counts) const noexcept {
    return static_cast<double>(counts) * rad_per_count();
  }
  [[nodiscard]] constexpr std::int32_t rad_to_counts(double angle_rad) const noexcept {
    return detail::round_saturate<std::int32_t>(angle_rad / rad_per_count());
  }

  // One per mille of the rated torque, in N m (0.513 mN m for the EC 90 flat).
  [[nodiscard]] constexpr double torque_lsb_Nm() const noexcept { return rated_torque_Nm * 1e-3; }
  [[nodiscard]] constexpr double permille_to_Nm(std::int16_t permille) const noexcept {
    return static_cast<double>(permille) * torque_lsb_Nm();
  }
  [[nodiscard]] constexpr std::int16_t Nm_to_permille(double torque_Nm) const noexcept {
    return detail::round_saturate<std::int16_t>(torque_Nm / torque_lsb_Nm());
  }

  [[nodiscard]] static constexpr double velocity_to_rad_s(std::int32_t milli_rpm) noexcept {
    return static_cast<double>(milli_rpm) * kRadPerSecondPerMilliRpm;
  }
  [[nodiscard]] static constexpr std::int32_t rad_s_to_velocity(double velocity_rad_s) noexcept {
    return detail::round_saturate<std::int32_t>(velocity_rad_s / kRadPerSecondPerMilliRpm);
  }
};

}  // namespace krhr::canopen
