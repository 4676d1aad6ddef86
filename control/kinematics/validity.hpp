#pragma once

#include <array>

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/leg_kinematics.hpp"
#include "control/kinematics/platform_jacobians.hpp"
#include "control/kinematics/types.hpp"

namespace krhr::kin {

// The valid-configuration test of GEOMETRY.md section 8, check by check.
struct Validity {
  bool limits_ok = false;       // joint limits of every leg
  bool branch_ok = false;       // branch signature of every leg
  bool leg_margins_ok = false;  // I1 >= thr_leg_I1, min(I2, I3) >= thr_leg_I23, II >= thr_leg_II
  bool swing_ok = false;        // |wrap(beta_j - beta_nom_j)| <= beta_swing, j = 1, 2
  bool platform_ok = false;     // platform inv_cond >= thr_plat_II
  [[nodiscard]] bool valid() const noexcept {
    return limits_ok && branch_ok && leg_margins_ok && swing_ok && platform_ok;
  }
};

// Assumes the legs' angles/points were computed successfully (IK or FK succeeded).
[[nodiscard]] Validity evaluate_validity(const Geometry& g, const std::array<LegState, 3>& legs,
                                         const Beta& beta, const PlatformMargin& margin) noexcept;

}  // namespace krhr::kin
