#include "server/store/store_room.hpp"

#include <sys/statvfs.h>

#include <algorithm>
#include <string>

namespace krhr::store {

std::uint64_t store_room_bytes(Database& db, std::uint64_t max_db_bytes) {
  const auto page = static_cast<std::uint64_t>(db.query_int("PRAGMA page_size"));
  const auto pages = static_cast<std::uint64_t>(db.query_int("PRAGMA page_count"));
  const auto free_pages = static_cast<std::uint64_t>(db.query_int("PRAGMA freelist_count"));
  const std::filesystem::path folder =
      db.path().has_parent_path() ? db.path().parent_path() : std::filesystem::path(".");
  std::uint64_t disk = 0;
  struct statvfs fs {};
  if (::statvfs(folder.c_str(), &fs) == 0) {
    disk = static_cast<std::uint64_t>(fs.f_bavail) * static_cast<std::uint64_t>(fs.f_frsize);
  }
  if (max_db_bytes > 0) {
    const std::uint64_t size = pages * page;
    disk = std::min(disk, max_db_bytes > size ? max_db_bytes - size : 0);
  }
  return free_pages * page + disk;
}

void limit_database_size(Database& db, std::uint64_t max_db_bytes) {
  if (max_db_bytes == 0) return;
  const auto page = static_cast<std::uint64_t>(db.query_int("PRAGMA page_size"));
  (void)db.query_int("PRAGMA max_page_count = " +
                     std::to_string(std::max<std::uint64_t>(1, max_db_bytes / page)));
}

}  // namespace krhr::store
