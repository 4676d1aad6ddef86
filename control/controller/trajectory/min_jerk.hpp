#pragma once

#include <algorithm>

namespace krhr::trajectory {

// The minimum-jerk rest-to-rest profile s(x) = 10x^3 - 15x^4 + 6x^5 on x in [0, 1]: zero
// velocity and acceleration at both ends, so segments start and stop without a jerk step.
struct MinJerk {
  // Peak of ds/dx (at x = 1/2) and of |d2s/dx2| (at x = 1/2 -+ sqrt(3)/6).
  static constexpr double kPeakVelocity = 1.875;
  static constexpr double kPeakAcceleration = 5.773502691896258;

  [[nodiscard]] static constexpr double position(double x) noexcept {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
  }
  [[nodiscard]] static constexpr double velocity(double x) noexcept {
    if (x <= 0.0 || x >= 1.0) return 0.0;
    return 30.0 * x * x * (1.0 - x) * (1.0 - x);
  }
  // The x in [0, 1] with position(x) = s (s clamped to [0, 1]); position() is monotonic.
  [[nodiscard]] static double inverse(double s) noexcept {
    s = std::clamp(s, 0.0, 1.0);
    double lo = 0.0;
    double hi = 1.0;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (position(mid) < s ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

}  // namespace krhr::trajectory
