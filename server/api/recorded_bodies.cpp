#include "server/api/recorded_bodies.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include "control/config/robot_config.hpp"
#include "control/rt/kinematics_snapshot.hpp"
#include "server/api/messages.hpp"

namespace krhr::server {

kin::Geometry recorded_geometry(std::string_view config_json, std::int64_t session_id) {
  const std::string source = "the configuration stored with session " + std::to_string(session_id);
  const nlohmann::json doc = nlohmann::json::parse(config_json, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) {
    throw std::runtime_error(source + " is not a JSON object");
  }
  const auto geometry = doc.find("geometry");
  if (geometry == doc.end()) {
    throw std::runtime_error(source + " has no geometry section: its links cannot be drawn");
  }
  return config::parse_geometry(*geometry, source);
}

kin::KinStatus recorded_state(const kin::Geometry& geometry, const rt::Sample& sample,
                              kin::KinematicsState& state) noexcept {
  const auto& q = sample.quat_wxyz;
  Eigen::Quaterniond orientation(q[0], q[1], q[2], q[3]);
  const double norm = orientation.norm();
  state.tracking = std::isfinite(norm) && norm > 0.5;
  if (state.tracking) {
    state.pose.p = kin::Vector3d(sample.p_m[0], sample.p_m[1], sample.p_m[2]);
    state.pose.Q = orientation.normalized().toRotationMatrix();
  }
  kin::Theta theta;
  for (int j = 0; j < 9; ++j)
    theta[j] = sample.theta_rad[static_cast<std::size_t>(j)];
  return kin::update_from_joints(geometry, theta, state);
}

nlohmann::json kinematics_bodies_json(const kin::KinematicsState& state) {
  rt::StateSnapshot s;
  rt::copy_kinematics(state, s);
  return {{"pose", pose_json(s)},
          {"gripper", {{"opening", s.gripper_opening_m}, {"offset", s.gripper_offset_m}}},
          {"beta", {s.beta[0], s.beta[1], s.beta[2]}},
          {"bodies", bodies_json(s)},
          {"valid", state.valid}};
}

}  // namespace krhr::server
