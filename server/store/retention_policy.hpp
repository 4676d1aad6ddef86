#pragma once

#include <cstdint>
#include <vector>

namespace krhr::store {

// How much session history to keep. Whole sessions go, oldest first; the running one never.
struct RetentionPolicy {
  std::uint64_t max_total_bytes = 0;  // database pages in use; 0 = no limit
  double max_age_days = 0;            // by end time; 0 = no limit
  // The free-space watermark: while the room the store can grow into (store_room.hpp) is
  // below this, the oldest ended sessions go too. 0 = none.
  std::uint64_t min_room_bytes = 0;
  std::uint64_t max_db_bytes = 0;  // the database's size cap the room is measured against
};

struct RetentionResult {
  std::vector<std::int64_t> deleted_sessions;  // oldest first
  std::uint64_t bytes_before = 0;
  std::uint64_t bytes_after = 0;
  std::uint64_t room_after = 0;  // what the store can grow into afterwards
};

}  // namespace krhr::store
