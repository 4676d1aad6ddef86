#pragma once

#include <sys/types.h>
#include <filesystem>
#include <optional>
#include <string>

#include "server/store/store_error.hpp"

namespace krhr::store {

// Another process owns the store (StoreLock). The message names it.
class StoreInUseError : public StoreError {
 public:
  using StoreError::StoreError;
};

// One station per session store: an exclusive flock(2) on the database file itself, held for
// the station's whole run, so a second station on the same file is refused (StoreInUseError
// naming the owner's process, found in /proc/locks) before it touches anything, and only the
// owner ever closes a session as crashed or runs retention. The kernel drops the lock when the
// owner dies, however it dies. Creates the file (empty) when it does not exist yet.
//
// flock locks and SQLite's own fcntl locks are independent on Linux. Closing a descriptor of
// the file drops the process's fcntl locks, so the lock must outlive every SQLite connection
// of the process to the file: construct it first, destroy it last.
class StoreLock {
 public:
  explicit StoreLock(const std::filesystem::path& file);
  ~StoreLock();
  StoreLock(const StoreLock&) = delete;
  StoreLock& operator=(const StoreLock&) = delete;

  // The process holding an flock on `file` ("process 1234 (krhr --db x.db)"), if any is known.
  [[nodiscard]] static std::optional<std::string> owner_of(const std::filesystem::path& file);

 private:
  int fd_ = -1;
};

}  // namespace krhr::store
