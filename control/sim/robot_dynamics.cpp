#include "control/sim/robot_dynamics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "control/kinematics/statics.hpp"
#include "control/sim/robot_dynamics_kinematics.hpp"

namespace krhr::sim {
namespace {

// Joint-space length of the finite-difference probe for G_dot th_dot: large enough that the FK
// tolerance (1e-12 m) costs ~1e-7 relative, small enough that the truncation is ~1e-10.
constexpr double kProbeStep_rad = 1e-5;
// Below this joint speed G_dot th_dot (quadratic in th_dot) is negligible.
constexpr double kMinProbeSpeed_rad_s = 1e-9;
// A sub-step's pose change must match the first-order prediction J^-1 K d_theta within this
// (plus a curvature allowance), else FK has jumped to another solution or J^-1 K has stopped
// describing the motion (close to a singularity).
constexpr double kJumpPosition_m = 1e-4;
constexpr double kJumpRotation_rad = 1e-3;
constexpr double kJumpCurvature = 10.0;  // per rad^2 of |d_theta|^2
constexpr double kMaxSubstepRotation_rad = 0.1;

bool is_continuous(const kin::Pose& before, const kin::Pose& after, const kin::Twist& predicted,
                   double dtheta_squared) noexcept {
  const double slack = kJumpCurvature * dtheta_squared;
  const kin::Vector3d dp = after.p - before.p - predicted.head<3>();
  const kin::Matrix3d R = after.Q * before.Q.transpose();
  if (R.trace() < 1.0 + 2.0 * std::cos(kMaxSubstepRotation_rad)) return false;
  const kin::Vector3d phi(0.5 * (R(2, 1) - R(1, 2)), 0.5 * (R(0, 2) - R(2, 0)),
                          0.5 * (R(1, 0) - R(0, 1)));
  return dp.norm() <= kJumpPosition_m + slack &&
         (phi - predicted.tail<3>()).norm() <= kJumpRotation_rad + slack;
}

void check_params(const RobotDynamicsParams& p) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("RobotDynamicsParams: " + what);
  };
  if (p.substeps < 1 || p.substeps > 64) {
    fail("substeps = " + std::to_string(p.substeps) + ", allowed 1..64");
  }
  if (!(p.coulomb_smoothing_rad_s > 0.0)) fail("coulomb_smoothing_rad_s must be > 0");
  if (!(p.rotor_inertia_kgm2 > 0.0)) fail("rotor_inertia_kgm2 must be > 0");
  if (!(p.platform_mass_kg >= 0.0) || !(p.jaw_mass_kg >= 0.0)) fail("masses must be >= 0");
}

}  // namespace

std::string_view to_string(DynamicsStatus status) noexcept {
  switch (status) {
    case DynamicsStatus::kOk:
      return "ok";
    case DynamicsStatus::kNotReset:
      return "the dynamics were stepped before a successful reset";
    case DynamicsStatus::kInvalidInput:
      return "non-positive or non-finite time step, or a non-finite torque, wrench or joint value";
    case DynamicsStatus::kKinematicsFailed:
      return "the kinematics failed (singular or unreachable configuration)";
    case DynamicsStatus::kDiscontinuous:
      return "the platform pose changed discontinuously (the forward kinematics jumped to "
             "another solution, or a singularity was reached)";
    case DynamicsStatus::kMassMatrixNotPositive:
      return "the mass matrix is not positive definite";
    case DynamicsStatus::kNotFinite:
      return "the joint acceleration is not finite";
  }
  return "unknown dynamics status";
}

RobotDynamics::RobotDynamics(const kin::Geometry& geometry, const RobotDynamicsParams& params)
    : geometry_(geometry), params_(params) {
  check_params(params_);
}

DynamicsStatus RobotDynamics::reset(const kin::Theta& theta, const kin::Theta& theta_dot) noexcept {
  if (!theta.allFinite() || !theta_dot.allFinite()) return DynamicsStatus::kInvalidInput;
  saved_ = now_;
  now_.theta = theta;
  now_.theta_dot = theta_dot;
  now_.theta_ddot.setZero();
  now_.time_s = 0.0;
  now_.kin.tracking = false;
  DynamicsStatus status = full_kinematics();
  if (status == DynamicsStatus::kOk) status = refresh_terms();
  if (status != DynamicsStatus::kOk) {
    now_ = saved_;
    return status;
  }
  ready_ = true;
  return DynamicsStatus::kOk;
}

DynamicsStatus RobotDynamics::step(double dt_s, const kin::Theta& torques_Nm,
                                   const HandWrench& hand) noexcept {
  if (!ready_) return DynamicsStatus::kNotReset;
  const kin::Wrench w_ext = hand.as_wrench();
  if (!std::isfinite(dt_s) || !(dt_s > 0.0) || !torques_Nm.allFinite() || !w_ext.allFinite()) {
    return DynamicsStatus::kInvalidInput;
  }
  saved_ = now_;
  const double h_s = dt_s / params_.substeps;
  DynamicsStatus status = DynamicsStatus::kOk;
  for (int i = 0; i < params_.substeps && status == DynamicsStatus::kOk; ++i) {
    status = substep(h_s, torques_Nm, w_ext);
  }
  if (status == DynamicsStatus::kOk) {
    // Margins and validity for the caller, once per step (the sub-steps skip them).
    const kin::Pose lean = now_.kin.pose;
    status = full_kinematics();
    if (status == DynamicsStatus::kOk &&
        !is_continuous(lean, now_.kin.pose, kin::Twist::Zero(), 0.0)) {
      status = DynamicsStatus::kDiscontinuous;
    }
    if (status == DynamicsStatus::kOk) status = refresh_terms();
  }
  if (status != DynamicsStatus::kOk) now_ = saved_;
  return status;
}

