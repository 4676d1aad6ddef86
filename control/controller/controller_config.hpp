#pragma once

#include "control/controller/params.hpp"
#include "control/kinematics/statics.hpp"
#include "control/kinematics/types.hpp"

namespace krhr::controller {

// Static settings of the controller (the `controller` section of the robot configuration);
// the live ones are in ParamSet.
struct WorkspaceBox {
  kin::Vector3d min_m{-0.16, -0.16, 0.12};
  kin::Vector3d max_m{0.16, 0.16, 0.38};
  double band_m = 0.01;  // soft wall: the spring starts this far inside the box
  double stiffness_N_m = 600.0;
  double fault_beyond_m = 0.02;  // outside the box by more than this: fault
};

struct ControllerConfig {
  ParamSet params = default_params();
  kin::Payload payload{0.4, kin::Vector3d(0.01, 0.0, -0.01), 9.81};  // platform + jaws
  WorkspaceBox workspace;
  double joint_wall_band_rad = 0.06;  // soft walls start this far inside every joint limit
  double joint_wall_stiffness_Nm_rad = 8.0;
  double joint_fault_beyond_rad = 0.08;     // past the limit by more than this: fault
  double joint_velocity_limit_rad_s = 6.0;  // above: extra damping; 1.5x above: fault
  double velocity_limit_damping_Nms = 0.2;
  double singularity_wall_torque_Nm = 0.8;  // wall torque when a margin reaches the stop level
  double singularity_wall_damping_Nms = 0.05;
  double singularity_wall_drag_Nms = 1.0;  // damping of every motion inside the wall, at depth 1
  // The damped stop after a fault (and while drives are being enabled) uses these, never the
  // live parameters: whatever was tuned, the stop can carry the platform.
  double stop_damping_Nms = 0.25;
  double stop_torque_limit_Nm = 1.0;  // as the default torque_limit (the motors peak at 1.03)
  double stop_torque_rate_Nm_s = 150.0;
  double stop_redundancy_stiffness_Nm_rad = 12.0;  // keeps beta at its targets
  double stop_redundancy_damping_Nms = 0.15;
  double overspeed_damping_Ns_m = 150.0;   // guide, above guide_speed_limit
  double overspeed_damping_Nms_rad = 1.5;  // guide, above guide_angular_speed_limit
  double enable_timeout_s = 1.5;           // drives must reach operation enabled in this time
  int overrun_budget_per_s = 20;  // more missed periods within one second: fault (< 0: never)
  double external_torque_filter_s = 0.02;   // time constant of the external torque estimate
  double heartbeat_timeout_s = 0.3;         // jog and move_to_start stop without a heartbeat
  double playback_joint_speed_rad_s = 3.0;  // joint limits a playback path is timed within
  double playback_joint_accel_rad_s2 = 40.0;
  double play_start_tolerance_m = 0.005;  // play only from this close to the first waypoint
  double play_start_tolerance_rad = 0.05;
};

}  // namespace krhr::controller
