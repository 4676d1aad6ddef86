#include <cmath>
#include <string>

#include "server/store/session_store.hpp"
#include "server/store/statement.hpp"
#include "server/store/store_error.hpp"
#include "server/store/transaction.hpp"

namespace krhr::store {

namespace {
constexpr std::size_t kMaxNameBytes = 128;

void check_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxNameBytes) {
    throw BadRequestError("a program name has 1 to " + std::to_string(kMaxNameBytes) +
                          " bytes, not " + std::to_string(name.size()));
  }
}

void check_waypoint(std::size_t index, const Waypoint& w) {
  const auto where = [&](std::string_view field) {
    return "waypoint " + std::to_string(index) + ": " + std::string(field);
  };
  for (double v : w.p_m) {
    if (!std::isfinite(v)) throw BadRequestError(where("p_m must be finite"));
  }
  for (double v : w.quat_wxyz) {
    if (!std::isfinite(v)) throw BadRequestError(where("quat_wxyz must be finite"));
  }
  if (!std::isfinite(w.gripper_opening_m)) {
    throw BadRequestError(where("gripper_opening_m must be finite"));
  }
  if (!(std::isfinite(w.dwell_s) && w.dwell_s >= 0)) {
    throw BadRequestError(where("dwell_s must be >= 0 s, not " + std::to_string(w.dwell_s)));
  }
  if (w.speed_m_s && !(std::isfinite(*w.speed_m_s) && *w.speed_m_s > 0)) {
    throw BadRequestError(
        where("speed_m_s must be > 0 m/s or unset, not " + std::to_string(*w.speed_m_s)));
  }
  if (w.blend_m && !(std::isfinite(*w.blend_m) && *w.blend_m >= 0)) {
    throw BadRequestError(
        where("blend_m must be >= 0 m or unset, not " + std::to_string(*w.blend_m)));
  }
}

void check_program(std::string_view name, std::span<const Waypoint> waypoints) {
  check_name(name);
  for (std::size_t i = 0; i < waypoints.size(); ++i)
    check_waypoint(i, waypoints[i]);
}

std::string not_found(std::string_view name) {
  return "program '" + std::string(name) + "' does not exist";
}

std::string not_found(std::int64_t id) {
  return "program " + std::to_string(id) + " does not exist";
}

std::string name_taken(std::string_view name) {
  return "a program named '" + std::string(name) + "' exists already";
}

// Replaces the waypoints of program `id` (inside the caller's transaction).
void write_waypoints(Database& db, std::int64_t id, std::span<const Waypoint> waypoints) {
  Statement clear(db, "DELETE FROM waypoints WHERE program_id = ?");
  clear.bind(1, id).run();
  Statement insert(db,
                   "INSERT INTO waypoints (program_id, idx, p_x, p_y, p_z, q_w, q_x, q_y, q_z,"
                   " gripper_opening, dwell_s, speed_m_s, blend_m) VALUES (?, ?, ?, ?, ?, ?, ?,"
                   " ?, ?, ?, ?, ?, ?)");
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const Waypoint& w = waypoints[i];
    insert.bind(1, id).bind(2, static_cast<std::int64_t>(i));
    for (int k = 0; k < 3; ++k)
      insert.bind(3 + k, w.p_m[static_cast<std::size_t>(k)]);
    for (int k = 0; k < 4; ++k)
      insert.bind(6 + k, w.quat_wxyz[static_cast<std::size_t>(k)]);
    insert.bind(10, w.gripper_opening_m)
        .bind(11, w.dwell_s)
        .bind(12, w.speed_m_s)
        .bind(13, w.blend_m)
        .run();
  }
}

// The program of the row `find` stands on (id, name, created_at, updated_at), with its waypoints.
Program read_program(Database& db, const Statement& find) {
  Program program;
  program.id = find.column_int64(0);
  program.name = find.column_text(1);
  program.created_at = find.column_text(2);
  program.updated_at = find.column_text(3);
  Statement points(db,
                   "SELECT p_x, p_y, p_z, q_w, q_x, q_y, q_z, gripper_opening, dwell_s,"
                   " speed_m_s, blend_m FROM waypoints WHERE program_id = ? ORDER BY idx");
  points.bind(1, program.id);
  while (points.step()) {
    Waypoint& w = program.waypoints.emplace_back();
    for (int k = 0; k < 3; ++k)
      w.p_m[static_cast<std::size_t>(k)] = points.column_double(k);
    for (int k = 0; k < 4; ++k) {
      w.quat_wxyz[static_cast<std::size_t>(k)] = points.column_double(3 + k);
    }
    w.gripper_opening_m = points.column_double(7);
    w.dwell_s = points.column_double(8);
    w.speed_m_s = points.column_optional_double(9);
    w.blend_m = points.column_optional_double(10);
  }
  return program;
}
}  // namespace

