#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "control/controller/trajectory/path_planner.hpp"
#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kinematics_state.hpp"

namespace krhr::test {

// The default robot's home pose (GEOMETRY.md), where every test program starts.
inline trajectory::Waypoint home_waypoint(const kin::Geometry& g) {
  trajectory::Waypoint w;
  w.p_m = g.home_p;
  w.gripper_m = g.grip_g0;
  return w;
}

inline Eigen::Quaterniond rotation_deg(double deg, const kin::Vector3d& axis) {
  return Eigen::Quaterniond(
      Eigen::AngleAxisd(deg * 3.14159265358979323846 / 180.0, axis.normalized()));
}

// Three waypoints: distinct positions, orientations 30 degrees apart, different openings.
inline std::vector<trajectory::Waypoint> three_waypoints(const kin::Geometry& g) {
  const trajectory::Waypoint w0 = home_waypoint(g);
  trajectory::Waypoint w1 = w0;
  w1.p_m += kin::Vector3d(0.03, 0.0, 0.02);
  w1.q = rotation_deg(30, kin::Vector3d::UnitZ());
  w1.gripper_m = w0.gripper_m + 0.005;
  trajectory::Waypoint w2 = w1;
  w2.p_m += kin::Vector3d(-0.02, 0.03, -0.01);
  w2.q = w1.q * rotation_deg(30, kin::Vector3d::UnitX());
  w2.gripper_m = w0.gripper_m - 0.004;
  return {w0, w1, w2};
}

inline trajectory::PathChecks default_checks(const kin::Geometry& g) {
  trajectory::PathChecks c;
  c.beta3_rad = -1.5707963267948966;
  c.margin_stop = 0.2;
  c.box_min_m = kin::Vector3d(-0.15, -0.15, 0.13);
  c.box_max_m = kin::Vector3d(0.15, 0.15, 0.37);
  (void)g;
  return c;
}

}  // namespace krhr::test
