#pragma once

#include <cmath>
#include <numbers>

namespace krhr::kin {

// Maps an angle to (-pi, pi]. Angles already in that interval are returned unchanged.
[[nodiscard]] inline double wrap_angle(double a) noexcept {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double w = std::remainder(a, kTwoPi);
  if (w <= -std::numbers::pi) w += kTwoPi;
  return w;
}

[[nodiscard]] constexpr double deg_to_rad(double deg) noexcept {
  return deg * (std::numbers::pi / 180.0);
}

}  // namespace krhr::kin
