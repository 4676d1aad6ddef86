#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace krhr::store {

// Decimation to disk: of a full-rate stream keeps the samples whose time crosses the next
// 1/log_hz boundary (the first sample of every 1/log_hz interval). log_hz = 0 keeps all.
// Works on the time stamps, so it is exact for any control rate, also an uneven one.
class LogRateFilter {
 public:
  explicit LogRateFilter(double log_hz) noexcept : log_hz_(log_hz) {}

  [[nodiscard]] bool keep(double t_s) noexcept {
    if (!std::isfinite(t_s)) return false;
    if (log_hz_ <= 0) return true;
    // The small offset keeps t = k / log_hz, computed with rounding error, in interval k.
    const auto interval = static_cast<std::int64_t>(std::floor(t_s * log_hz_ + 1e-6));
    if (interval == last_interval_) return false;
    last_interval_ = interval;
    return true;
  }

 private:
  double log_hz_;
  std::int64_t last_interval_ = std::numeric_limits<std::int64_t>::min();
};

}  // namespace krhr::store
