#pragma once

#include <array>

#include "control/kinematics/statics.hpp"
#include "control/kinematics/types.hpp"

namespace krhr::sim {

// Physical parameters of the simulated robot (DESIGN.md section 4). The legs are counterbalanced,
// so gravity acts only on the platform; each leg link is lumped into an inertia on its joint.
struct RobotDynamicsParams {
  double platform_mass_kg = 0.3;                                   // platform without the jaws
  kin::Vector3d platform_com_m = kin::Vector3d(0.01, 0.0, -0.01);  // platform frame
  kin::Vector3d platform_inertia_kgm2 = kin::Vector3d(8e-4, 8e-4, 1.2e-3);  // about the COM, diag
  // Each jaw is a point mass at the platform COM (carried rigidly, and it adds gravity) that
  // also slides along y' with the gripper (its sliding kinetic energy is modelled).
  double jaw_mass_kg = 0.05;
  double rotor_inertia_kgm2 = 3.06e-4;                           // every joint
  std::array<double, 3> link_inertia_kgm2 = {2e-3, 6e-4, 2e-4};  // th_i1, th_i2, th_i3
  double viscous_Nms = 2e-3;                                     // per joint, N m s/rad
  double coulomb_Nm = 5e-3;                                      // per joint
  double coulomb_smoothing_rad_s = 0.01;  // Coulomb = coulomb_Nm tanh(th_dot / this)
  double gravity_m_s2 = 9.81;
  int substeps = 4;  // fixed integration sub-steps per step() call
  // The virtual hand pushes at most this hard (a person guiding a small platform by hand; the
  // spring of a browser drag would otherwise grow with the distance dragged).
  double hand_max_force_N = 30.0;
  double hand_max_torque_Nm = 3.0;

  // Mass of the rigid body: platform and both jaws.
  [[nodiscard]] double rigid_mass_kg() const noexcept {
    return platform_mass_kg + 2.0 * jaw_mass_kg;
  }

  // The rigid body as a payload for the statics formulas.
  [[nodiscard]] kin::Payload rigid_payload() const noexcept {
    return {rigid_mass_kg(), platform_com_m, gravity_m_s2};
  }

  // Rotor plus lumped link inertia of joint k (0..8, th_11, th_12, ...).
  [[nodiscard]] double joint_inertia_kgm2(int k) const noexcept {
    return rotor_inertia_kgm2 + link_inertia_kgm2[static_cast<std::size_t>(k % 3)];
  }
};

}  // namespace krhr::sim
