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

// Who did what the control thread reports: the sender of the command that caused it (the
// control thread stamps it), else the station itself.
constexpr Role role_of(const rt::Event& event) noexcept {
  switch (event.actor) {
    case rt::Actor::kOperator:
      return Role::kOperator;
    case rt::Actor::kViewer:
      return Role::kViewer;
    case rt::Actor::kSystem:
      break;
  }
  return Role::kSystem;
}

}  // namespace krhr::store
