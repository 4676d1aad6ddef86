#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kinematics_state.hpp"
#include "control/rt/sample.hpp"

namespace krhr::server {

// The links of a recorded instant as the robot stood then (GET /api/sessions/{id}/bodies?t=).
// Only the joints are recorded; the links follow from them by forward kinematics, which needs
// the geometry the session ran with (its stored configuration, not the live station's) and a
// seed: a cold start can land on another assembly mode than the recorded one, so Newton starts
// from the recorded pose.

// The `geometry` section of a session's stored configuration; std::runtime_error naming the
// session and what is missing or wrong.
[[nodiscard]] kin::Geometry recorded_geometry(std::string_view config_json,
                                              std::int64_t session_id);

// Forward kinematics of `sample`'s joints, seeded with its recorded pose. `state` says whether
// the seed held (`fk_cold_start` false) or the cold start had to answer.
[[nodiscard]] kin::KinStatus recorded_state(const kin::Geometry& geometry, const rt::Sample& sample,
                                            kin::KinematicsState& state) noexcept;

// {pose, gripper, beta, bodies, valid} of a solved state, in the shape of the state message
// (the review page draws it as it draws the live robot).
[[nodiscard]] nlohmann::json kinematics_bodies_json(const kin::KinematicsState& state);

}  // namespace krhr::server
