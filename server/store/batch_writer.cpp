#include "server/store/batch_writer.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <string>

#include "server/store/sample_columns.hpp"
#include "server/store/store_connection.hpp"
#include "server/store/store_error.hpp"
#include "server/store/transaction.hpp"
#include "server/store/utc_time.hpp"

namespace krhr::store {

namespace {
Database open_for_session(const std::filesystem::path& file, std::int64_t session_id) {
  Database db = open_store_connection(file);
  Statement find(db, "SELECT end_reason FROM sessions WHERE id = ?");
  if (!find.bind(1, session_id).step()) {
    throw NotFoundError("session " + std::to_string(session_id) + " does not exist");
  }
  if (!find.column_is_null(0)) {
    throw ConflictError("session " + std::to_string(session_id) + " has ended (" +
                        find.column_text(0) + "); a writer needs a running session");
  }
  return db;
}
}  // namespace

BatchWriter::BatchWriter(const std::filesystem::path& file, std::int64_t session_id)
    : session_id_(session_id),
      db_(open_for_session(file, session_id)),
      insert_sample_(db_, sample_insert_sql("samples", "session_id")),
      insert_event_(db_,
                    "INSERT INTO events (session_id, t, kind, code, detail, name, text, role,"
                    " old_value, new_value) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"),
      insert_param_(db_,
                    "INSERT INTO param_changes (session_id, t, name, old_value, new_value, unit,"
                    " role) VALUES (?, ?, ?, ?, ?, ?, ?)"),
      insert_box_(db_,
                  "INSERT INTO black_boxes (session_id, t_fault, fault_code, fault_text)"
                  " VALUES (?, ?, ?, ?)"),
      insert_box_sample_(db_, sample_insert_sql("black_box_samples", "black_box_id")),
      update_session_(db_,
                      "UPDATE sessions SET sample_count = sample_count + ?,"
                      " last_t = MAX(COALESCE(last_t, ?), ?) WHERE id = ?"),
      upsert_live_param_(db_,
                         "INSERT INTO live_params (name, value, session_id, t, role, updated_at)"
                         " VALUES (?, ?, ?, ?, ?, ?) ON CONFLICT (name) DO UPDATE SET"
                         " value = excluded.value, session_id = excluded.session_id,"
                         " t = excluded.t, role = excluded.role, updated_at = excluded.updated_at"),
      upsert_overview_(db_,
                       "INSERT OR REPLACE INTO sample_overview (session_id, bucket, t_first,"
                       " t_last, rows, mode_first, mode_last, extremes)"
                       " VALUES (?, ?, ?, ?, ?, ?, ?, ?)") {
  frame_bytes_ = static_cast<std::uint64_t>(db_.query_int("PRAGMA page_size")) + 24;
  sqlite3_wal_hook(db_.handle(), &BatchWriter::on_wal_commit, this);
  insert_sample_.bind(1, session_id_);
  insert_event_.bind(1, session_id_);
  insert_param_.bind(1, session_id_);
  insert_box_.bind(1, session_id_);
  upsert_live_param_.bind(3, session_id_);
  upsert_overview_.bind(1, session_id_);
}

int BatchWriter::on_wal_commit(void* self, sqlite3*, const char*, int frames) {
  static_cast<BatchWriter*>(self)->wal_frames_ = static_cast<std::uint64_t>(frames);
  return SQLITE_OK;
}

void BatchWriter::record_log_hz(double log_hz) {
  Statement update(db_, "UPDATE sessions SET log_hz = ? WHERE id = ?");
  update.bind(1, log_hz).bind(2, session_id_).run();
}

void BatchWriter::write(const Batch& batch) {
  Transaction transaction(db_);
  double last_t = 0;
  for (const rt::Sample& s : batch.samples) {
    bind_sample(insert_sample_, 2, s);
    insert_sample_.run();
    last_t = std::max(last_t, s.t_s);
  }
  for (const PendingEvent& p : batch.events) {
    const rt::Event& e = p.event;
    insert_event_.bind(2, e.t_s)
        .bind_static(3, rt::to_string(e.kind))
        .bind(4, static_cast<std::int64_t>(e.code))
        .bind(5, static_cast<std::int64_t>(e.detail))
        .bind(6, e.name_view())
        .bind(7, e.text_view())
        .bind_static(8, to_string(p.role))
        .bind(9, e.old_value)
        .bind(10, e.new_value)
        .run();
  }
  const std::string now =
      batch.param_changes.empty() ? std::string() : utc_iso8601(std::chrono::system_clock::now());
  for (const ParamChange& c : batch.param_changes) {
    insert_param_.bind(2, c.t_s)
        .bind(3, c.name)
        .bind(4, c.old_value)
        .bind(5, c.new_value)
        .bind(6, c.unit)
        .bind_static(7, to_string(c.role))
        .run();
    upsert_live_param_.bind(1, c.name)
        .bind(2, c.new_value)
        .bind(4, c.t_s)
        .bind_static(5, to_string(c.role))
        .bind(6, now)
        .run();
  }
  const auto write_bucket = [this](const OverviewBucket& b) {
    upsert_overview_.bind(2, b.bucket)
        .bind(3, b.t_first)
        .bind(4, b.t_last)
        .bind(5, b.rows)
        .bind(6, b.mode_first)
        .bind(7, b.mode_last)
        .bind_blob(8, b.encode_extremes())
        .run();
  };
  for (const OverviewBucket& b : batch.overview)
    write_bucket(b);
  if (batch.overview_open) write_bucket(*batch.overview_open);
  for (const BlackBox& box : batch.black_boxes) {
    insert_box_.bind(2, box.t_fault_s)
        .bind(3, static_cast<std::int64_t>(box.fault_code))
        .bind(4, box.fault_text)
        .run();
    insert_box_sample_.bind(1, db_.last_insert_rowid());
    for (const rt::Sample& s : box.samples) {
      bind_sample(insert_box_sample_, 2, s);
      insert_box_sample_.run();
    }
  }
  if (!batch.samples.empty()) {
    update_session_.bind(1, static_cast<std::int64_t>(batch.samples.size()))
        .bind(2, last_t)
        .bind(3, last_t)
        .bind(4, session_id_)
        .run();
  }
  transaction.commit();
}

bool BatchWriter::checkpoint(Checkpoint mode) {
  const bool truncate = mode == Checkpoint::kTruncate;
  // TRUNCATE would wait for readers through the busy handler; the writer must not stall.
  if (truncate) db_.set_busy_timeout_ms(0);
  const int rc = sqlite3_wal_checkpoint_v2(
      db_.handle(), nullptr, truncate ? SQLITE_CHECKPOINT_TRUNCATE : SQLITE_CHECKPOINT_PASSIVE,
      nullptr, nullptr);
  if (truncate) db_.set_busy_timeout_ms(kBusyTimeout_ms);
  if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) return false;
  if (rc != SQLITE_OK) db_.fail(rc, "WAL checkpoint");
  return true;
}

}  // namespace krhr::store