double RobotDynamics::kinetic_energy() const noexcept {
  return 0.5 * now_.theta_dot.dot(now_.M * now_.theta_dot);
}

double RobotDynamics::potential_energy() const noexcept {
  const kin::Vector3d com = now_.kin.pose.p + now_.kin.pose.Q * params_.platform_com_m;
  return params_.rigid_mass_kg() * params_.gravity_m_s2 * com.z();
}

DynamicsStatus RobotDynamics::substep(double h_s, const kin::Theta& torques_Nm,
                                      const kin::Wrench& w_ext) noexcept {
  kin::Theta qdd;
  const DynamicsStatus status = acceleration(torques_Nm, w_ext, qdd);
  if (status != DynamicsStatus::kOk) return status;

  // Semi-implicit Euler: new rates first, then the angles with the new rates.
  const kin::Theta qd = now_.theta_dot + h_s * qdd;
  const kin::Theta dq = h_s * qd;
  const kin::Pose before = now_.kin.pose;
  const kin::Twist predicted = now_.kin.forward_velocity_map * dq;
  now_.theta += dq;
  now_.theta_dot = qd;
  now_.theta_ddot = qdd;
  now_.time_s += h_s;

  last_kin_status_ = update_motion_kinematics(geometry_, now_.theta, now_.kin);
  if (last_kin_status_ != kin::KinStatus::kOk) return DynamicsStatus::kKinematicsFailed;
  if (!is_continuous(before, now_.kin.pose, predicted, dq.squaredNorm())) {
    return DynamicsStatus::kDiscontinuous;
  }
  return refresh_terms();
}

DynamicsStatus RobotDynamics::acceleration(const kin::Theta& torques_Nm, const kin::Wrench& w_ext,
                                           kin::Theta& qdd) noexcept {
  Vector8d Gdot_qd;
  const DynamicsStatus status = velocity_product(Gdot_qd);
  if (status != DynamicsStatus::kOk) return status;

  Vector8d bias;
  body_bias(now_.kin.pose.Q, now_.twist.tail<3>(), params_, bias);
  Vector8d w = Vector8d::Zero();
  w.head<6>() = w_ext + kin::gravity_wrench(now_.kin.pose, params_.rigid_payload());
  w -= now_.M_b * Gdot_qd + bias;

  const kin::Theta rhs =
      torques_Nm - joint_friction(now_.theta_dot, params_) + now_.G.transpose() * w;
  qdd = now_.M_llt.solve(rhs);
  return qdd.allFinite() ? DynamicsStatus::kOk : DynamicsStatus::kNotFinite;
}

DynamicsStatus RobotDynamics::full_kinematics() noexcept {
  last_kin_status_ = kin::update_from_joints(geometry_, now_.theta, now_.kin);
  return last_kin_status_ == kin::KinStatus::kOk ? DynamicsStatus::kOk
                                                 : DynamicsStatus::kKinematicsFailed;
}

DynamicsStatus RobotDynamics::refresh_terms() noexcept {
  sim::body_velocity_jacobian(geometry_, now_.kin, now_.G);
  body_inertia(now_.kin.pose.Q, params_, now_.M_b);
  joint_mass_matrix(now_.G, now_.M_b, params_, now_.M);
  if (!now_.M.allFinite()) return DynamicsStatus::kNotFinite;
  now_.M_llt.compute(now_.M);
  if (now_.M_llt.info() != Eigen::Success) return DynamicsStatus::kMassMatrixNotPositive;
  now_.twist = now_.kin.forward_velocity_map * now_.theta_dot;
  kin::beta_rates(geometry_, now_.kin, now_.theta_dot, now_.twist, now_.beta_dot);
  return DynamicsStatus::kOk;
}

DynamicsStatus RobotDynamics::velocity_product(Vector8d& Gdot_qd) noexcept {
  const double speed = now_.theta_dot.norm();
  if (speed < kMinProbeSpeed_rad_s) {
    Gdot_qd.setZero();
    return DynamicsStatus::kOk;
  }
  const double eps_s = kProbeStep_rad / speed;
  Vector8d v[2];
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    kin_probe_.pose = now_.kin.pose;
    kin_probe_.platform_margin = now_.kin.platform_margin;
    const kin::Theta dq = (sign * eps_s) * now_.theta_dot;
    const kin::KinStatus status = update_motion_kinematics(geometry_, now_.theta + dq, kin_probe_);
    if (status != kin::KinStatus::kOk) {
      last_kin_status_ = status;
      return DynamicsStatus::kKinematicsFailed;
    }
    if (!is_continuous(now_.kin.pose, kin_probe_.pose, now_.kin.forward_velocity_map * dq,
                       dq.squaredNorm())) {
      return DynamicsStatus::kDiscontinuous;
    }
    body_velocities(geometry_, kin_probe_, now_.theta_dot, v[side]);
  }
  Gdot_qd = (v[0] - v[1]) / (2.0 * eps_s);
  return DynamicsStatus::kOk;
}

}  // namespace krhr::sim
