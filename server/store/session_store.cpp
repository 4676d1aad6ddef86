#include "server/store/session_store.hpp"

#include <unistd.h>

#include <cmath>
#include <string>

#include "server/store/statement.hpp"
#include "server/store/store_connection.hpp"
#include "server/store/store_error.hpp"
#include "server/store/transaction.hpp"
#include "server/store/utc_time.hpp"

namespace krhr::store {

namespace {
std::string host_name() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return {};
  return name;
}
}  // namespace

SessionStore::SessionStore(const std::filesystem::path& file, Open open)
    : db_(open_store_connection(
          file, open == Open::kQuickCheck ? StoreCheck::kQuickCheck : StoreCheck::kNone)) {}

std::string SessionStore::now_text() const {
  return utc_iso8601(std::chrono::system_clock::now());
}

void SessionStore::require_session(std::int64_t id) {
  Statement find(db_, "SELECT 1 FROM sessions WHERE id = ?");
  if (!find.bind(1, id).step()) {
    throw NotFoundError("session " + std::to_string(id) + " does not exist");
  }
}

int SessionStore::close_crashed_sessions() {
  Transaction transaction(db_);
  db_.exec(
      "UPDATE sessions SET end_reason = 'crashed',"
      " ended_at = strftime('%Y-%m-%dT%H:%M:%fZ', started_at, printf('%+.3f seconds',"
      "   COALESCE((SELECT MAX(t) FROM samples WHERE session_id = sessions.id), 0)))"
      " WHERE end_reason IS NULL");
  const auto closed = static_cast<int>(db_.changes());
  transaction.commit();
  return closed;
}

std::int64_t SessionStore::begin_session(std::string_view software_version,
                                         std::string_view config_json, double sample_rate_hz) {
  if (!(std::isfinite(sample_rate_hz) && sample_rate_hz > 0)) {
    throw BadRequestError("sample_rate_hz must be a positive number of Hz, not " +
                          std::to_string(sample_rate_hz));
  }
  if (running_) {
    Statement open(db_, "SELECT 1 FROM sessions WHERE id = ? AND end_reason IS NULL");
    if (open.bind(1, *running_).step()) {
      throw ConflictError("session " + std::to_string(*running_) +
                          " is still running; end it before beginning another");
    }
    running_.reset();  // ended through another connection
  }
  close_crashed_sessions();
  Statement insert(db_,
                   "INSERT INTO sessions (started_at, software_version, config_json,"
                   " sample_rate_hz, host) VALUES (?, ?, ?, ?, ?)");
  insert.bind(1, now_text())
      .bind(2, software_version)
      .bind(3, config_json.empty() ? std::string_view("{}") : config_json)
      .bind(4, sample_rate_hz)
      .bind(5, host_name())
      .run();
  running_ = db_.last_insert_rowid();
  return *running_;
}

void SessionStore::end_session(std::int64_t id, EndReason reason, std::string_view detail,
                               std::uint64_t samples_lost) {
  Transaction transaction(db_);
  Statement find(db_, "SELECT end_reason FROM sessions WHERE id = ?");
  if (!find.bind(1, id).step()) {
    throw NotFoundError("session " + std::to_string(id) + " does not exist");
  }
  if (!find.column_is_null(0)) {
    throw ConflictError("session " + std::to_string(id) + " has already ended (" +
                        find.column_text(0) + ")");
  }
  Statement update(db_,
                   "UPDATE sessions SET ended_at = ?, end_reason = ?, end_detail = ?,"
                   " samples_lost = samples_lost + ? WHERE id = ?");
  update.bind(1, now_text())
      .bind_static(2, to_string(reason))
      .bind(3, detail)
      .bind(4, static_cast<std::int64_t>(samples_lost))
      .bind(5, id)
      .run();
  transaction.commit();
  if (running_ == id) running_.reset();
}

void SessionStore::set_notes(std::int64_t id, std::string_view notes) {
  Statement update(db_, "UPDATE sessions SET notes = ? WHERE id = ?");
  update.bind(1, notes).bind(2, id).run();
  if (db_.changes() == 0) throw NotFoundError("session " + std::to_string(id) + " does not exist");
}

void SessionStore::delete_session(std::int64_t id) {
  Transaction transaction(db_);
  Statement find(db_, "SELECT end_reason IS NULL FROM sessions WHERE id = ?");
  if (!find.bind(1, id).step()) {
    throw NotFoundError("session " + std::to_string(id) + " does not exist");
  }
  if (find.column_int64(0) != 0) {
    throw ConflictError("session " + std::to_string(id) +
                        " is running; it can be deleted once it has ended");
  }
  Statement remove(db_, "DELETE FROM sessions WHERE id = ?");
  remove.bind(1, id).run();
  transaction.commit();
}

}  // namespace krhr::store
