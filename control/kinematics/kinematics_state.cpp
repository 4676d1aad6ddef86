#include "control/kinematics/kinematics_state.hpp"

#include "control/kinematics/platform_kinematics.hpp"

namespace krhr::kin {
namespace {

PerLeg3d s_centres_of(const KinematicsState& s) noexcept {
  return {s.legs[0].r, s.legs[1].r, s.legs[2].r};
}

// With legs (points + leg matrices) and pose known: platform joints, J, K, J_n, margin,
// J^-1 K, validity. `leg_status` is the first failure of leg_differential (or kOk).
KinStatus finish_platform(const Geometry& g, KinStatus leg_status, KinematicsState& s) noexcept {
  platform_joints(g, s.pose, s.platform_joints);
  platform_jacobians(s.pose, s.platform_joints, s.legs, s.J, s.K);
  normalized_jacobian(g, s.J, s.J_n);
  s.platform_margin = platform_margin(s.J_n);
  const KinStatus map_status =
      forward_velocity_map(s.J, s.K, s.platform_margin, s.forward_velocity_map);
  s.validity = evaluate_validity(g, s.legs, s.beta, s.platform_margin);
  s.valid = s.validity.valid();
  if (leg_status != KinStatus::kOk) {
    s.forward_velocity_map.setZero();
    return leg_status;
  }
  return map_status;
}

KinStatus legs_differential(const Geometry& g, KinematicsState& s) noexcept {
  KinStatus first = KinStatus::kOk;
  for (int i = 0; i < 3; ++i) {
    const KinStatus st = leg_differential(g, i, s.legs[i]);
    if (first == KinStatus::kOk) first = st;
  }
  return first;
}

// FK candidate from a seed. Returns the Newton status; when it is kOk, `s` holds the pose,
// beta, gripper and platform quantities, and `finish` the status of the velocity maps.
KinStatus fk_candidate(const Geometry& g, const PerLeg3d& r, const Pose& seed, KinStatus leg_status,
                       KinematicsState& s, int& iterations, KinStatus& finish) noexcept {
  Pose pose;
  const KinStatus st = platform_fk_newton(g, r, seed, pose, iterations);
  if (st != KinStatus::kOk) return st;
  s.pose = pose;
  redundant_angles(g, s.pose, r, s.beta);
  s.gripper = gripper_from_beta(g, s.beta);
  finish = finish_platform(g, leg_status, s);
  return KinStatus::kOk;
}

KinStatus fail(KinematicsState& s, KinStatus st) noexcept {
  s.status = st;
  s.valid = false;
  s.validity = Validity{};
  return st;
}

KinStatus fail_fk(KinematicsState& s, KinStatus st) noexcept {
  s.tracking = false;
  return fail(s, st);
}

KinStatus accept(KinematicsState& s, KinStatus finish, int iterations, bool cold) noexcept {
  s.fk_iterations = iterations;
  s.fk_cold_start = cold;
  s.tracking = true;
  s.status = finish;
  return finish;
}

}  // namespace

KinStatus update_from_joints(const Geometry& g, const Theta& theta, KinematicsState& s) noexcept {
  const bool had_seed = s.tracking;
  if (!theta.allFinite()) return fail_fk(s, KinStatus::kNotFinite);
  s.theta = theta;
  for (int i = 0; i < 3; ++i) {
    const KinStatus st = leg_fk(g, i, leg_theta(theta, i), s.legs[i]);
    if (st != KinStatus::kOk) return fail_fk(s, st);
  }
  const KinStatus leg_status = legs_differential(g, s);
  const PerLeg3d r = s_centres_of(s);

  // Tracking: seed with the previous solution and keep it if it is valid.
  Pose tracked_pose;
  int tracked_iterations = 0;
  bool tracked_converged = false;
  if (had_seed) {
    const Pose seed = s.pose;
    KinStatus finish = KinStatus::kOk;
    tracked_converged =
        fk_candidate(g, r, seed, leg_status, s, tracked_iterations, finish) == KinStatus::kOk;
    if (tracked_converged && s.valid) return accept(s, finish, tracked_iterations, false);
    tracked_pose = s.pose;
  }

  // Cold start: no history, or the tracked solution failed or is suspicious (GEOMETRY.md 5.3).
  Pose cold_seed;
  cold_start_seed(g, r, cold_seed);
  int cold_iterations = 0;
  KinStatus finish = KinStatus::kOk;
  const KinStatus cold = fk_candidate(g, r, cold_seed, leg_status, s, cold_iterations, finish);
  if (cold == KinStatus::kOk && (s.valid || !tracked_converged)) {
    return accept(s, finish, cold_iterations, true);
  }
  if (tracked_converged) {
    // Neither solution is valid: stay on the continuous (tracked) one.
    int iterations = 0;
    if (fk_candidate(g, r, tracked_pose, leg_status, s, iterations, finish) == KinStatus::kOk) {
      return accept(s, finish, tracked_iterations, false);
    }
  }
  return fail_fk(s, cold);
}

KinStatus solve_ik(const Geometry& g, const Pose& pose, const Beta& beta,
                   KinematicsState& s) noexcept {
  const KinStatus check = check_pose(pose, beta);
  if (check != KinStatus::kOk) return fail(s, check);
  PerLeg3d r;
  s_centres(g, pose, beta, r);
  for (int i = 0; i < 3; ++i) {
    const KinStatus st = leg_ik(g, i, r[i], s.legs[i]);
    if (st != KinStatus::kOk) return fail(s, st);
    s.theta.segment<3>(3 * Eigen::Index{i}) = s.legs[i].theta;
  }
  s.pose = pose;
  s.beta = beta;
  s.gripper = gripper_from_beta(g, beta);
  const KinStatus leg_status = legs_differential(g, s);
  return s.status = finish_platform(g, leg_status, s);
}

KinStatus solve_ik_gripper(const Geometry& g, const Pose& pose, double opening_m, double offset_m,
                           double beta3, KinematicsState& s) noexcept {
  return solve_ik(g, pose, beta_from_gripper(g, opening_m, offset_m, beta3), s);
}

void beta_rates(const Geometry& g, const KinematicsState& s, const Theta& theta_dot, const Twist& t,
                Beta& beta_dot) noexcept {
  const Vector3d p_dot = t.head<3>();
  const Vector3d omega = t.tail<3>();
  const Vector3d n = s.pose.Q.col(2);
  for (int i = 0; i < 3; ++i) {
    const Vector3d r_dot = s.legs[i].M * leg_theta(theta_dot, i);
    const Vector3d a = s.platform_joints[i] - s.legs[i].r;
    const Vector3d c = s.legs[i].r - s.pose.p;
    beta_dot[i] = -(r_dot - p_dot - omega.cross(c)).dot(n.cross(a)) / (g.l4 * g.l4);
  }
}

void forward_velocity(const Geometry& g, const KinematicsState& s, const Theta& theta_dot, Twist& t,
                      Beta& beta_dot) noexcept {
  t = s.forward_velocity_map * theta_dot;
  beta_rates(g, s, theta_dot, t, beta_dot);
}

KinStatus inverse_velocity(const Geometry& /*g*/, const KinematicsState& s, const Twist& t,
                           const Beta& beta_dot, Theta& theta_dot) noexcept {
  const Vector3d p_dot = t.head<3>();
  const Vector3d omega = t.tail<3>();
  const Vector3d n = s.pose.Q.col(2);
  for (int i = 0; i < 3; ++i) {
    const LegState& leg = s.legs[i];
    const Vector3d a = s.platform_joints[i] - leg.r;
    const Vector3d c = leg.r - s.pose.p;
    const Vector3d r_dot = p_dot + omega.cross(c) - beta_dot[i] * n.cross(a);
    const Vector3d b = leg.J * r_dot;
    const Matrix3d& W = leg.W;
    if (leg.margins.I <= kSingularMargin) {
      theta_dot.setZero();
      return KinStatus::kLegSingular;
    }
    // W is lower triangular: forward substitution.
    const double x0 = b[0] / W(0, 0);
    const double x1 = b[1] / W(1, 1);
    const double x2 = (b[2] - W(2, 1) * x1) / W(2, 2);
    theta_dot.segment<3>(3 * Eigen::Index{i}) = Vector3d(x0, x1, x2);
  }
  if (!theta_dot.allFinite()) {
    theta_dot.setZero();
    return KinStatus::kNotFinite;
  }
  return KinStatus::kOk;
}

}  // namespace krhr::kin
