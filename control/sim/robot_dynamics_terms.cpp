#include "control/sim/robot_dynamics_terms.hpp"

#include <cmath>

namespace krhr::sim {
namespace {

kin::Matrix3d skew(const kin::Vector3d& v) noexcept {
  kin::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

kin::Matrix3d inertia_about_origin(const kin::Matrix3d& Q, const RobotDynamicsParams& params,
                                   const kin::Vector3d& c) noexcept {
  const kin::Matrix3d I_c = Q * params.platform_inertia_kgm2.asDiagonal() * Q.transpose();
  const kin::Matrix3d C = skew(c);
  return I_c + params.rigid_mass_kg() * C.transpose() * C;
}

}  // namespace

void body_velocities(const kin::Geometry& g, const kin::KinematicsState& state,
                     const kin::Theta& theta_dot, Vector8d& v) noexcept {
  const kin::Twist t = state.forward_velocity_map * theta_dot;
  kin::Beta beta_dot;
  kin::beta_rates(g, state, theta_dot, t, beta_dot);
  v << t, g.grip_rho * beta_dot[0], -g.grip_rho * beta_dot[1];
}

void body_velocity_jacobian(const kin::Geometry& g, const kin::KinematicsState& state,
                            Matrix89d& G) noexcept {
  for (int k = 0; k < 9; ++k) {
    Vector8d column;
    body_velocities(g, state, kin::Theta::Unit(k), column);
    G.col(k) = column;
  }
}

kin::Matrix6d platform_spatial_inertia(const kin::Matrix3d& Q,
                                       const RobotDynamicsParams& params) noexcept {
  const double m = params.rigid_mass_kg();
  const kin::Vector3d c = Q * params.platform_com_m;
  const kin::Matrix3d mC = m * skew(c);
  kin::Matrix6d M;
  M << m * kin::Matrix3d::Identity(), -mC, mC, inertia_about_origin(Q, params, c);
  return M;
}

void body_inertia(const kin::Matrix3d& Q, const RobotDynamicsParams& params,
                  Matrix8d& M_b) noexcept {
  M_b.setZero();
  M_b.topLeftCorner<6, 6>() = platform_spatial_inertia(Q, params);
  M_b(6, 6) = params.jaw_mass_kg;
  M_b(7, 7) = params.jaw_mass_kg;
}

void body_bias(const kin::Matrix3d& Q, const kin::Vector3d& omega,
               const RobotDynamicsParams& params, Vector8d& bias) noexcept {
  const kin::Vector3d c = Q * params.platform_com_m;
  const kin::Vector3d angular_momentum = inertia_about_origin(Q, params, c) * omega;
  bias << params.rigid_mass_kg() * omega.cross(omega.cross(c)), omega.cross(angular_momentum), 0.0,
      0.0;
}

void joint_mass_matrix(const Matrix89d& G, const Matrix8d& M_b, const RobotDynamicsParams& params,
                       kin::Matrix9d& M) noexcept {
  M.noalias() = G.transpose() * M_b * G;
  for (int k = 0; k < 9; ++k)
    M(k, k) += params.joint_inertia_kgm2(k);
  // Exact symmetry for the Cholesky factorisation.
  M = (0.5 * (M + M.transpose())).eval();
}

kin::Theta joint_friction(const kin::Theta& theta_dot, const RobotDynamicsParams& params) noexcept {
  kin::Theta f;
  for (int k = 0; k < 9; ++k) {
    const double w = theta_dot[k];
    f[k] =
        params.viscous_Nms * w + params.coulomb_Nm * std::tanh(w / params.coulomb_smoothing_rad_s);
  }
  return f;
}

}  // namespace krhr::sim
