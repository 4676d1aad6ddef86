#pragma once

#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/types.hpp"

// Statics of the platform by virtual power: a wrench w on the platform and joint torques tau
// are equivalent when tau . th_dot = w . t for every motion, i.e. tau = (J^-1 K)^T w.
namespace krhr::kin {

// Wrench on the platform w = [force; moment about the platform origin p], base components
// (N, N m). Its power on the twist t = [p_dot; omega] is w . t.
using Wrench = Vector6d;

// A rigid load carried by the platform (for the controller: its gravity model; for the
// simulation: the platform and jaws).
struct Payload {
  double mass_kg = 0;
  Vector3d com_platform_m = Vector3d::Zero();  // centre of mass in the platform frame
  double gravity_m_s2 = 9.81;                  // along -z_B
};

// tau = (J^-1 K)^T w. Needs `state.forward_velocity_map` of a successful update.
[[nodiscard]] Theta joint_torques_for_wrench(const KinematicsState& state,
                                             const Wrench& wrench) noexcept;

// Gravity on the payload: [0, 0, -m g; c x (0, 0, -m g)] with c = Q com_platform_m.
[[nodiscard]] Wrench gravity_wrench(const Pose& pose, const Payload& payload) noexcept;

// Torques that hold the payload against gravity: -(J^-1 K)^T gravity_wrench.
[[nodiscard]] Theta gravity_compensation_torques(const KinematicsState& state,
                                                 const Payload& payload) noexcept;

}  // namespace krhr::kin
