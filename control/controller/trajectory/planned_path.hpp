#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <type_traits>

#include "control/kinematics/types.hpp"

namespace krhr::trajectory {

inline constexpr int kMaxPathSegments = 64;

// One straight move between two waypoints: position linear, orientation along the shortest
// arc, gripper linear, all on one minimum-jerk profile in time. Consecutive segments may
// overlap in time (a blend): their displacements then add up.
struct PathSegment {
  // Plain arrays, not Eigen types: the path crosses threads by copy (trivially copyable).
  std::array<double, 3> p0_m{};  // the waypoint the segment starts from
  std::array<double, 4> q0_wxyz{1, 0, 0, 0};
  double gripper0_m = 0;
  std::array<double, 3> dp_m{};
  std::array<double, 3> rotation_body{};  // axis * angle, in the frame of q0
  double dgripper_m = 0;
  double t_start_s = 0;  // nominal path time (at speed scale 1)
  double duration_s = 0;
  int target_waypoint = 0;   // index in the program of the waypoint it goes to
  bool stops_at_end = true;  // false when it blends into the next one

  [[nodiscard]] kin::Vector3d p0() const noexcept { return {p0_m[0], p0_m[1], p0_m[2]}; }
  [[nodiscard]] kin::Vector3d dp() const noexcept { return {dp_m[0], dp_m[1], dp_m[2]}; }
  [[nodiscard]] kin::Vector3d rotation() const noexcept {
    return {rotation_body[0], rotation_body[1], rotation_body[2]};
  }
  [[nodiscard]] Eigen::Quaterniond q0() const noexcept {
    return {q0_wxyz[0], q0_wxyz[1], q0_wxyz[2], q0_wxyz[3]};
  }
  [[nodiscard]] double t_end_s() const noexcept { return t_start_s + duration_s; }
};

// A checked, time-parameterised path, ready for the control thread: fixed size and trivially
// copyable, so it crosses threads without allocating.
struct PlannedPath {
  std::uint64_t id = 0;
  int segment_count = 0;
  std::array<PathSegment, kMaxPathSegments> segments{};
  double duration_s = 0;        // nominal, dwells included
  double final_dwell_s = 0;     // waited at the last waypoint before the path ends
  double sigma_rate_max = 1.0;  // largest change of the time scale per second (1/s)
  bool hold_to_run = false;     // move_to_start: runs only while heartbeats arrive
  int first_waypoint = 0;       // program index the path starts at
  // Nominal peaks at speed scale 1 (for the limits check and the figures).
  double peak_speed_m_s = 0;
  double peak_angular_speed_rad_s = 0;
  double peak_accel_m_s2 = 0;
  double peak_angular_accel_rad_s2 = 0;
  double peak_joint_speed_rad_s = 0;
  double peak_joint_accel_rad_s2 = 0;
};

static_assert(std::is_trivially_copyable_v<PlannedPath>);

// Where the path is at nominal time tau.
struct PathPoint {
  kin::Pose pose;
  double gripper_m = 0;
  int target_waypoint = -1;  // waypoint being approached (or dwelt at)
  bool moving = false;       // some segment is in progress (false: at rest, e.g. a dwell)
};

// Allocation-free; valid for any tau (clamped to [0, duration]).
[[nodiscard]] PathPoint evaluate(const PlannedPath& path, double tau_s) noexcept;

// The pose where the path begins and ends.
[[nodiscard]] PathPoint path_start(const PlannedPath& path) noexcept;
[[nodiscard]] PathPoint path_end(const PlannedPath& path) noexcept;

// Nominal time of the first rest point (end of a non-blended segment) strictly after tau, or
// the end of the path.
[[nodiscard]] double next_stop_time(const PlannedPath& path, double tau_s) noexcept;

// Rotation vector (axis * angle, angle in [0, pi]) of the shortest arc from a to b, expressed
// in the frame of a.
[[nodiscard]] kin::Vector3d shortest_rotation(const Eigen::Quaterniond& a,
                                              const Eigen::Quaterniond& b) noexcept;
[[nodiscard]] Eigen::Quaterniond rotation_from_vector(const kin::Vector3d& v) noexcept;

}  // namespace krhr::trajectory
