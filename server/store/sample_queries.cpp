#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

#include "server/store/field_groups.hpp"
#include "server/store/min_max_decimator.hpp"
#include "server/store/sample_columns.hpp"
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

// The columns selected, in the order the field groups were named.
std::vector<const FieldColumn*> selected_columns(std::span<const std::string> fields) {
  std::vector<const FieldColumn*> columns;
  for (const FieldGroup* group : resolve_field_groups(fields)) {
    for (const FieldColumn& c : group->columns)
      columns.push_back(&c);
  }
  return columns;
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

// One CSV line of the row `rows` stands on: t in column `first`, then `columns`.
void append_csv_row(const Statement& rows, int first,
                    const std::vector<const FieldColumn*>& columns, std::string& out) {
  char number[32];
  for (int c = 0; c <= static_cast<int>(columns.size()); ++c) {
    if (c > 0) out.push_back(',');
    if (c > 0 && is_text(columns[static_cast<std::size_t>(c) - 1])) {
      out.append(rows.column_text(first + c));
    } else if (!rows.column_is_null(first + c)) {  // a NaN logged as NULL stays an empty field
      const int n = std::snprintf(number, sizeof number, "%.17g", rows.column_double(first + c));
      out.append(number, static_cast<std::size_t>(n));
    }
  }
  out.push_back('\n');
}
}  // namespace

std::size_t SessionStore::sample_rows(std::int64_t id, double from_t, double to_t) {
  check_range(from_t, to_t);
  require_session(id);
  Statement count(db_, "SELECT COUNT(*) FROM samples WHERE session_id = ? AND t >= ? AND t <= ?");
  count.bind(1, id).bind(2, from_t).bind(3, to_t).step();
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
  constexpr int kRowsPerQuery = 512;
  std::string sql = "SELECT rowid, t";
  for (const FieldColumn* c : columns)
    sql.append(", ").append(c->name);
  sql.append(" FROM samples WHERE session_id = ? AND t >= ? AND t <= ?");
  const std::string first_sql = sql + " ORDER BY t, rowid LIMIT ?";
  const std::string next_sql = sql + " AND (t, rowid) > (?, ?) ORDER BY t, rowid LIMIT ?";
  const std::size_t start = out.size();
  while (out.size() - start < max_bytes) {
    Statement rows(db_, cursor.has_position ? next_sql : first_sql);
    rows.bind(1, id).bind(2, from_t).bind(3, to_t);
    if (cursor.has_position) {
      rows.bind(4, cursor.last_t).bind(5, cursor.last_rowid).bind(6, kRowsPerQuery);
    } else {
      rows.bind(4, kRowsPerQuery);
    }
    int n = 0;
    while (rows.step()) {
      ++n;
      cursor.last_rowid = rows.column_int64(0);
      cursor.last_t = rows.column_double(1);
      cursor.has_position = true;
      append_csv_row(rows, 1, columns, out);
    }
    if (n < kRowsPerQuery) {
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

void SessionStore::export_csv(std::int64_t id, double from_t, double to_t,
                              std::span<const std::string> fields, std::ostream& out) {
  export_csv(id, from_t, to_t, fields, [&](std::string_view l) {
    out.write(l.data(), static_cast<std::streamsize>(l.size()));
    if (!out) throw StoreError("CSV export of session " + std::to_string(id) + ": write failed");
  });
}

}  // namespace krhr::store
