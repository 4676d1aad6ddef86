#pragma once

#include <Eigen/Geometry>

#include "control/kinematics/types.hpp"

namespace krhr::trajectory {

// A taught pose of a program, as the planner takes it (base frame, SI units).
struct Waypoint {
  kin::Vector3d p_m = kin::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  double gripper_m = 0;
  double dwell_s = 0;    // wait here after arriving
  double speed_m_s = 0;  // of the segment arriving here; 0: the default (playback_speed_linear)
  double blend_m = 0;    // pass by within this radius instead of stopping; 0: stop here
};

}  // namespace krhr::trajectory
