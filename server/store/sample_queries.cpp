#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <ostream>
#include <string>

#include <sqlite3.h>

#include "server/store/field_groups.hpp"
#include "server/store/min_max_decimator.hpp"
#include "server/store/sample_columns.hpp"
#include "server/store/sample_overview.hpp"
#include "server/store/session_store.hpp"
#include "server/store/statement.hpp"
#include "server/store/store_error.hpp"

namespace krhr::store {

namespace {
std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

void check_range(double from_t, double to_t) {
  if (std::isnan(from_t) || std::isnan(to_t)) {
    throw BadRequestError("the time range must be numbers: from_t = " + number_text(from_t) +
                          ", to_t = " + number_text(to_t));
  }
  if (from_t > to_t) {
    throw BadRequestError("from_t = " + number_text(from_t) +
                          " s is after to_t = " + number_text(to_t) + " s");
  }
}

// The columns selected, in the order the groups and columns were named.
std::vector<const FieldColumn*> selected_columns(std::span<const std::string> fields) {
  return resolve_columns(fields);
}

bool is_text(const FieldColumn* column) {
  return column->unit.empty();
}

// Rows of one session in [from_t, to_t] in time order: column 0 is t, then `columns`.
Statement range_query(Database& db, const std::vector<const FieldColumn*>& columns) {
  std::string sql = "SELECT t";
  for (const FieldColumn* c : columns)
    sql.append(", ").append(c->name);
  sql.append(" FROM samples WHERE session_id = ? AND t >= ? AND t <= ? ORDER BY t, rowid");
  return Statement(db, sql);
}

void append_csv_header(const std::vector<const FieldColumn*>& columns, std::string& out) {
  out.append(column_label(kTimeColumn));
  for (const FieldColumn* c : columns)
    out.append(",").append(column_label(*c));
  out.append("\n");
}

// One CSV line of the row `rows` stands on: t in column `first`, then `columns`. Numbers are
// the shortest text that reads back as the same double (std::to_chars), which is also several
// times faster than printf's %.17g.
void append_csv_row(const Statement& rows, int first,
                    const std::vector<const FieldColumn*>& columns, std::string& out) {
  char number[32];
  for (int c = 0; c <= static_cast<int>(columns.size()); ++c) {
    if (c > 0) out.push_back(',');
    if (c > 0 && is_text(columns[static_cast<std::size_t>(c) - 1])) {
      out.append(rows.column_text_view(first + c));
    } else if (!rows.column_is_null(first + c)) {  // a NaN logged as NULL stays an empty field
      const auto r = std::to_chars(number, number + sizeof number, rows.column_double(first + c));
      out.append(number, static_cast<std::size_t>(r.ptr - number));
    }
  }
  out.push_back('\n');
}

// Rows of one session in a range, read whole: t, the numeric columns, the mode.
struct RawRows {
  std::vector<double> t;
  std::vector<std::vector<double>> values;  // per row
  std::vector<std::string> mode;
};

RawRows read_rows(Database& db, const std::vector<const FieldColumn*>& columns, std::int64_t id,
                  double from_t, double to_t) {
  RawRows out;
  if (!(from_t <= to_t)) return out;
  Statement rows = range_query(db, columns);
  rows.bind(1, id).bind(2, from_t).bind(3, to_t);
  while (rows.step()) {
    out.t.push_back(rows.column_double(0));
    std::vector<double>& v = out.values.emplace_back();
    std::string mode;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (is_text(columns[c])) {
        mode = rows.column_text(static_cast<int>(c) + 1);
      } else {
        v.push_back(rows.column_double(static_cast<int>(c) + 1));
      }
    }
    out.mode.push_back(std::move(mode));
  }
  return out;
}

// A read transaction (RAII): the statements inside see one snapshot of the database, so rows
// and buckets that the writer commits meanwhile are not counted twice or missed.
class ReadSnapshot {
 public:
  explicit ReadSnapshot(Database& db) : db_(db) { db_.exec("BEGIN DEFERRED"); }
  ~ReadSnapshot() {
    if (sqlite3_get_autocommit(db_.handle()) == 0) {
      sqlite3_exec(db_.handle(), "COMMIT", nullptr, nullptr, nullptr);
    }
  }
  ReadSnapshot(const ReadSnapshot&) = delete;
  ReadSnapshot& operator=(const ReadSnapshot&) = delete;

