#pragma once

#include <cstdint>
#include <string_view>

#include "control/rt/event.hpp"

namespace krhr::store {

// Who did something that the store records (`events.role`, `param_changes.role`).
enum class Role : std::uint8_t { kOperator, kViewer, kSystem };

constexpr std::string_view to_string(Role role) noexcept {
  switch (role) {
    case Role::kOperator:
      return "operator";
    case Role::kViewer:
      return "viewer";
    case Role::kSystem:
      return "system";
  }
  return "system";
}

// Who did what the control thread reports. A parameter only changes by a command, and only
// the operator's commands (WebSocket lease or REST bearer token) reach the controller.
constexpr Role role_of(rt::EventKind kind) noexcept {
  return kind == rt::EventKind::kOperatorAction || kind == rt::EventKind::kParamChange
             ? Role::kOperator
             : Role::kSystem;
}

}  // namespace krhr::store
