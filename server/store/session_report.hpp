#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "server/store/session_records.hpp"

namespace krhr::store {

// Plain-text tables for `krhr sessions list|show` (fixed-width columns, one row per line).
void write_session_table(std::ostream& out, const SessionPage& page);
void write_session_details(std::ostream& out, const SessionDetails& session,
                           const std::vector<EventRecord>& events);

// "12.3 s", "4:05", "1:02:03".
[[nodiscard]] std::string format_duration(double seconds);

}  // namespace krhr::store
