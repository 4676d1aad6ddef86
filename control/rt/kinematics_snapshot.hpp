#pragma once

#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/platform_kinematics.hpp"
#include "control/rt/state_snapshot.hpp"

namespace krhr::rt {

// Copies what the snapshot shows of a configuration: pose, gripper, beta, platform margin, and
// per leg the bodies (O, E, F, G, r), margins and flags, and the platform joints. Used by the
// control thread for the live state and by the review API for a recorded theta.
inline void copy_kinematics(const kin::KinematicsState& k, StateSnapshot& s) noexcept {
  const auto copy3 = [](const kin::Vector3d& v, Vec3& out) { out = {v.x(), v.y(), v.z()}; };
  copy3(k.pose.p, s.p);
  const Eigen::Vector4d q = kin::quat_wxyz(k.pose.Q);
  s.quat_wxyz = {q[0], q[1], q[2], q[3]};
  s.gripper_opening_m = k.gripper.opening_m;
  s.gripper_offset_m = k.gripper.offset_m;
  copy3(k.beta, s.beta);
  s.platform_inv_cond = k.platform_margin.inv_cond;
  s.platform_sigma_min = k.platform_margin.sigma_min;
  s.platform_sigma_max = k.platform_margin.sigma_max;
  for (std::size_t i = 0; i < 3; ++i) {
    const kin::LegState& leg = k.legs[i];
    LegSnapshot& out = s.legs[i];
    copy3(leg.O, out.O);
    copy3(leg.E, out.E);
    copy3(leg.F, out.F);
    copy3(leg.G, out.G);
    copy3(leg.r, out.r);
    out.I1 = leg.margins.I1;
    out.I2 = leg.margins.I2;
    out.I3 = leg.margins.I3;
    out.I = leg.margins.I;
    out.II = leg.margins.II;
    out.branch_ok = leg.branch.ok;
    out.limits_ok = leg.limits_ok;
    copy3(k.platform_joints[i], s.platform_joints[i]);
  }
}

}  // namespace krhr::rt
