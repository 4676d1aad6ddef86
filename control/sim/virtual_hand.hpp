#pragma once

#include "control/kinematics/statics.hpp"
#include "control/kinematics/types.hpp"

// The "virtual hand" of the simulation: a wrench on the platform, scripted in tests or dragged
// from the browser.
namespace krhr::sim {

// Force and torque about the platform origin p, base components.
struct HandWrench {
  kin::Vector3d force_N = kin::Vector3d::Zero();
  kin::Vector3d torque_Nm = kin::Vector3d::Zero();

  [[nodiscard]] kin::Wrench as_wrench() const noexcept {
    kin::Wrench w;
    w << force_N, torque_Nm;
    return w;
  }
};

// A spring-damper from the platform to `target`: force = k_lin (p_target - p) - d_lin p_dot,
// torque = k_rot phi - d_rot omega, where phi is the rotation vector of Q_target Q^T (base
// components, |phi| <= pi). Gains in N/m, N s/m, N m/rad, N m s/rad.
[[nodiscard]] HandWrench spring_wrench(const kin::Pose& pose, const kin::Twist& twist,
                                       const kin::Pose& target, double k_lin, double d_lin,
                                       double k_rot, double d_rot) noexcept;

}  // namespace krhr::sim
