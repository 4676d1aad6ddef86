#include "server/store/param_store.hpp"

#include <chrono>

#include "server/store/statement.hpp"
#include "server/store/transaction.hpp"
#include "server/store/utc_time.hpp"

namespace krhr::store {
namespace {

ParamValues set_values(Database& db, std::int64_t set_id) {
  ParamValues values;
  Statement rows(db, "SELECT name, value FROM param_set_values WHERE set_id = ? ORDER BY name");
  rows.bind(1, set_id);
  while (rows.step())
    values.emplace(rows.column_text(0), rows.column_double(1));
  return values;
}

ParamSetRecord read_set(Database& db, const Statement& row) {
  ParamSetRecord r;
  r.id = row.column_int64(0);
  r.name = row.column_text(1);
  r.notes = row.column_text(2);
  r.created_at = row.column_text(3);
  r.updated_at = row.column_text(4);
  r.values = set_values(db, r.id);
  return r;
}

constexpr const char* kSetColumns =
    "SELECT id, name, notes, created_at, updated_at FROM param_sets";

}  // namespace

std::vector<LiveParam> ParamStore::live_values() {
  std::vector<LiveParam> out;
  Statement rows(
      db_, "SELECT name, value, session_id, t, role, updated_at FROM live_params ORDER BY name");
  while (rows.step()) {
    LiveParam p;
    p.name = rows.column_text(0);
    p.value = rows.column_double(1);
    if (!rows.column_is_null(2)) p.session_id = rows.column_int64(2);
    p.t_s = rows.column_optional_double(3);
    p.role = rows.column_text(4);
    p.updated_at = rows.column_text(5);
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<ParamSetRecord> ParamStore::list_sets() {
  std::vector<ParamSetRecord> out;
  Statement rows(db_, std::string(kSetColumns) + " ORDER BY name");
  while (rows.step())
    out.push_back(read_set(db_, rows));
  return out;
}

std::optional<ParamSetRecord> ParamStore::find_set(std::string_view name) {
  Statement row(db_, std::string(kSetColumns) + " WHERE name = ?");
  row.bind(1, name);
  if (!row.step()) return std::nullopt;
  return read_set(db_, row);
}

std::pair<ParamSetRecord, bool> ParamStore::save_set(std::string_view name, std::string_view notes,
                                                     const ParamValues& values) {
  const std::string now = utc_iso8601(std::chrono::system_clock::now());
  bool created = false;
  {
    Transaction transaction(db_);
    Statement find(db_, "SELECT id FROM param_sets WHERE name = ?");
    std::int64_t id = 0;
    if (find.bind(1, name).step()) {
      id = find.column_int64(0);
      Statement update(db_, "UPDATE param_sets SET notes = ?, updated_at = ? WHERE id = ?");
      update.bind(1, notes).bind(2, now).bind(3, id).run();
      Statement clear(db_, "DELETE FROM param_set_values WHERE set_id = ?");
      clear.bind(1, id).run();
    } else {
      Statement insert(db_,
                       "INSERT INTO param_sets (name, notes, created_at, updated_at)"
                       " VALUES (?, ?, ?, ?)");
      insert.bind(1, name).bind(2, notes).bind(3, now).bind(4, now).run();
      id = db_.last_insert_rowid();
      created = true;
    }
    Statement insert(db_, "INSERT INTO param_set_values (set_id, name, value) VALUES (?, ?, ?)");
    insert.bind(1, id);
    for (const auto& [key, value] : values)
      insert.bind(2, key).bind(3, value).run();
    transaction.commit();
  }
  return {*find_set(name), created};
}

bool ParamStore::delete_set(std::string_view name) {
  Statement remove(db_, "DELETE FROM param_sets WHERE name = ?");
  remove.bind(1, name).run();
  return db_.changes() > 0;
}

std::vector<ParamHistoryEntry> ParamStore::history(std::string_view name, int limit) {
  std::vector<ParamHistoryEntry> out;
  Statement rows(db_,
                 "SELECT c.session_id, c.t, strftime('%Y-%m-%dT%H:%M:%fZ', s.started_at,"
                 " printf('%+.3f seconds', c.t)), c.old_value, c.new_value, c.role"
                 " FROM param_changes c JOIN sessions s ON s.id = c.session_id"
                 " WHERE c.name = ? ORDER BY c.session_id DESC, c.t DESC, c.id DESC LIMIT ?");
  rows.bind(1, name).bind(2, limit);
  while (rows.step()) {
    ParamHistoryEntry e;
    e.session_id = rows.column_int64(0);
    e.t_s = rows.column_double(1);
    e.at = rows.column_text(2);
    e.old_value = rows.column_optional_double(3);
    e.new_value = rows.column_optional_double(4);
    e.role = rows.column_text(5);
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace krhr::store
