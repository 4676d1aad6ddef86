#pragma once

#include <cstdint>
#include <string_view>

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

}  // namespace krhr::store
