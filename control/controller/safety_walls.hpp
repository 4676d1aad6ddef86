#pragma once

#include "control/controller/controller_config.hpp"
#include "control/controller/fault_code.hpp"
#include "control/controller/fault_detail.hpp"
#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kinematics_state.hpp"

namespace krhr::controller {

// Soft walls of the safety supervisor and the hard limits behind them. Walls are torques that
// push the robot back towards the safe side; a limit passed anyway is a fault.
struct WallResult {
  kin::Theta torque_Nm = kin::Theta::Zero();
  FaultCode violation = FaultCode::kNone;  // hard limit passed, if any (margins first)
  FaultDetail violation_detail;            // what passed it, by how much
  double worst_margin = 1.0;               // smallest of every leg margin and the platform's
  bool singularity_wall_active = false;
};

// theta and theta_dot are the measured joints; `state` the kinematics of that measurement.
// margin_warn / margin_stop from the live parameters.
void evaluate_walls(const kin::Geometry& g, const ControllerConfig& config,
                    const kin::KinematicsState& state, const kin::Theta& theta_dot,
                    double margin_warn, double margin_stop, WallResult& result) noexcept;

// The smallest leg margin (I1, I2, I3, II) of leg `leg` at joint angles `theta_leg`, or a
// negative value when the leg's kinematics fail there.
[[nodiscard]] double leg_min_margin(const kin::Geometry& g, int leg,
                                    const kin::Vector3d& theta_leg) noexcept;

}  // namespace krhr::controller