 private:
  Database& db_;
};

std::int64_t bucket_bound(double t, bool upper) {
  constexpr double kLimit = 4e18;  // beyond: the whole session
  if (!(t > -kLimit)) return -static_cast<std::int64_t>(kLimit);
  if (!(t < kLimit)) return static_cast<std::int64_t>(kLimit);
  const double b = t / kOverviewBucket_s;
  return static_cast<std::int64_t>(upper ? std::floor(b) : std::ceil(b)) + (upper ? 0 : -1);
}

// The decimated series from the `sample_overview` buckets lying wholly in [from_t, to_t] and
// the rows of the range outside them, read one by one (the edges, and the newest rows of a
// running session). Nothing when the range holds fewer buckets than the result has points to
// fill (the rows are then read one by one): the result is the same as decimating every row,
// except that a bucket lands whole in the output bucket of its first row.
std::optional<SampleSeries> overview_samples(Database& db,
                                             const std::vector<const FieldColumn*>& columns,
                                             SampleSeries series, bool with_mode, std::int64_t id,
                                             double from_t, double to_t, std::size_t max_points) {
  const ReadSnapshot snapshot(db);
  Statement count(db,
                  "SELECT COUNT(*), MIN(t_first), MAX(t_last), SUM(rows) FROM sample_overview"
                  " WHERE session_id = ? AND bucket BETWEEN ? AND ? AND t_first >= ?"
                  " AND t_last <= ?");
  const std::int64_t b_lo = bucket_bound(from_t, false);
  const std::int64_t b_hi = bucket_bound(to_t, true);
  count.bind(1, id).bind(2, b_lo).bind(3, b_hi).bind(4, from_t).bind(5, to_t).step();
  const auto buckets = static_cast<std::size_t>(count.column_int64(0));
  if (buckets == 0 || buckets < max_points / 2) return std::nullopt;
  const double first_t = count.column_double(1);
  const double last_t = count.column_double(2);
  const auto covered = static_cast<std::size_t>(count.column_int64(3));

  const double inf = std::numeric_limits<double>::infinity();
  const RawRows before = read_rows(db, columns, id, from_t, std::nextafter(first_t, -inf));
  const RawRows after = read_rows(db, columns, id, std::nextafter(last_t, inf), to_t);
  series.source_rows = before.t.size() + covered + after.t.size();
  series.decimated = series.source_rows > max_points;
  const double t0 = before.t.empty() ? first_t : before.t.front();
  const double t1 = after.t.empty() ? last_t : after.t.back();
  MinMaxDecimator decimator(t0, t1, max_points / 2, with_mode, series);
  const auto add_rows = [&](const RawRows& r) {
    for (std::size_t i = 0; i < r.t.size(); ++i)
      decimator.add(r.t[i], r.values[i], r.mode[i]);
  };
  add_rows(before);

  std::vector<std::size_t> index;  // of each numeric column in kValueColumns
  for (const FieldColumn* c : columns) {
    if (is_text(c)) continue;
    const auto* at = std::find(kValueColumns.begin(), kValueColumns.end(), c->name);
    index.push_back(static_cast<std::size_t>(at - kValueColumns.begin()));
  }
  std::vector<double> min(index.size()), max(index.size());
  std::vector<std::uint8_t> min_first(index.size());
  Statement rows(db,
                 "SELECT t_first, t_last, rows, mode_first, mode_last, extremes FROM"
                 " sample_overview WHERE session_id = ? AND bucket BETWEEN ? AND ? AND"
                 " t_first >= ? AND t_last <= ? ORDER BY bucket");
  rows.bind(1, id).bind(2, b_lo).bind(3, b_hi).bind(4, from_t).bind(5, to_t);
  OverviewBucket bucket;
  while (rows.step()) {
    if (!bucket.decode_extremes(rows.column_blob(5))) {
      throw StoreError("session " + std::to_string(id) + ": an overview bucket is damaged");
    }
    for (std::size_t k = 0; k < index.size(); ++k) {
      min[k] = bucket.min[index[k]];
      max[k] = bucket.max[index[k]];
      min_first[k] = bucket.min_first[index[k]] ? 1 : 0;
    }
    decimator.add_summary(rows.column_double(0), rows.column_double(1),
                          static_cast<std::size_t>(rows.column_int64(2)), min, max, min_first,
                          rows.column_text_view(3), rows.column_text_view(4));
  }
  add_rows(after);
  decimator.finish();
  return series;
}
}  // namespace

