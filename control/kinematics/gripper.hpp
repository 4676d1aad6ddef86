#pragma once

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/types.hpp"

namespace krhr::kin {

// Gripper state of the linear transmission of GEOMETRY.md 6.2.
struct GripperState {
  double opening_m = 0;  // g
  double offset_m = 0;   // o, jaw centre shift, + towards jaw 1
};

// (beta_1, beta_2) -> (g, o).
[[nodiscard]] GripperState gripper_from_beta(const Geometry& g, const Beta& beta) noexcept;

// (g, o, beta_3) -> beta.
[[nodiscard]] Beta beta_from_gripper(const Geometry& g, double opening_m, double offset_m,
                                     double beta3) noexcept;

// (beta_dot_1, beta_dot_2) -> (g_dot, o_dot).
[[nodiscard]] GripperState gripper_rates_from_beta_rates(const Geometry& g,
                                                         const Beta& beta_dot) noexcept;

// (g_dot, o_dot, beta_dot_3) -> beta_dot.
[[nodiscard]] Beta beta_rates_from_gripper_rates(const Geometry& g, double opening_rate_m_s,
                                                 double offset_rate_m_s,
                                                 double beta3_rate) noexcept;

}  // namespace krhr::kin
