#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "control/controller/command.hpp"
#include "control/controller/params.hpp"
#include "server/api/messages.hpp"

namespace krhr::server {

// Limits of what a client may send.
inline constexpr std::size_t kMaxMessageBytes = 64 * 1024;
inline constexpr std::size_t kMaxJsonDepth = 16;

// Every command name of protocol 1.
[[nodiscard]] std::span<const std::string_view> known_command_names() noexcept;

// What the validation needs to know about the station.
struct ParseContext {
  const controller::ParamSet& params;  // current values (partner checks of margins, torques)
  double grip_min_m = 0;
  double grip_max_m = 0;
  bool simulated = false;
};

// Arguments of the teach commands (record_waypoint, update_waypoint, delete_waypoint,
// move_waypoint, new_program, save_program, load_program, play, step, move_to_start), checked
// for type and range. An optional<optional<>> is absent, or present with a value or null.
struct TeachArgs {
  std::optional<int> index;
  std::optional<int> from;
  std::optional<int> to;
  std::optional<double> dwell_s;
  std::optional<std::optional<double>> speed_m_s;
  std::optional<std::optional<double>> blend_m;
  std::string program_name;
};

struct ParsedCommand {
  enum class Target : std::uint8_t {
    kController,   // `command` goes to the control thread
    kTakeControl,  // handled by the server (operator lease)
    kTeach,        // handled by the teach session (program editing, path planning); `teach`
    kSimFault,     // a fault to rehearse in simulation: the server parses `sim_fault_spec`
                   // against the drive plan, stages it and sends kSimFault to the control thread
  };
  std::uint64_t id = 0;  // the client's id
  std::string name;
  Target target = Target::kController;
  controller::Command command;  // `id` left 0: the server assigns its own
  TeachArgs teach;
  std::string sim_fault_spec;  // sim_fault: args.spec as sent
};

struct ParseOutcome {
  std::optional<ParsedCommand> command;  // set when valid
  ErrorReply error;                      // set otherwise
  bool malformed = false;                // not even a command envelope (counts as abuse)
};

// The whole message text: size, nesting depth, JSON syntax, envelope, then the command.
[[nodiscard]] ParseOutcome parse_command_text(std::string_view text, const ParseContext& context);

// An already parsed message (REST uses the same checks for the body of PUT /api/params).
[[nodiscard]] ParseOutcome parse_command(const nlohmann::json& message,
                                         const ParseContext& context);

// set_param's checks, shared with PUT /api/params/{name}: `field_prefix` is "args." on the
// WebSocket, "" for REST. Returns the error, or nothing when `value_json` is acceptable.
[[nodiscard]] std::optional<ErrorReply> check_param_value(const controller::ParamSet& current,
                                                          controller::ParamId id,
                                                          const nlohmann::json& value_json,
                                                          std::string_view field);

}  // namespace krhr::server