std::size_t SessionStore::sample_rows(std::int64_t id, double from_t, double to_t,
                                      std::size_t limit) {
  check_range(from_t, to_t);
  require_session(id);
  Statement count(db_,
                  "SELECT COUNT(*) FROM (SELECT 1 FROM samples WHERE session_id = ? AND t >= ?"
                  " AND t <= ? LIMIT ?)");
  const auto most = static_cast<std::int64_t>(
      std::min<std::size_t>(limit, std::numeric_limits<std::int64_t>::max()));
  count.bind(1, id).bind(2, from_t).bind(3, to_t).bind(4, most).step();
  return static_cast<std::size_t>(count.column_int64(0));
}

SampleSeries SessionStore::samples(std::int64_t id, double from_t, double to_t,
                                   std::span<const std::string> fields, std::size_t max_points) {
  check_range(from_t, to_t);
  if (max_points == 1) {
    throw BadRequestError("max_points must be 0 (no limit) or at least 2 (a min and a max)");
  }
  const auto columns = selected_columns(fields);
  require_session(id);

  SampleSeries series;
  bool with_mode = false;
  for (const FieldColumn* c : columns) {
    if (is_text(c)) {
      with_mode = true;
    } else {
      series.columns.push_back({std::string(c->name), std::string(c->unit), {}});
    }
  }
  if (max_points >= 2) {
    if (auto fast =
            overview_samples(db_, columns, series, with_mode, id, from_t, to_t, max_points)) {
      return std::move(*fast);
    }
  }

  Statement extent(db_,
                   "SELECT COUNT(*), MIN(t), MAX(t) FROM samples"
                   " WHERE session_id = ? AND t >= ? AND t <= ?");
  extent.bind(1, id).bind(2, from_t).bind(3, to_t).step();
  series.source_rows = static_cast<std::size_t>(extent.column_int64(0));
  if (series.source_rows == 0) return series;
  series.decimated = max_points != 0 && series.source_rows > max_points;

  Statement rows = range_query(db_, columns);
  rows.bind(1, id).bind(2, from_t).bind(3, to_t);
  std::vector<double> values(series.columns.size());
  std::string mode;
  const auto read_row = [&]() {
    std::size_t v = 0;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (is_text(columns[c])) {
        mode = rows.column_text(static_cast<int>(c) + 1);
      } else {
        values[v++] = rows.column_double(static_cast<int>(c) + 1);
      }
    }
  };

  if (!series.decimated) {
    series.t.reserve(series.source_rows);
    while (rows.step()) {
      read_row();
      series.t.push_back(rows.column_double(0));
      if (with_mode) series.mode.push_back(mode);
      for (std::size_t c = 0; c < values.size(); ++c)
        series.columns[c].values.push_back(values[c]);
    }
    return series;
  }
  MinMaxDecimator decimator(extent.column_double(1), extent.column_double(2), max_points / 2,
                            with_mode, series);
  while (rows.step()) {
    read_row();
    decimator.add(rows.column_double(0), values, mode);
  }
  decimator.finish();
  return series;
}

std::size_t SessionStore::count_samples(std::int64_t id, double from_t, double to_t) {
  check_range(from_t, to_t);
  require_session(id);
  Statement count(db_, "SELECT COUNT(*) FROM samples WHERE session_id = ? AND t >= ? AND t <= ?");
  count.bind(1, id).bind(2, from_t).bind(3, to_t).step();
  return static_cast<std::size_t>(count.column_int64(0));
}

void SessionStore::export_csv(std::int64_t id, double from_t, double to_t,
                              std::span<const std::string> fields,
                              const std::function<void(std::string_view line)>& line) {
  check_range(from_t, to_t);
  const auto columns = selected_columns(fields);
  require_session(id);

  std::string text;
  append_csv_header(columns, text);
  line(text);

  Statement rows = range_query(db_, columns);
  rows.bind(1, id).bind(2, from_t).bind(3, to_t);
  while (rows.step()) {
    text.clear();
    append_csv_row(rows, 0, columns, text);
    line(text);
  }
}

