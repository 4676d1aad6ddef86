#include "control/kinematics/statics.hpp"

namespace krhr::kin {

Theta joint_torques_for_wrench(const KinematicsState& state, const Wrench& wrench) noexcept {
  return state.forward_velocity_map.transpose() * wrench;
}

Wrench gravity_wrench(const Pose& pose, const Payload& payload) noexcept {
  const Vector3d force(0.0, 0.0, -payload.mass_kg * payload.gravity_m_s2);
  const Vector3d c = pose.Q * payload.com_platform_m;
  Wrench w;
  w << force, c.cross(force);
  return w;
}

Theta gravity_compensation_torques(const KinematicsState& state, const Payload& payload) noexcept {
  return -joint_torques_for_wrench(state, gravity_wrench(state.pose, payload));
}

}  // namespace krhr::kin
