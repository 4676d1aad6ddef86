#pragma once

#include <Eigen/Core>

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/types.hpp"
#include "control/sim/robot_dynamics_params.hpp"

// The terms of the equations of motion in the nine joint angles (Kane / virtual power):
//   M(th) th_ddot = tau - friction + G^T (w - M_b (G_dot th_dot) - bias)
// with the body velocities v = G th_dot = [t (6); s_1; s_2]: the platform twist and the slide
// rates of the two jaws. All functions need a KinematicsState of a successful update.
namespace krhr::sim {

using Vector8d = Eigen::Matrix<double, 8, 1>;
using Matrix8d = Eigen::Matrix<double, 8, 8>;
using Matrix89d = Eigen::Matrix<double, 8, 9>;

// v = [J^-1 K th_dot; rho beta_dot_1; -rho beta_dot_2] (jaw signs as in the gripper map).
void body_velocities(const kin::Geometry& g, const kin::KinematicsState& state,
                     const kin::Theta& theta_dot, Vector8d& v) noexcept;

// G, column k = body_velocities of the unit joint rate e_k.
void body_velocity_jacobian(const kin::Geometry& g, const kin::KinematicsState& state,
                            Matrix89d& G) noexcept;

// Spatial inertia of the rigid body (platform and jaws) about the platform origin, base
// components: [[m I, -m [c]x], [m [c]x, I_o]], c = Q c_body, I_o = Q I_c Q^T + m [c]x^T [c]x.
[[nodiscard]] kin::Matrix6d platform_spatial_inertia(const kin::Matrix3d& Q,
                                                     const RobotDynamicsParams& params) noexcept;

// M_b = blockdiag(platform_spatial_inertia, m_jaw, m_jaw).
void body_inertia(const kin::Matrix3d& Q, const RobotDynamicsParams& params,
                  Matrix8d& M_b) noexcept;

// Velocity-product wrench [m w x (w x c); w x (I_o w); 0; 0] of the body equations
// M_b v_dot + bias = applied wrench.
void body_bias(const kin::Matrix3d& Q, const kin::Vector3d& omega,
               const RobotDynamicsParams& params, Vector8d& bias) noexcept;

// M = diag(rotor + link inertias) + G^T M_b G.
void joint_mass_matrix(const Matrix89d& G, const Matrix8d& M_b, const RobotDynamicsParams& params,
                       kin::Matrix9d& M) noexcept;

// Viscous plus tanh-smoothed Coulomb friction torque of every joint (opposes th_dot).
[[nodiscard]] kin::Theta joint_friction(const kin::Theta& theta_dot,
                                        const RobotDynamicsParams& params) noexcept;

}  // namespace krhr::sim
