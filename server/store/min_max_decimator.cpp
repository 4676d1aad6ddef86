#include "server/store/min_max_decimator.hpp"

#include <cmath>
#include <limits>

namespace krhr::store {

MinMaxDecimator::MinMaxDecimator(double t_first, double t_last, std::size_t buckets, bool with_mode,
                                 SampleSeries& out)
    : t_first_(t_first),
      width_(buckets > 0 ? (t_last - t_first) / static_cast<double>(buckets) : 0),
      buckets_(buckets > 0 ? buckets : 1),
      out_(out),
      with_mode_(with_mode),
      extremes_(out.columns.size()) {}

std::size_t MinMaxDecimator::bucket_of(double t) const noexcept {
  if (!(width_ > 0)) return 0;
  const double b = std::floor((t - t_first_) / width_);
  if (b <= 0) return 0;
  return b >= static_cast<double>(buckets_ - 1) ? buckets_ - 1 : static_cast<std::size_t>(b);
}

void MinMaxDecimator::enter(double t, std::string_view mode) {
  const std::size_t bucket = bucket_of(t);
  if (rows_ > 0 && bucket != bucket_) flush();
  if (rows_ == 0) {
    bucket_ = bucket;
    first_t_ = t;
    first_mode_ = mode;
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    for (Extremes& e : extremes_)
      e = {kNaN, kNaN, 0, 0};
  }
}

void MinMaxDecimator::add_summary(double t_first, double t_last, std::size_t rows,
                                  std::span<const double> min, std::span<const double> max,
                                  std::span<const std::uint8_t> min_first,
                                  std::string_view mode_first, std::string_view mode_last) {
  if (rows == 0) return;
  enter(t_first, mode_first);
  last_t_ = t_last;
  last_mode_ = mode_last;
  for (std::size_t c = 0; c < extremes_.size(); ++c) {
    Extremes& e = extremes_[c];
    // Within the summary the minimum is row 0 or 1 and the maximum the other: their order
    // against rows before and after it is what matters.
    const std::size_t min_at = rows_ + (min_first[c] != 0 || rows == 1 ? 0 : 1);
    const std::size_t max_at = rows_ + (min_first[c] != 0 && rows > 1 ? 1 : 0);
    if (!std::isnan(min[c]) && (std::isnan(e.min) || min[c] < e.min))
      e.min = min[c], e.min_at = min_at;
    if (!std::isnan(max[c]) && (std::isnan(e.max) || max[c] > e.max))
      e.max = max[c], e.max_at = max_at;
  }
  rows_ += rows;
}

void MinMaxDecimator::add(double t, std::span<const double> values, std::string_view mode) {
  enter(t, mode);
  last_t_ = t;
  last_mode_ = mode;
  for (std::size_t c = 0; c < extremes_.size(); ++c) {
    Extremes& e = extremes_[c];
    const double v = values[c];
    if (std::isnan(v)) continue;
    if (std::isnan(e.min) || v < e.min) e.min = v, e.min_at = rows_;
    if (std::isnan(e.max) || v > e.max) e.max = v, e.max_at = rows_;
  }
  ++rows_;
}

void MinMaxDecimator::flush() {
  if (rows_ == 0) return;
  const bool two = rows_ > 1;
  out_.t.push_back(first_t_);
  if (two) out_.t.push_back(last_t_);
  if (with_mode_) {
    out_.mode.push_back(first_mode_);
    if (two) out_.mode.push_back(last_mode_);
  }
  for (std::size_t c = 0; c < extremes_.size(); ++c) {
    const Extremes& e = extremes_[c];
    auto& values = out_.columns[c].values;
    const bool min_first = e.min_at <= e.max_at;
    values.push_back(min_first ? e.min : e.max);
    if (two) values.push_back(min_first ? e.max : e.min);
  }
  rows_ = 0;
}

void MinMaxDecimator::finish() {
  flush();
}

}  // namespace krhr::store
