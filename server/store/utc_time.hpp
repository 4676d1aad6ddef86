#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace krhr::store {

// ISO-8601 UTC with milliseconds, the store's time format: "2024-05-01T12:00:00.123Z".
// Strings in this format sort in time order and SQLite's date functions read them.
[[nodiscard]] std::string utc_iso8601(std::chrono::system_clock::time_point time);
// Nanoseconds since the Unix epoch of a time in that format (the fraction may have 0 to 9
// digits, the "Z" is required); nothing when the text is not one.
[[nodiscard]] std::optional<std::int64_t> unix_ns_of_utc_iso8601(std::string_view text);

}  // namespace krhr::store
