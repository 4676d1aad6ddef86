#pragma once

#include <span>
#include <string_view>

#include "control/controller/controller_config.hpp"
#include "control/kinematics/geometry.hpp"

namespace krhr::config {

// The `controller` section checked against the floors that carry the platform
// (control/controller/support_floor.hpp) where the station starts: the parking pose (FK of
// `parking_pose_rad`, when it solves) and the home pose, whichever needs more. Refuses initial
// parameters below their floors, stop limits of the damped stop that could not carry the
// payload, and a payload the motors cannot carry at all. Throws std::runtime_error naming the
// source, the key, the value and what is needed (and why).
void check_start_support(const kin::Geometry& geometry, std::span<const double> parking_pose_rad,
                         const controller::ControllerConfig& config, std::string_view source);

}  // namespace krhr::config
