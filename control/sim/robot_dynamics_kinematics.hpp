#pragma once

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kin_status.hpp"
#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/types.hpp"

namespace krhr::sim {

// The part of kin::update_from_joints() that the equations of motion need, for the dynamics'
// inner evaluations: leg FK and leg matrices, platform FK by Newton seeded with `state.pose`
// (no cold start), beta, gripper, platform joints, J, K and J^-1 K. The platform margin,
// validity and FK tracking fields are NOT updated: the SVD of the margin dominates the cost of
// update_from_joints. J^-1 K is gated by the margin already in `state`, which the caller must
// have taken from a full update near `theta` (within one step of the motion); J^-1 K is also
// checked finite. On failure the state is partly overwritten and must not be used.
[[nodiscard]] kin::KinStatus update_motion_kinematics(const kin::Geometry& g,
                                                      const kin::Theta& theta,
                                                      kin::KinematicsState& state) noexcept;

}  // namespace krhr::sim
