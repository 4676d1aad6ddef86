#include "control/config/support_check.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

#include "control/controller/support_floor.hpp"
#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/statics.hpp"

namespace krhr::config {
namespace {

[[noreturn]] void fail(std::string_view source, std::string_view key, double value,
                       std::string_view why) {
  std::ostringstream out;
  out << source << ": controller." << key << " = " << value << " is invalid: " << why;
  throw std::runtime_error(out.str());
}

// Largest gravity torque at the start: the parking pose and home.
double start_need_Nm(const kin::Geometry& g, std::span<const double> parking,
                     const controller::ControllerConfig& c) {
  double need = 0;
  kin::KinematicsState state;
  if (parking.size() == 9) {
    kin::Theta theta;
    for (int j = 0; j < 9; ++j)
      theta[j] = parking[static_cast<std::size_t>(j)];
    if (kin::update_from_joints(g, theta, state) == kin::KinStatus::kOk) {
      need = std::max(
          need, controller::support_need_Nm(kin::gravity_compensation_torques(state, c.payload)));
    }
  }
  kin::Pose home;
  home.p = g.home_p;
  if (kin::solve_ik_gripper(g, home, g.grip_g0, 0.0, c.params[controller::ParamId::kBeta3Target],
                            state) == kin::KinStatus::kOk) {
    need = std::max(
        need, controller::support_need_Nm(kin::gravity_compensation_torques(state, c.payload)));
  }
  return need;
}

}  // namespace

void check_start_support(const kin::Geometry& geometry, std::span<const double> parking_pose_rad,
                         const controller::ControllerConfig& config, std::string_view source) {
  const double need = start_need_Nm(geometry, parking_pose_rad, config);
  const controller::SupportFloors floors = controller::support_floors(need);
  const double peak = controller::param_info(controller::ParamId::kTorqueLimit).max;
  if (floors.torque_limit_Nm > peak) {
    std::ostringstream why;
    why << "carrying it needs " << need << " N m at the start pose (1.1 x that > the motors' "
        << peak << " N m)";
    fail(source, "payload_mass_kg", config.payload.mass_kg, why.str());
  }
  char reason[200];
  const controller::ParamId id =
      controller::first_unsupported(floors, config.params, reason, sizeof reason);
  if (id != controller::ParamId::kCount) {
    const controller::ParamInfo& info = controller::param_info(id);
    fail(source, "params." + std::string(info.name), config.params[id],
         std::string(reason) + " (start pose; the station may start with the drives enabled)");
  }
  if (config.stop_torque_limit_Nm < floors.torque_limit_Nm) {
    std::ostringstream why;
    why << "the damped stop must carry the payload: at least " << floors.torque_limit_Nm
        << " N m (1.1 x the " << need << " N m at the start pose)";
    fail(source, "stop_torque_limit_Nm", config.stop_torque_limit_Nm, why.str());
  }
  if (config.stop_torque_rate_Nm_s < floors.torque_rate_Nm_s) {
    std::ostringstream why;
    why << "the damped stop must reach the carrying torque before the platform falls 2 mm: at "
           "least "
        << floors.torque_rate_Nm_s << " N m/s";
    fail(source, "stop_torque_rate_Nm_s", config.stop_torque_rate_Nm_s, why.str());
  }
}

}  // namespace krhr::config
