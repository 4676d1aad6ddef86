#pragma once

// Helpers shared by the kinematics tests: rotations, seeded random valid poses.
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "control/kinematics/angles.hpp"
#include "control/kinematics/geometry.hpp"
#include "control/kinematics/gripper.hpp"
#include "control/kinematics/types.hpp"
#include "control/kinematics/workspace.hpp"

namespace krhr::kin::test {

inline Matrix3d rotation(const Vector3d& w) {
  const double angle = w.norm();
  if (angle == 0.0) return Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

inline Matrix3d rotation(double angle, const Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// Rotation vector of Q (inverse of rotation()).
inline Vector3d rotation_vector(const Matrix3d& Q) {
  const Eigen::AngleAxisd aa(Q);
  return aa.angle() * aa.axis();
}

struct PoseSample {
  Pose pose;
  Beta beta = Beta::Zero();
};

// Random poses in the workspace box of GEOMETRY.md 7 with rotations up to 90 deg about a random
// axis and random gripper states, kept only if valid (section 8). Deterministic for a seed.
inline std::vector<PoseSample> random_valid_poses(const Geometry& g, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uxy(-0.08, 0.08);
  std::uniform_real_distribution<double> uz(0.17, 0.33);
  std::uniform_real_distribution<double> uangle(0.0, deg_to_rad(90.0));
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uopen(g.grip_min, g.grip_max);
  std::uniform_real_distribution<double> uoff(-0.005, 0.005);
  std::uniform_real_distribution<double> ub3(-0.3, 0.3);
  std::vector<PoseSample> out;
  while (static_cast<int>(out.size()) < count) {
    PoseSample s;
    s.pose.p = Vector3d(uxy(rng), uxy(rng), uz(rng));
    const Vector3d axis(normal(rng), normal(rng), normal(rng));
    s.pose.Q = rotation(uangle(rng), axis);
    s.beta = beta_from_gripper(g, uopen(rng), uoff(rng), g.beta_nom[2] + ub3(rng));
    if (pose_valid(g, s.pose, s.beta)) out.push_back(s);
  }
  return out;
}

// Largest |a - b| relative to the largest |b| entry (or absolute when b is ~0).
template <typename A, typename B>
double relative_error(const A& a, const B& b) {
  const double scale = std::max(1.0e-300, b.cwiseAbs().maxCoeff());
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

}  // namespace krhr::kin::test
