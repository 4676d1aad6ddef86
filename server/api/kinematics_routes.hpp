#pragma once

#include "control/kinematics/geometry.hpp"
#include "server/api/router.hpp"

namespace krhr::server {

// GET /api/kinematics/bodies?theta=t1,...,t9 (rad): the forward kinematics of a recorded joint
// vector, in the shape of the state message ({pose, gripper, beta, bodies, valid}), so that the
// review page can draw every link at a past instant. 400 for a malformed theta, 422 when the
// forward kinematics has no solution.
void add_kinematics_routes(Router& router, const kin::Geometry& geometry);

}  // namespace krhr::server
