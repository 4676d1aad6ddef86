#pragma once

#include <filesystem>

#include "server/store/database.hpp"

namespace krhr::store {

// Opens a connection to the store file as every store connection is set up: creates the
// file's folders, then WAL, synchronous=NORMAL, foreign_keys=ON, automatic checkpoints off
// (the SessionWriter checkpoints between batches), 16 KiB pages for new files, a busy timeout,
// and migrates the schema (see migrate()).
// kQuickCheck runs PRAGMA quick_check first, before the file is written in any way: a damaged
// database is refused (StoreError saying so), never repaired or written.
enum class StoreCheck : std::uint8_t { kNone, kQuickCheck };
[[nodiscard]] Database open_store_connection(const std::filesystem::path& file,
                                             StoreCheck check = StoreCheck::kNone);

// How long a statement waits for another connection's write transaction.
inline constexpr int kBusyTimeout_ms = 5000;

}  // namespace krhr::store
