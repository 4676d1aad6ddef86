#include <optional>
#include <string>

#include "server/store/sample_columns.hpp"
#include "server/store/session_store.hpp"
#include "server/store/statement.hpp"
#include "server/store/store_error.hpp"

namespace krhr::store {

namespace {
// Columns 0..6 of a session row, as read_summary() decodes them.
constexpr std::string_view kSummaryColumns =
    "s.id, s.started_at, s.ended_at, s.end_reason,"
    " CASE WHEN s.ended_at IS NOT NULL"
    "   THEN round((julianday(s.ended_at) - julianday(s.started_at)) * 86400.0, 3)"
    "   ELSE COALESCE(s.last_t, 0) END,"
    " s.sample_count,"
    " (SELECT COUNT(*) FROM events e WHERE e.session_id = s.id AND e.kind = 'fault')";

void read_summary(const Statement& row, SessionSummary& s) {
  s.id = row.column_int64(0);
  s.started_at = row.column_text(1);
  s.ended_at = row.column_optional_text(2);
  if (const auto reason = row.column_optional_text(3))
    s.end_reason = end_reason_from_string(*reason);
  s.duration_s = row.column_double(4);
  s.sample_count = row.column_int64(5);
  s.fault_count = row.column_int64(6);
}

std::string not_found(std::int64_t id) {
  return "session " + std::to_string(id) + " does not exist";
}
}  // namespace

SessionPage SessionStore::list_sessions(int page, int per_page) {
  if (page < 1) throw BadRequestError("page must be >= 1, not " + std::to_string(page));
  if (per_page < 1 || per_page > 1000) {
    throw BadRequestError("per_page must be 1 to 1000, not " + std::to_string(per_page));
  }
  SessionPage result;
  result.page = page;
  result.per_page = per_page;
  result.total = db_.query_int("SELECT COUNT(*) FROM sessions");
  Statement query(db_, std::string("SELECT ") + std::string(kSummaryColumns) +
                           " FROM sessions s ORDER BY s.id DESC LIMIT ? OFFSET ?");
  query.bind(1, per_page).bind(2, static_cast<std::int64_t>(page - 1) * per_page);
  while (query.step())
    read_summary(query, result.sessions.emplace_back());
  return result;
}

SessionDetails SessionStore::session(std::int64_t id) {
  Statement query(db_, std::string("SELECT ") + std::string(kSummaryColumns) +
                           ", s.software_version, s.config_json, s.notes, s.sample_rate_hz,"
                           " s.log_hz, s.host,"
                           " (SELECT COUNT(*) FROM events e WHERE e.session_id = s.id),"
                           " (SELECT COUNT(*) FROM black_boxes b WHERE b.session_id = s.id),"
                           " s.samples_lost, s.end_detail"
                           " FROM sessions s WHERE s.id = ?");
  if (!query.bind(1, id).step()) throw NotFoundError(not_found(id));
  SessionDetails d;
  read_summary(query, d);
  d.software_version = query.column_text(7);
  d.config_json = query.column_text(8);
  d.notes = query.column_text(9);
  d.sample_rate_hz = query.column_double(10);
  d.log_hz = query.column_optional_double(11);
  d.host = query.column_text(12);
  d.event_count = query.column_int64(13);
  d.black_box_count = query.column_int64(14);
  d.samples_lost = query.column_int64(15);
  d.end_detail = query.column_text(16);
  return d;
}

namespace {
constexpr std::string_view kEventColumns =
    "SELECT id, t, kind, code, detail, name, text, role, old_value, new_value FROM events";

void read_event(const Statement& query, EventRecord& e) {
  e.id = query.column_int64(0);
  e.t_s = query.column_double(1);
  e.kind = query.column_text(2);
  e.code = query.column_int64(3);
  e.detail = query.column_int64(4);
  e.name = query.column_text(5);
  e.text = query.column_text(6);
  e.role = query.column_text(7);
  e.old_value = query.column_optional_double(8);
  e.new_value = query.column_optional_double(9);
}
}  // namespace

std::vector<EventRecord> SessionStore::events(std::int64_t id) {
  require_session(id);
  Statement query(db_, std::string(kEventColumns) + " WHERE session_id = ? ORDER BY t, id");
  query.bind(1, id);
  std::vector<EventRecord> events;
  while (query.step())
    read_event(query, events.emplace_back());
  return events;
}

EventPage SessionStore::events_page(std::int64_t id, std::optional<std::int64_t> after,
                                    std::size_t limit) {
  if (limit < 1) throw BadRequestError("limit must be at least 1");
  require_session(id);
  EventPage page;
  double after_t = 0;
  if (after) {
    Statement find(db_, "SELECT t FROM events WHERE id = ? AND session_id = ?");
    if (!find.bind(1, *after).bind(2, id).step()) {
      throw BadRequestError("after = " + std::to_string(*after) + " is not an event of session " +
                            std::to_string(id) + " (use the `next` of the previous page)");
    }
    after_t = find.column_double(0);
  }
  // Keyset paging in the list's order (t, id): no offset to skip, no gap or repeat when events
  // are added meanwhile. One row more than asked says whether another page follows.
  Statement query(db_, std::string(kEventColumns) +
                           " WHERE session_id = ? AND (? IS NULL OR t > ? OR (t = ? AND id > ?))"
                           " ORDER BY t, id LIMIT ?");
  const std::optional<double> t0 = after ? std::optional<double>(after_t) : std::nullopt;
  query.bind(1, id)
      .bind(2, t0)
      .bind(3, after_t)
      .bind(4, after_t)
      .bind(5, after.value_or(0))
      .bind(6, static_cast<std::int64_t>(limit) + 1);
  while (query.step())
    read_event(query, page.events.emplace_back());
  if (page.events.size() > limit) {
    page.events.pop_back();
    page.next = page.events.back().id;
  }
  return page;
}

std::vector<ParamChangeRecord> SessionStore::param_changes(std::int64_t id) {
  require_session(id);
  Statement query(db_,
                  "SELECT id, t, name, old_value, new_value, unit, role FROM param_changes"
                  " WHERE session_id = ? ORDER BY t, id");
  query.bind(1, id);
  std::vector<ParamChangeRecord> changes;
  while (query.step()) {
    ParamChangeRecord& c = changes.emplace_back();
    c.id = query.column_int64(0);
    c.t_s = query.column_double(1);
    c.name = query.column_text(2);
    c.old_value = query.column_optional_double(3);
    c.new_value = query.column_optional_double(4);
    c.unit = query.column_text(5);
    c.role = query.column_text(6);
  }
  return changes;
}

std::vector<BlackBoxRecord> SessionStore::black_boxes(std::int64_t id) {
  require_session(id);
  Statement query(db_,
                  "SELECT b.id, b.session_id, b.t_fault, b.fault_code, b.fault_text,"
                  " (SELECT COUNT(*) FROM black_box_samples x WHERE x.black_box_id = b.id)"
                  " FROM black_boxes b WHERE b.session_id = ? ORDER BY b.t_fault, b.id");
  query.bind(1, id);
  std::vector<BlackBoxRecord> boxes;
  while (query.step()) {
    BlackBoxRecord& b = boxes.emplace_back();
    b.id = query.column_int64(0);
    b.session_id = query.column_int64(1);
    b.t_fault_s = query.column_double(2);
    b.fault_code = query.column_int64(3);
    b.fault_text = query.column_text(4);
    b.sample_count = query.column_int64(5);
  }
  return boxes;
}

std::vector<rt::Sample> SessionStore::black_box_samples(std::int64_t black_box_id) {
  Statement find(db_, "SELECT 1 FROM black_boxes WHERE id = ?");
  if (!find.bind(1, black_box_id).step()) {
    throw NotFoundError("black box " + std::to_string(black_box_id) + " does not exist");
  }
  Statement query(db_, "SELECT " + sample_select_list() +
                           " FROM black_box_samples WHERE black_box_id = ? ORDER BY t, rowid");
  query.bind(1, black_box_id);
  std::vector<rt::Sample> samples;
  while (query.step())
    samples.push_back(read_sample(query, 0));
  return samples;
}

}  // namespace krhr::store
