#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace krhr::rt {

// Something that happened, as the control thread reports it (the `events` table and the
// WebSocket `event` message). Fixed size and trivially copyable so that it crosses threads
// through a lock-free queue without allocating.
enum class EventKind : std::uint8_t {
  kModeChange,  // name = new mode, text = "from -> to"
  kFault,       // code = fault code, text = what happened
  kFaultReset,
  kParamChange,     // name = parameter, old_value/new_value, text = unit
  kEmcy,            // code = CiA 301 error code, detail = node id, text = decoded
  kContact,         // estimated external torque above the contact level
  kWarning,         // e.g. margin below the warn level, a refused command
  kOperatorAction,  // record waypoint, play, ...
  kDataGap,         // a hand-off queue overflowed: detail = how many items were lost
  kDrive,           // drive state changes, bus conditions
};

constexpr std::string_view to_string(EventKind kind) noexcept {
  switch (kind) {
    case EventKind::kModeChange:
      return "mode_change";
    case EventKind::kFault:
      return "fault";
    case EventKind::kFaultReset:
      return "fault_reset";
    case EventKind::kParamChange:
      return "param_change";
    case EventKind::kEmcy:
      return "emcy";
    case EventKind::kContact:
      return "contact";
    case EventKind::kWarning:
      return "warning";
    case EventKind::kOperatorAction:
      return "operator_action";
    case EventKind::kDataGap:
      return "data_gap";
    case EventKind::kDrive:
      return "drive";
  }
  return "unknown";
}

// Who caused an event: the station itself (the supervisor, a timeout, a drive), or a command
// of the operator (the lease holder, or a REST call with the operator token) or of a viewer
// (only STOP is open to viewers). Stored as the events' `role`.
enum class Actor : std::uint8_t { kSystem, kOperator, kViewer };

struct Event {
  double t_s = 0;  // session time
  EventKind kind = EventKind::kWarning;
  Actor actor = Actor::kSystem;
  std::int32_t code = 0;     // fault code, EMCY code, ...
  std::uint32_t detail = 0;  // node id, lost count, waypoint index, ...
  double old_value = 0;
  double new_value = 0;
  std::array<char, 32> name{};   // NUL-terminated
  std::array<char, 160> text{};  // NUL-terminated, human-readable

  void set_name(std::string_view s) noexcept { copy_into(name, s); }
  void set_text(std::string_view s) noexcept { copy_into(text, s); }
  [[nodiscard]] std::string_view name_view() const noexcept { return name.data(); }
  [[nodiscard]] std::string_view text_view() const noexcept { return text.data(); }

 private:
  template <std::size_t N>
  static void copy_into(std::array<char, N>& dst, std::string_view s) noexcept {
    const std::size_t n = s.size() < N - 1 ? s.size() : N - 1;
    std::memcpy(dst.data(), s.data(), n);
    dst[n] = '\0';
  }
};

}  // namespace krhr::rt
