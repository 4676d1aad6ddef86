#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "control/rt/sample.hpp"
#include "server/store/sample_columns.hpp"

namespace krhr::store {

// The width of the `sample_overview` buckets: bucket = floor(t / width).
inline constexpr double kOverviewBucket_s = 0.25;

// One row of `sample_overview`: the stored samples of one time bucket summarised by the
// extremes of every value column (kValueColumns order) and whether each minimum came before
// its maximum, so that min/max decimation of buckets gives what it gives of the rows.
struct OverviewBucket {
  std::int64_t bucket = 0;
  double t_first = 0;
  double t_last = 0;
  std::int64_t rows = 0;
  std::string mode_first;
  std::string mode_last;
  SampleValues min{};
  SampleValues max{};
  std::array<bool, kValueColumns.size()> min_first{};

  // The `extremes` blob (layout in schema/migrations/0006_params_and_overview.sql).
  [[nodiscard]] std::string encode_extremes() const;
  // Fills min, max and min_first from a blob; false when it has the wrong size.
  bool decode_extremes(std::string_view blob);
};

// Builds the buckets from the samples as they are stored (in time order).
class OverviewBuilder {
 public:
  // Adds a stored sample; a bucket that the sample closes goes to `done`.
  void add(const rt::Sample& sample, std::vector<OverviewBucket>& done);
  // The bucket still being filled (rows so far), if any.
  [[nodiscard]] const std::optional<OverviewBucket>& open() const noexcept { return open_; }

 private:
  std::optional<OverviewBucket> open_;
  std::array<std::int64_t, kValueColumns.size()> min_at_{};
  std::array<std::int64_t, kValueColumns.size()> max_at_{};
};

}  // namespace krhr::store
