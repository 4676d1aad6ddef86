#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "server/store/sample_series.hpp"

namespace krhr::store {

// Reduces rows in time order to at most 2 per time bucket such that every bucket keeps, per
// column, its minimum and its maximum in the order they occurred: a one-sample spike survives
// any reduction. The buckets split [t_first, t_last] into `buckets` equal intervals.
// A bucket's two rows carry the time of its first and of its last row, and their modes; a
// bucket with one row passes it through unchanged. NaN values are ignored unless a bucket has
// nothing else.
class MinMaxDecimator {
 public:
  // `out` must have its columns (names, units) set; rows are appended to it, with their mode
  // names if `with_mode`.
  MinMaxDecimator(double t_first, double t_last, std::size_t buckets, bool with_mode,
                  SampleSeries& out);

  void add(double t, std::span<const double> values, std::string_view mode);
  // Adds `rows` rows known only by their extremes (an overview bucket): per column its minimum,
  // its maximum and whether the minimum came first (non-zero). Lands in the bucket of t_first.
  void add_summary(double t_first, double t_last, std::size_t rows, std::span<const double> min,
                   std::span<const double> max, std::span<const std::uint8_t> min_first,
                   std::string_view mode_first, std::string_view mode_last);
  // Emits the last bucket; call once after the last add().
  void finish();

 private:
  struct Extremes {
    double min, max;
    std::size_t min_at, max_at;  // row number within the bucket
  };
  std::size_t bucket_of(double t) const noexcept;
  // Starts the output bucket of `t` (flushing the previous one if it is another).
  void enter(double t, std::string_view mode);
  void flush();

  double t_first_;
  double width_;
  std::size_t buckets_;
  SampleSeries& out_;
  bool with_mode_;

  std::size_t bucket_ = 0;
  std::size_t rows_ = 0;  // rows in the current bucket
  double first_t_ = 0, last_t_ = 0;
  std::string first_mode_, last_mode_;
  std::vector<Extremes> extremes_;
};

}  // namespace krhr::store
