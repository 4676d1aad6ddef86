#include "control/controller/trajectory/planned_path.hpp"

#include <algorithm>
#include <cmath>

#include "control/controller/trajectory/min_jerk.hpp"

namespace krhr::trajectory {

kin::Vector3d shortest_rotation(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) noexcept {
  Eigen::Quaterniond d = a.conjugate() * b;
  if (d.w() < 0) d.coeffs() = -d.coeffs();  // the shorter of the two arcs
  const double s = d.vec().norm();
  if (s < 1e-12) return 2.0 * d.vec();
  const double angle = 2.0 * std::atan2(s, d.w());
  return d.vec() * (angle / s);
}

Eigen::Quaterniond rotation_from_vector(const kin::Vector3d& v) noexcept {
  const double angle = v.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z());
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
}

namespace {

PathPoint point_at_segment_start(const PathSegment& s) noexcept {
  PathPoint out;
  out.pose.p = s.p0();
  out.pose.Q = s.q0().toRotationMatrix();
  out.gripper_m = s.gripper0_m;
  out.target_waypoint = s.target_waypoint;
  return out;
}

}  // namespace

PathPoint path_start(const PlannedPath& path) noexcept {
  if (path.segment_count == 0) return PathPoint{};
  PathPoint p = point_at_segment_start(path.segments[0]);
  p.target_waypoint = path.first_waypoint;
  return p;
}

PathPoint path_end(const PlannedPath& path) noexcept {
  if (path.segment_count == 0) return PathPoint{};
  const PathSegment& s = path.segments[static_cast<std::size_t>(path.segment_count - 1)];
  PathPoint out;
  out.pose.p = s.p0() + s.dp();
  out.pose.Q = (s.q0() * rotation_from_vector(s.rotation())).normalized().toRotationMatrix();
  out.gripper_m = s.gripper0_m + s.dgripper_m;
  out.target_waypoint = s.target_waypoint;
  return out;
}

PathPoint evaluate(const PlannedPath& path, double tau_s) noexcept {
  const int n = path.segment_count;
  int k = 0;
  while (k < n && path.segments[static_cast<std::size_t>(k)].t_end_s() <= tau_s)
    ++k;
  if (k == n) return path_end(path);
  const PathSegment& first = path.segments[static_cast<std::size_t>(k)];
  kin::Vector3d p = first.p0();
  Eigen::Quaterniond q = first.q0();
  double g = first.gripper0_m;
  PathPoint out;
  out.target_waypoint = first.target_waypoint;
  for (int j = k; j < n; ++j) {
    const PathSegment& s = path.segments[static_cast<std::size_t>(j)];
    if (s.t_start_s >= tau_s) break;
    const double x = (tau_s - s.t_start_s) / s.duration_s;
    const double f = MinJerk::position(x);
    p += f * s.dp();
    q = q * rotation_from_vector(f * s.rotation());
    g += f * s.dgripper_m;
    out.moving = true;
  }
  if (!out.moving && k > 0) {
    out.target_waypoint = path.segments[static_cast<std::size_t>(k - 1)].target_waypoint;  // dwell
  }
  out.pose.p = p;
  out.pose.Q = q.normalized().toRotationMatrix();
  out.gripper_m = g;
  return out;
}

double next_stop_time(const PlannedPath& path, double tau_s) noexcept {
  for (int j = 0; j < path.segment_count; ++j) {
    const PathSegment& s = path.segments[static_cast<std::size_t>(j)];
    if (s.stops_at_end && s.t_end_s() > tau_s + 1e-12) return s.t_end_s();
  }
  return path.duration_s;
}

}  // namespace krhr::trajectory
