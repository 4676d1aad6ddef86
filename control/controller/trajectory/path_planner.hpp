#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>

#include "control/controller/trajectory/planned_path.hpp"
#include "control/controller/trajectory/waypoint.hpp"
#include "control/kinematics/geometry.hpp"

namespace krhr::trajectory {

// Limits of a playback at speed scale 1 (Cartesian on the platform origin, and per joint).
struct PathLimits {
  double speed_m_s = 0.1;
  double angular_speed_rad_s = 0.5;
  double accel_m_s2 = 0.5;
  double angular_accel_rad_s2 = 2.0;
  double gripper_speed_m_s = 0.04;
  double joint_speed_rad_s = 3.0;
  double joint_accel_rad_s2 = 40.0;
};

// What a path must respect all along (checked before it starts).
struct PathChecks {
  double beta3_rad = 0;    // the redundant angle the path is solved with
  double margin_stop = 0;  // no singularity margin on the path may fall below this
  kin::Vector3d box_min_m = kin::Vector3d::Constant(-1e9);
  double sample_period_s = 0.002;  // nominal time between checked points
  kin::Vector3d box_max_m = kin::Vector3d::Constant(1e9);
};

struct PlanRequest {
  std::span<const Waypoint> waypoints;  // the program
  int from = 0;                         // play from this waypoint
  // move_to_start: a single segment from here to waypoints[from], instead of the program.
  std::optional<Waypoint> start;
  double speed_factor = 1.0;  // scales every speed limit, and acceleration limits by its square
};

struct PlanError {
  std::string field;    // "segment 2", "waypoint 1", "from", ...
  std::string message;  // what is wrong and what is allowed
};

struct PlanResult {
  std::unique_ptr<PlannedPath> path;  // set on success
  std::optional<PlanError> error;     // set otherwise
  int passes = 0;                     // timing passes until every limit held
};

// Builds and checks the path (not real-time: allocates, and solves the inverse kinematics at
// every sample_period_s of the path). Segments are timed on minimum-jerk profiles within the
// speed limits and half the acceleration limits (the other half is kept for live speed-scale
// changes and pauses); a segment whose joints would exceed their limits is slowed down; a path
// that leaves the valid workspace, the workspace box, or passes below margin_stop is refused
// naming the segment.
[[nodiscard]] PlanResult plan_path(const kin::Geometry& geometry, const PathLimits& limits,
                                   const PathChecks& checks, const PlanRequest& request);

// Share of the acceleration limits the nominal path may use.
inline constexpr double kNominalAccelShare = 0.5;

}  // namespace krhr::trajectory
