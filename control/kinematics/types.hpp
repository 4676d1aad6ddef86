#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace krhr::kin {

using Vector2d = Eigen::Vector2d;
using Vector3d = Eigen::Vector3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix3d = Eigen::Matrix3d;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix69d = Eigen::Matrix<double, 6, 9>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;

// Joint angles of the nine motors, ordered th_11, th_12, th_13, th_21, ..., th_33.
using Theta = Vector9d;

// Redundant angles beta_1..3 (GEOMETRY.md 5.1).
using Beta = Vector3d;

// Twist t = [p_dot; omega], both in base components.
using Twist = Vector6d;

// One 3-vector per leg (S centres, platform joints, ...).
using PerLeg3d = std::array<Vector3d, 3>;

// Platform pose: position p of the platform frame origin and orientation Q (columns q_x, q_y,
// q_z), both in the base frame.
struct Pose {
  Vector3d p = Vector3d::Zero();
  Matrix3d Q = Matrix3d::Identity();
};

// The three joint angles of leg `leg` (0-based) inside a Theta.
[[nodiscard]] inline Vector3d leg_theta(const Theta& theta, int leg) noexcept {
  return theta.segment<3>(3 * Eigen::Index{leg});
}

}  // namespace krhr::kin
