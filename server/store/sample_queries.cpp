#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

#include "server/store/field_groups.hpp"
#include "server/store/min_max_decimator.hpp"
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
}  // namespace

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

  std::string text = column_label(kTimeColumn);
  for (const FieldColumn* c : columns)
    text.append(",").append(column_label(*c));
  text.append("\n");
  line(text);

  Statement rows = range_query(db_, columns);
  rows.bind(1, id).bind(2, from_t).bind(3, to_t);
  char number[32];
  while (rows.step()) {
    text.clear();
    for (int c = 0; c <= static_cast<int>(columns.size()); ++c) {
      if (c > 0) text.push_back(',');
      if (c > 0 && is_text(columns[static_cast<std::size_t>(c) - 1])) {
        text.append(rows.column_text(c));
      } else if (!rows.column_is_null(c)) {  // a NaN logged as NULL stays an empty field
        std::snprintf(number, sizeof number, "%.17g", rows.column_double(c));
        text.append(number);
      }
    }
    text.push_back('\n');
    line(text);
  }
}

void SessionStore::export_csv(std::int64_t id, double from_t, double to_t,
                              std::span<const std::string> fields, std::ostream& out) {
  export_csv(id, from_t, to_t, fields, [&](std::string_view l) {
    out.write(l.data(), static_cast<std::streamsize>(l.size()));
    if (!out) throw StoreError("CSV export of session " + std::to_string(id) + ": write failed");
  });
}

}  // namespace krhr::store
