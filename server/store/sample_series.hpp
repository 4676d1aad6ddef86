#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace krhr::store {

struct SeriesColumn {
  std::string name;  // SQL column, e.g. "p_x"
  std::string unit;  // "m"
  std::vector<double> values;
};

// Columns of samples over a time range, as the review API returns them: one shared time axis,
// one vector per numeric column, and the mode names if `mode` was asked for.
struct SampleSeries {
  std::vector<double> t;
  std::vector<SeriesColumn> columns;
  std::vector<std::string> mode;  // one per row, or empty
  std::size_t source_rows = 0;    // rows in the range before decimation
  bool decimated = false;
};

}  // namespace krhr::store
