#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "control/rt/event.hpp"
#include "control/rt/sample.hpp"
#include "server/store/database.hpp"
#include "server/store/role.hpp"
#include "server/store/sample_overview.hpp"
#include "server/store/statement.hpp"
#include "server/store/store_room.hpp"
#include "server/store/writer_items.hpp"

namespace krhr::store {

struct PendingEvent {
  rt::Event event;
  Role role = Role::kSystem;
};

// What the SessionWriter collected since its last commit.
struct Batch {
  std::vector<rt::Sample> samples;  // already decimated to log_hz
  std::vector<PendingEvent> events;
  std::vector<ParamChange> param_changes;
  std::vector<BlackBox> black_boxes;
  std::vector<OverviewBucket> overview;         // buckets the samples completed
  std::optional<OverviewBucket> overview_open;  // the bucket the newest sample is in (so far)

  [[nodiscard]] bool empty() const noexcept {
    return samples.empty() && events.empty() && param_changes.empty() && black_boxes.empty() &&
           overview.empty();
  }
  void clear() noexcept {
    samples.clear();
    events.clear();
    param_changes.clear();
    black_boxes.clear();
    overview.clear();
    overview_open.reset();
  }
};

// Writes batches of one session on its own connection, each in one transaction with prepared
// statements, and checkpoints the WAL (automatic checkpoints are off on every store connection).
// A parameter change also becomes the parameter's value in `live_params`, and the samples'
// overview buckets are written (the open one replaced) with them.
class BatchWriter {
 public:
  // The session must exist (NotFoundError) and be running (ConflictError).
  BatchWriter(const std::filesystem::path& file, std::int64_t session_id);
  BatchWriter(const BatchWriter&) = delete;
  BatchWriter& operator=(const BatchWriter&) = delete;

  // All of `batch` or nothing (StoreError; the database is then as before).
  void write(const Batch& batch);
  void record_log_hz(double log_hz);

  enum class Checkpoint { kPassive, kTruncate };
  // Copies the WAL into the database; kTruncate also empties the WAL file but only if no
  // reader is in the way (it never waits). Returns false if it could not complete.
  bool checkpoint(Checkpoint mode);
  // Bytes in the WAL after the last commit (0 once a checkpoint let the WAL restart).
  [[nodiscard]] std::uint64_t wal_bytes() const noexcept { return wal_frames_ * frame_bytes_; }
  // Bytes the store can still grow into (store_room.hpp) under the size cap `max_db_bytes`.
  [[nodiscard]] std::uint64_t room_bytes(std::uint64_t max_db_bytes) {
    return store_room_bytes(db_, max_db_bytes);
  }
  // Caps the database's size (0 = no cap): beyond it a commit fails like on a full disk.
  void limit_size(std::uint64_t max_db_bytes) { limit_database_size(db_, max_db_bytes); }

 private:
  static int on_wal_commit(void* self, sqlite3* db, const char* schema, int frames);

  std::int64_t session_id_;
  Database db_;
  std::uint64_t frame_bytes_ = 0;
  std::uint64_t wal_frames_ = 0;
  Statement insert_sample_;
  Statement insert_event_;
  Statement insert_param_;
  Statement insert_box_;
  Statement insert_box_sample_;
  Statement update_session_;
  Statement upsert_live_param_;
  Statement upsert_overview_;
};

}  // namespace krhr::store
