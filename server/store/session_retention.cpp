#include <cmath>
#include <string>

#include "server/store/session_store.hpp"
#include "server/store/statement.hpp"
#include "server/store/store_error.hpp"
#include "server/store/store_room.hpp"
#include "server/store/transaction.hpp"
#include "server/store/utc_time.hpp"

namespace krhr::store {

namespace {
constexpr std::int64_t kDeleteChunkRows = 20000;
}  // namespace

std::uint64_t SessionStore::used_bytes() {
  const std::int64_t pages =
      db_.query_int("PRAGMA page_count") - db_.query_int("PRAGMA freelist_count");
  return static_cast<std::uint64_t>(pages * db_.query_int("PRAGMA page_size"));
}

RetentionResult SessionStore::apply_retention(const RetentionPolicy& policy,
                                              std::chrono::system_clock::time_point now) {
  if (!(std::isfinite(policy.max_age_days) && policy.max_age_days >= 0)) {
    throw BadRequestError("retention max_age_days must be >= 0 (0 = no limit), not " +
                          std::to_string(policy.max_age_days));
  }
  RetentionResult result;
  result.bytes_before = used_bytes();
  // Only ended sessions are candidates: the running one (and any still open) never goes.
  Statement oldest(db_,
                   "SELECT id FROM sessions WHERE end_reason IS NOT NULL"
                   " AND (? IS NULL OR ended_at < ?) ORDER BY started_at, id LIMIT 1");
  // A session's samples go in short transactions of their own, so the session writer, which
  // commits every 100 ms on another connection, never waits long for the write lock.
  Statement remove_samples(db_,
                           "DELETE FROM samples WHERE rowid IN (SELECT rowid FROM samples"
                           " WHERE session_id = ? LIMIT ?)");
  Statement remove(db_, "DELETE FROM sessions WHERE id = ? AND end_reason IS NOT NULL");
  const auto delete_oldest = [&](const std::optional<std::string>& ended_before) {
    oldest.reset();
    oldest.bind(1, ended_before).bind(2, ended_before);
    if (!oldest.step()) return false;
    const std::int64_t id = oldest.column_int64(0);
    oldest.reset();
    for (std::int64_t removed = kDeleteChunkRows; removed == kDeleteChunkRows;) {
      Transaction transaction(db_);
      remove_samples.bind(1, id).bind(2, kDeleteChunkRows).run();
      removed = db_.changes();
      transaction.commit();
    }
    Transaction transaction(db_);
    remove.bind(1, id).run();
    transaction.commit();
    result.deleted_sessions.push_back(id);
    return true;
  };
  if (policy.max_age_days > 0) {
    const auto age = std::chrono::duration_cast<std::chrono::system_clock::duration>(
        std::chrono::duration<double, std::ratio<86400>>(policy.max_age_days));
    const std::optional<std::string> cutoff = utc_iso8601(now - age);
    while (delete_oldest(cutoff)) {
    }
  }
  if (policy.max_total_bytes > 0) {
    while (used_bytes() > policy.max_total_bytes && delete_oldest(std::nullopt)) {
    }
  }
  if (policy.min_room_bytes > 0) {
    while (store_room_bytes(db_, policy.max_db_bytes) < policy.min_room_bytes &&
           delete_oldest(std::nullopt)) {
    }
  }
  result.bytes_after = used_bytes();
  result.room_after = store_room_bytes(db_, policy.max_db_bytes);
  return result;
}

}  // namespace krhr::store
