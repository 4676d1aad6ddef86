#include "control/controller/beta3_policy.hpp"

#include <algorithm>
#include <cmath>

#include "control/kinematics/angles.hpp"
#include "control/kinematics/platform_jacobians.hpp"

namespace krhr::controller {

double Beta3Policy::update(const kin::Geometry& g, bool max_margin, double constant_target,
                           double rate_rad_s, double dt_s, double beta1, double beta2) noexcept {
  const double step = rate_rad_s * dt_s;
  if (!max_margin) {
    // Approach the constant at the same rate so that a mode switch never jumps.
    const double error = kin::wrap_angle(constant_target - target_);
    target_ = kin::wrap_angle(target_ + std::clamp(error, -step, step));
    return target_;
  }
  auto margin = [&](double b3) {
    return kin::platform_margin_from_beta(g, kin::Beta(beta1, beta2, b3)).inv_cond;
  };
  const double here = margin(target_);
  const double up = margin(target_ + step);
  const double down = margin(target_ - step);
  if (up > here && up >= down) {
    target_ = kin::wrap_angle(target_ + step);
  } else if (down > here) {
    target_ = kin::wrap_angle(target_ - step);
  }
  return target_;
}

}  // namespace krhr::controller
