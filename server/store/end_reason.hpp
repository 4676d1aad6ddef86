#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace krhr::store {

// Why a session ended (`sessions.end_reason`; NULL while it runs). The names are an interface.
enum class EndReason : std::uint8_t {
  kStopped,    // the station was stopped normally
  kFaultExit,  // the station exited because of a fault
  kCrashed,    // the process died; closed at the next start
};

constexpr std::string_view to_string(EndReason reason) noexcept {
  switch (reason) {
    case EndReason::kStopped:
      return "stopped";
    case EndReason::kFaultExit:
      return "fault_exit";
    case EndReason::kCrashed:
      return "crashed";
  }
  return "unknown";
}

constexpr std::optional<EndReason> end_reason_from_string(std::string_view name) noexcept {
  for (EndReason r : {EndReason::kStopped, EndReason::kFaultExit, EndReason::kCrashed}) {
    if (to_string(r) == name) return r;
  }
  return std::nullopt;
}

}  // namespace krhr::store