std::int64_t SessionStore::save_program(std::string_view name,
                                        std::span<const Waypoint> waypoints) {
  check_program(name, waypoints);
  const std::string now = now_text();
  Transaction transaction(db_);
  Statement upsert(db_,
                   "INSERT INTO programs (name, created_at, updated_at) VALUES (?, ?, ?)"
                   " ON CONFLICT (name) DO UPDATE SET updated_at = excluded.updated_at"
                   " RETURNING id");
  upsert.bind(1, name).bind(2, now).bind(3, now);
  if (!upsert.step()) {
    throw StoreError(path().string() + ": saving program '" + std::string(name) +
                     "' returned no id");
  }
  const std::int64_t id = upsert.column_int64(0);
  upsert.run();
  write_waypoints(db_, id, waypoints);
  transaction.commit();
  return id;
}

std::int64_t SessionStore::create_program(std::string_view name,
                                          std::span<const Waypoint> waypoints) {
  check_program(name, waypoints);
  const std::string now = now_text();
  Transaction transaction(db_);
  Statement find(db_, "SELECT 1 FROM programs WHERE name = ?");
  if (find.bind(1, name).step()) throw ConflictError(name_taken(name));
  Statement insert(db_, "INSERT INTO programs (name, created_at, updated_at) VALUES (?, ?, ?)");
  insert.bind(1, name).bind(2, now).bind(3, now).run();
  const std::int64_t id = db_.last_insert_rowid();
  write_waypoints(db_, id, waypoints);
  transaction.commit();
  return id;
}

void SessionStore::update_program(std::int64_t id, std::string_view name,
                                  std::span<const Waypoint> waypoints) {
  check_program(name, waypoints);
  Transaction transaction(db_);
  Statement find(db_, "SELECT 1 FROM programs WHERE id = ?");
  if (!find.bind(1, id).step()) throw NotFoundError(not_found(id));
  Statement other(db_, "SELECT 1 FROM programs WHERE name = ? AND id <> ?");
  if (other.bind(1, name).bind(2, id).step()) throw ConflictError(name_taken(name));
  Statement update(db_, "UPDATE programs SET name = ?, updated_at = ? WHERE id = ?");
  update.bind(1, name).bind(2, now_text()).bind(3, id).run();
  write_waypoints(db_, id, waypoints);
  transaction.commit();
}

Program SessionStore::load_program(std::string_view name) {
  Statement find(db_, "SELECT id, name, created_at, updated_at FROM programs WHERE name = ?");
  if (!find.bind(1, name).step()) throw NotFoundError(not_found(name));
  return read_program(db_, find);
}

Program SessionStore::load_program_by_id(std::int64_t id) {
  Statement find(db_, "SELECT id, name, created_at, updated_at FROM programs WHERE id = ?");
  if (!find.bind(1, id).step()) throw NotFoundError(not_found(id));
  return read_program(db_, find);
}

std::vector<ProgramSummary> SessionStore::list_programs() {
  Statement query(db_,
                  "SELECT p.id, p.name, p.created_at, p.updated_at,"
                  " (SELECT COUNT(*) FROM waypoints w WHERE w.program_id = p.id)"
                  " FROM programs p ORDER BY p.name");
  std::vector<ProgramSummary> programs;
  while (query.step()) {
    programs.push_back({query.column_int64(0), query.column_text(1), query.column_text(2),
                        query.column_text(3), query.column_int64(4)});
  }
  return programs;
}

void SessionStore::delete_program(std::string_view name) {
  Statement remove(db_, "DELETE FROM programs WHERE name = ?");
  remove.bind(1, name).run();
  if (db_.changes() == 0) throw NotFoundError(not_found(name));
}

void SessionStore::delete_program_by_id(std::int64_t id) {
  Statement remove(db_, "DELETE FROM programs WHERE id = ?");
  remove.bind(1, id).run();
  if (db_.changes() == 0) throw NotFoundError(not_found(id));
}

void SessionStore::rename_program(std::string_view from, std::string_view to) {
  check_name(to);
  Transaction transaction(db_);
  Statement find(db_, "SELECT id FROM programs WHERE name = ?");
  if (!find.bind(1, from).step()) throw NotFoundError(not_found(from));
  if (from == to) return;
  find.reset();
  if (find.bind(1, to).step()) {
    throw ConflictError("cannot rename program '" + std::string(from) + "' to '" + std::string(to) +
                        "': a program of that name exists");
  }
  Statement rename(db_, "UPDATE programs SET name = ?, updated_at = ? WHERE name = ?");
  rename.bind(1, to).bind(2, now_text()).bind(3, from).run();
  transaction.commit();
}

}  // namespace krhr::store
