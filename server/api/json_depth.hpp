#pragma once

#include <cstddef>
#include <string_view>

namespace krhr::server {

// Deepest nesting of arrays and objects in `text`, strings skipped, without parsing it. The
// JSON parser recurses per level, so a message is measured before it is parsed: a few hundred
// kilobytes of '[' must not exhaust the io thread's stack. Stops counting at `cap`.
[[nodiscard]] std::size_t json_nesting_depth(std::string_view text, std::size_t cap) noexcept;

}  // namespace krhr::server
