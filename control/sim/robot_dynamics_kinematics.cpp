#include "control/sim/robot_dynamics_kinematics.hpp"

#include "control/kinematics/gripper.hpp"
#include "control/kinematics/leg_kinematics.hpp"
#include "control/kinematics/platform_jacobians.hpp"
#include "control/kinematics/platform_kinematics.hpp"

namespace krhr::sim {

kin::KinStatus update_motion_kinematics(const kin::Geometry& g, const kin::Theta& theta,
                                        kin::KinematicsState& s) noexcept {
  if (!theta.allFinite()) return kin::KinStatus::kNotFinite;
  s.theta = theta;
  kin::PerLeg3d r;
  for (int i = 0; i < 3; ++i) {
    kin::KinStatus st = kin::leg_fk(g, i, kin::leg_theta(theta, i), s.legs[i]);
    if (st == kin::KinStatus::kOk) st = kin::leg_differential(g, i, s.legs[i]);
    if (st != kin::KinStatus::kOk) return st;
    r[i] = s.legs[i].r;
  }
  kin::Pose pose;
  int iterations = 0;
  const kin::KinStatus newton = kin::platform_fk_newton(g, r, s.pose, pose, iterations);
  if (newton != kin::KinStatus::kOk) return newton;
  s.pose = pose;
  kin::redundant_angles(g, s.pose, r, s.beta);
  s.gripper = kin::gripper_from_beta(g, s.beta);
  kin::platform_joints(g, s.pose, s.platform_joints);
  kin::platform_jacobians(s.pose, s.platform_joints, s.legs, s.J, s.K);
  return kin::forward_velocity_map(s.J, s.K, s.platform_margin, s.forward_velocity_map);
}

}  // namespace krhr::sim
