#pragma once

#include <cstdint>

#include "server/store/database.hpp"

namespace krhr::store {

// Bytes the store can still grow into: the database's free pages (reused before the file
// grows) plus the file system's space available to this user, the latter capped by what the
// database's size limit (`max_db_bytes`, 0 = none) leaves. Cheap: two PRAGMAs and statvfs(2).
[[nodiscard]] std::uint64_t store_room_bytes(Database& db, std::uint64_t max_db_bytes);

// Caps the database at `max_db_bytes` (PRAGMA max_page_count on this connection; 0 = no cap):
// reaching it fails a commit with StoreFullError, as a full disk does.
void limit_database_size(Database& db, std::uint64_t max_db_bytes);

}  // namespace krhr::store
