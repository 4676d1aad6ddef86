#pragma once

#include <Eigen/Geometry>

#include "control/kinematics/kinematics_state.hpp"
#include "control/rt/sample.hpp"

namespace krhr::test {

// A sample as the logger stores it for the robot standing at `pose` with the nominal redundant
// angles of geometry `g`: its joints from the inverse kinematics, its pose as recorded.
// `solved` is false when the pose is out of reach.
inline rt::Sample recorded_sample(const kin::Geometry& g, const kin::Pose& pose, double t_s,
                                  bool& solved) {
  kin::KinematicsState ik;
  const kin::Beta beta(g.beta_nom[0], g.beta_nom[1], g.beta_nom[2]);
  solved = kin::solve_ik(g, pose, beta, ik) == kin::KinStatus::kOk && ik.valid;
  rt::Sample s;
  s.t_s = t_s;
  for (int j = 0; j < 9; ++j)
    s.theta_rad[static_cast<std::size_t>(j)] = ik.theta[j];
  for (int k = 0; k < 3; ++k)
    s.p_m[static_cast<std::size_t>(k)] = pose.p[k];
  const Eigen::Quaterniond q(pose.Q);
  s.quat_wxyz = {q.w(), q.x(), q.y(), q.z()};
  return s;
}

// The home pose of `g` moved by `dp` and turned by `angle_rad` about `axis`.
inline kin::Pose pose_near_home(const kin::Geometry& g, const kin::Vector3d& dp, double angle_rad,
                                const kin::Vector3d& axis) {
  kin::Pose pose;
  pose.p = g.home_p + dp;
  pose.Q = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  return pose;
}

}  // namespace krhr::test
