#pragma once

#include <chrono>
#include <string>

namespace krhr::store {

// ISO-8601 UTC with milliseconds, the store's time format: "2024-05-01T12:00:00.123Z".
// Strings in this format sort in time order and SQLite's date functions read them.
[[nodiscard]] std::string utc_iso8601(std::chrono::system_clock::time_point time);

}  // namespace krhr::store
