#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "control/controller/mode.hpp"
#include "control/controller/params.hpp"
#include "control/rt/event.hpp"

namespace krhr::controller {

// A request to the control thread. Validated for syntax and ranges by the sender (server) and
// again, against the controller's state, by the control thread. Fixed size: it crosses threads
// through a lock-free ring.
enum class CommandKind : std::uint8_t {
  kSetMode,  // mode
  kResetFault,
  kEstop,
  kSetParam,       // param, value
  kGripper,        // value = opening [m] (open/close are min/max)
  kSimHand,        // vec = force [N] + torque [N m] (base, at the platform origin), or spring
  kSimHandSpring,  // vec[0..2] = target p, quat = target orientation
  kSimHandRelease,
  kShutdown,     // the station stops: motion to rest, drives disabled (also from fault)
  kJog,          // vec = linear [m/s] + angular [rad/s], value = gripper [m/s], flags: frame
  kHeartbeat,    // the operator still holds a hold-to-run control (jog, move_to_start)
  kPlay,         // path_id = the path staged through StationChannels::paths; flags: step
  kMoveToStart,  // path_id as for kPlay; runs only while heartbeats arrive
  kPause,
  kResume,
  kStopMotion,  // smooth stop of jog or playback, then hold
  kStep,        // in a paused playback: on to the next rest point
  kSetSpeed,    // value = speed scale 0..1
  kSetParams,   // param_update_id = the update staged through StationChannels::param_updates
  kSimFault,    // sim_fault_id = the fault staged through StationChannels::sim_faults
};

// Command::flags bits.
inline constexpr std::uint8_t kJogPlatformFrame = 1;  // kJog: velocities in the platform frame
inline constexpr std::uint8_t kPlayStep = 2;          // kPlay: stop at the first rest point

struct Command {
  CommandKind kind = CommandKind::kEstop;
  std::uint64_t id = 0;  // echoed in the result
  Mode mode = Mode::kHold;
  ParamId param = ParamId::kCount;
  double value = 0;
  std::array<double, 6> vec{};
  std::array<double, 4> quat_wxyz{1, 0, 0, 0};
  std::uint64_t path_id = 0;
  std::uint64_t param_update_id = 0;
  std::uint64_t sim_fault_id = 0;
  std::uint8_t flags = 0;
  // Who sent it: the events it causes carry it (their `role` in the session log).
  rt::Actor actor = rt::Actor::kSystem;
};

// Several live parameters changed at once (a parameter set loaded, a reset): the controller
// checks the whole resulting set first and applies every value or none. Staged like a path.
struct ParamUpdate {
  std::uint64_t id = 0;
  ParamSet values;
  std::array<bool, kParamCount> given{};  // values[i] is to be applied
};

enum class CommandStatus : std::uint8_t {
  kOk,
  kRefused,  // not allowed now (e.g. guide from fault); reason in `message`
  kInvalid,  // bad argument; `field` names it
};

struct CommandResult {
  std::uint64_t id = 0;
  CommandStatus status = CommandStatus::kOk;
  std::array<char, 24> field{};
  std::array<char, 160> message{};

  void set(CommandStatus s, std::string_view field_name, std::string_view text) noexcept {
    status = s;
    copy(field, field_name);
    copy(message, text);
  }
  [[nodiscard]] std::string_view field_view() const noexcept { return field.data(); }
  [[nodiscard]] std::string_view message_view() const noexcept { return message.data(); }

 private:
  template <std::size_t N>
  static void copy(std::array<char, N>& dst, std::string_view s) noexcept {
    const std::size_t n = s.size() < N - 1 ? s.size() : N - 1;
    std::memcpy(dst.data(), s.data(), n);
    dst[n] = '\0';
  }
};

}  // namespace krhr::controller
