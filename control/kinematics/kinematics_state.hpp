#pragma once

#include <array>

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/gripper.hpp"
#include "control/kinematics/kin_status.hpp"
#include "control/kinematics/leg_kinematics.hpp"
#include "control/kinematics/platform_jacobians.hpp"
#include "control/kinematics/types.hpp"
#include "control/kinematics/validity.hpp"

namespace krhr::kin {

// The per-cycle workspace: everything the controller, the UI and the logger need about one
// configuration. Preallocated (fixed-size); filled by update_from_joints() or solve_ik().
struct KinematicsState {
  Theta theta = Theta::Zero();
  std::array<LegState, 3> legs{};  // angles, bodies (O, E, F, G, r), leg matrices, margins
  Pose pose;                       // platform pose
  Beta beta = Beta::Zero();
  GripperState gripper;
  PerLeg3d platform_joints{};     // p + Q d_i (base frame), for drawing
  Matrix6d J = Matrix6d::Zero();  // J t = K th_dot
  Matrix69d K = Matrix69d::Zero();
  Matrix6d J_n = Matrix6d::Zero();                     // normalised J of the platform margin
  Matrix69d forward_velocity_map = Matrix69d::Zero();  // J^-1 K: t = map th_dot
  PlatformMargin platform_margin;
  Validity validity;
  bool valid = false;                        // validity.valid()
  KinStatus status = KinStatus::kNotFinite;  // result of the last update

  // FK tracking. While `tracking` is true, update_from_joints() seeds Newton with `pose`.
  bool tracking = false;
  int fk_iterations = 0;       // Newton updates of the accepted FK solution
  bool fk_cold_start = false;  // the accepted solution came from the cold start
};

// Measured joints -> everything: leg FK, platform FK (seeded by the previous pose while
// tracking, else cold start; re-seeded by the cold start when the tracked solution fails or is
// not valid, GEOMETRY.md 5.3), beta, gripper, J, K, J^-1 K, margins, validity.
// On failure `tracking` is cleared so that the next call starts cold.
// To seed explicitly: set state.pose and state.tracking = true before the call.
[[nodiscard]] KinStatus update_from_joints(const Geometry& g, const Theta& theta,
                                           KinematicsState& state) noexcept;

// Pose and redundant angles -> everything (5.2): theta, legs, J, K, J^-1 K, margins, validity.
// Does not touch the FK tracking fields.
[[nodiscard]] KinStatus solve_ik(const Geometry& g, const Pose& pose, const Beta& beta,
                                 KinematicsState& state) noexcept;

// Same, with beta from the gripper map (6.2): opening g, offset o, beta_3.
[[nodiscard]] KinStatus solve_ik_gripper(const Geometry& g, const Pose& pose, double opening_m,
                                         double offset_m, double beta3,
                                         KinematicsState& state) noexcept;

// Forward velocity: t = J^-1 K th_dot, beta_dot of 5.4 (state from a successful update).
void forward_velocity(const Geometry& g, const KinematicsState& state, const Theta& theta_dot,
                      Twist& t, Beta& beta_dot) noexcept;

// beta_dot_i = -((M_i th_dot_i - p_dot - omega x c_i) . (n x a_i)) / l4^2 for a given twist.
void beta_rates(const Geometry& g, const KinematicsState& state, const Theta& theta_dot,
                const Twist& t, Beta& beta_dot) noexcept;

// Inverse velocity (5.4): (t, beta_dot) -> th_dot_i = W_i^-1 J_i r_dot_i.
// kLegSingular if some W_i is singular (theta_dot then 0).
[[nodiscard]] KinStatus inverse_velocity(const Geometry& g, const KinematicsState& state,
                                         const Twist& t, const Beta& beta_dot,
                                         Theta& theta_dot) noexcept;

}  // namespace krhr::kin
