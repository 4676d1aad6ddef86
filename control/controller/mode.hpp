#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace krhr::controller {

// Operating modes of the controller (DESIGN.md section 5). The names are an interface: the
// WebSocket protocol, the database and the UI use them verbatim.
enum class Mode : std::uint8_t { kDisabled, kHold, kGuide, kJog, kPlayback, kFault };

inline constexpr Mode kAllModes[] = {Mode::kDisabled, Mode::kHold,     Mode::kGuide,
                                     Mode::kJog,      Mode::kPlayback, Mode::kFault};

constexpr std::string_view to_string(Mode mode) noexcept {
  switch (mode) {
    case Mode::kDisabled:
      return "disabled";
    case Mode::kHold:
      return "hold";
    case Mode::kGuide:
      return "guide";
    case Mode::kJog:
      return "jog";
    case Mode::kPlayback:
      return "playback";
    case Mode::kFault:
      return "fault";
  }
  return "unknown";
}

constexpr std::optional<Mode> mode_from_string(std::string_view name) noexcept {
  for (Mode m : kAllModes) {
    if (to_string(m) == name) return m;
  }
  return std::nullopt;
}

}  // namespace krhr::controller
