#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "control/controller/params.hpp"
#include "control/rt/event.hpp"
#include "control/rt/state_snapshot.hpp"

namespace krhr::server {

// The WebSocket protocol's messages (schema/ws/*.schema.json). Version of the protocol, sent
// in `hello`; bump it on any incompatible change.
inline constexpr int kProtocolVersion = 1;

// [{name, value, default, min, max, unit, description, safety}...] in ParamId order (hello,
// /api/params). `default` is the value the station was configured with (the configuration
// file's controller.params, else the built-in default): what a reset returns to.
[[nodiscard]] nlohmann::json params_json(const controller::ParamSet& values,
                                         const controller::ParamSet& defaults);
[[nodiscard]] nlohmann::json param_json(const controller::ParamInfo& info, double value,
                                        double default_value);

// `sim`: what a client needs to know of the simulation ({"hand_max_force_N",
// "hand_max_torque_Nm"}), null for real drives. `lease_key`: the operator lease's key, sent to
// its holder only (REST writes present it in X-Krhr-Lease); `lease` is null in the hello of a
// viewer.
[[nodiscard]] std::string encode_hello(std::string_view role, const nlohmann::json& robot,
                                       const controller::ParamSet& params,
                                       const controller::ParamSet& defaults, bool simulated,
                                       const nlohmann::json& sim = nullptr,
                                       std::string_view lease_key = {});

// Parts of the state shared with /api/status.
[[nodiscard]] nlohmann::json pose_json(const rt::StateSnapshot& s);
[[nodiscard]] nlohmann::json timing_json(const rt::TimingSnapshot& t);
[[nodiscard]] nlohmann::json drives_json(const rt::StateSnapshot& s);
// {code, text, detail?, subject?, value?, limit?}: `detail` says in words what crossed its
// limit, `subject` names it (a sample column where there is one).
[[nodiscard]] nlohmann::json fault_json(const rt::StateSnapshot& s);
[[nodiscard]] nlohmann::json bus_load_json(const rt::StateSnapshot& s);
// Per bus of the drive plan: the plan's worst cycle and feedback deadline, the measured
// arrival of the last feedback PDO (us from the cycle start) and the late frames.
[[nodiscard]] nlohmann::json bus_timing_json(const rt::StateSnapshot& s);
// {legs: [3 x {O, E, F, G, r}], platform_joints: [3 x [3]]}: every point needed to draw the robot.
[[nodiscard]] nlohmann::json bodies_json(const rt::StateSnapshot& s);
// {state: idle|running|to_start|pausing|paused|stopping|finished, to_start, waypoint, progress,
//  speed_scale}
[[nodiscard]] nlohmann::json playback_json(const rt::StateSnapshot& s);

// The state message without its closing brace: every client completes it with its own
// state_suffix(dropped), sent as a second buffer of the same WebSocket message, so the shared
// part is encoded once per tick and never copied per client.
[[nodiscard]] std::string encode_state_open(const rt::StateSnapshot& s);
[[nodiscard]] std::string state_suffix(std::uint64_t dropped);

// Every event carries `by` (operator, viewer, system: who caused it); faults also `value` and
// `limit` when known, parameter changes `old` and `new`.
[[nodiscard]] std::string encode_event(const rt::Event& e);
[[nodiscard]] std::string_view to_string(rt::Actor actor) noexcept;
// The operator lease moved: `role` is what the receiving client is now; `lease_key` only for the
// new holder (the others get `lease` null).
[[nodiscard]] std::string encode_lease_event(double t_s, std::string_view role,
                                             std::uint64_t holder, std::string_view text,
                                             std::string_view lease_key = {});

struct ErrorReply {
  std::optional<std::uint64_t> id;  // the command's id when it could be read
  std::string code;                 // machine-readable: malformed, too_large, binary, invalid,
                                    // unknown_command, not_operator, not_available, refused,
                                    // busy, timeout
  std::string field;                // the offending field ("" when none applies)
  std::string message;              // for people: what is wrong and what is allowed
};
[[nodiscard]] std::string encode_error(const ErrorReply& e);
[[nodiscard]] std::string encode_ack(std::uint64_t id,
                                     const nlohmann::json& extra = nlohmann::json::object());

}  // namespace krhr::server