bool SessionStore::export_csv_chunk(std::int64_t id, double from_t, double to_t,
                                    std::span<const std::string> fields, CsvExportCursor& cursor,
                                    std::string& out, std::size_t max_bytes) {
  if (cursor.finished) return false;
  const auto columns = selected_columns(fields);
  if (!cursor.header_written) {
    check_range(from_t, to_t);
    require_session(id);
    append_csv_header(columns, out);
    cursor.header_written = true;
    return true;  // the header alone first: errors above come before any byte is sent
  }
  // Short queries from the cursor on, so that no read transaction stays open between chunks.
  // A query ends when the piece is full (its statement is reset, so no read transaction stays
  // open between pieces) or after kRowsPerQuery rows.
  constexpr int kRowsPerQuery = 4096;
  std::string sql = "SELECT rowid, t";
  for (const FieldColumn* c : columns)
    sql.append(", ").append(c->name);
  sql.append(" FROM samples WHERE session_id = ? AND t >= ? AND t <= ?");
  const std::string first_sql = sql + " ORDER BY t, rowid LIMIT ?";
  const std::string next_sql = sql + " AND (t, rowid) > (?, ?) ORDER BY t, rowid LIMIT ?";
  const std::size_t start = out.size();
  std::optional<Statement> next;
  while (out.size() - start < max_bytes) {
    std::optional<Statement> first;
    Statement* query = nullptr;
    if (cursor.has_position) {
      if (!next) next.emplace(db_, next_sql);
      query = &*next;
      query->reset();
      query->bind(4, cursor.last_t).bind(5, cursor.last_rowid).bind(6, kRowsPerQuery);
    } else {
      query = &first.emplace(db_, first_sql);
      query->bind(4, kRowsPerQuery);
    }
    Statement& rows = *query;
    rows.bind(1, id).bind(2, from_t).bind(3, to_t);
    int n = 0;
    bool full = false;
    while (!full && rows.step()) {
      ++n;
      cursor.last_rowid = rows.column_int64(0);
      cursor.last_t = rows.column_double(1);
      cursor.has_position = true;
      append_csv_row(rows, 1, columns, out);
      full = out.size() - start >= max_bytes;
    }
    rows.reset();
    if (!full && n < kRowsPerQuery) {
      cursor.finished = true;
      return false;
    }
  }
  return true;
}

std::size_t SessionStore::read_samples(std::int64_t id, double from_t, double to_t,
                                       SampleCursor& cursor, std::size_t limit,
                                       std::vector<rt::Sample>& out) {
  check_range(from_t, to_t);
  std::string sql = "SELECT rowid, " + sample_select_list() +
                    " FROM samples WHERE session_id = ? AND t >= ? AND t <= ?";
  // After the cursor as a range on the (session_id, t) index, which ends in the rowid: the
  // index seeks to t >= last_t instead of scanning the rows before it.
  sql.append(cursor.has_position ? " AND t >= ? AND (t > ? OR rowid > ?)" : "");
  sql.append(" ORDER BY t, rowid LIMIT ?");
  Statement rows(db_, sql);
  rows.bind(1, id).bind(2, from_t).bind(3, to_t);
  int next = 4;
  if (cursor.has_position) {
    rows.bind(next++, cursor.last_t);
    rows.bind(next++, cursor.last_t);
    rows.bind(next++, cursor.last_rowid);
  }
  rows.bind(next, static_cast<std::int64_t>(limit));
  std::size_t n = 0;
  while (rows.step()) {
    out.push_back(read_sample(rows, 1));
    cursor.last_rowid = rows.column_int64(0);
    cursor.last_t = out.back().t_s;
    cursor.has_position = true;
    ++n;
  }
  return n;
}

std::optional<rt::Sample> SessionStore::sample_at(std::int64_t id, double t_s) {
  if (std::isnan(t_s)) throw BadRequestError("the instant must be a number of seconds");
  const std::string select =
      "SELECT " + sample_select_list() + " FROM samples WHERE session_id = ?";
  Statement before(db_, select + " AND t <= ? ORDER BY t DESC, rowid DESC LIMIT 1");
  if (before.bind(1, id).bind(2, t_s).step()) return read_sample(before, 0);
  Statement first(db_, select + " ORDER BY t, rowid LIMIT 1");
  if (first.bind(1, id).step()) return read_sample(first, 0);
  return std::nullopt;
}

void SessionStore::export_csv(std::int64_t id, double from_t, double to_t,
                              std::span<const std::string> fields, std::ostream& out) {
  export_csv(id, from_t, to_t, fields, [&](std::string_view l) {
    out.write(l.data(), static_cast<std::streamsize>(l.size()));
    if (!out) throw StoreError("CSV export of session " + std::to_string(id) + ": write failed");
  });
}

}  // namespace krhr::store
