#include "control/kinematics/gripper.hpp"

#include "control/kinematics/angles.hpp"

namespace krhr::kin {

GripperState gripper_from_beta(const Geometry& g, const Beta& beta) noexcept {
  const double delta1 = g.grip_rho * wrap_angle(beta[0] - g.beta_nom[0]);
  const double delta2 = -g.grip_rho * wrap_angle(beta[1] - g.beta_nom[1]);
  return {g.grip_g0 + delta1 + delta2, 0.5 * (delta1 - delta2)};
}

Beta beta_from_gripper(const Geometry& g, double opening_m, double offset_m,
                       double beta3) noexcept {
  const double delta1 = 0.5 * (opening_m - g.grip_g0) + offset_m;
  const double delta2 = 0.5 * (opening_m - g.grip_g0) - offset_m;
  return {g.beta_nom[0] + delta1 / g.grip_rho, g.beta_nom[1] - delta2 / g.grip_rho, beta3};
}

GripperState gripper_rates_from_beta_rates(const Geometry& g, const Beta& beta_dot) noexcept {
  return {g.grip_rho * (beta_dot[0] - beta_dot[1]), 0.5 * g.grip_rho * (beta_dot[0] + beta_dot[1])};
}

Beta beta_rates_from_gripper_rates(const Geometry& g, double opening_rate_m_s,
                                   double offset_rate_m_s, double beta3_rate) noexcept {
  const double delta1_dot = 0.5 * opening_rate_m_s + offset_rate_m_s;
  const double delta2_dot = 0.5 * opening_rate_m_s - offset_rate_m_s;
  return {delta1_dot / g.grip_rho, -delta2_dot / g.grip_rho, beta3_rate};
}

}  // namespace krhr::kin
