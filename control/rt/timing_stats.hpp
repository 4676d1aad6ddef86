#pragma once

#include <array>
#include <cstdint>
#include <limits>

namespace krhr::rt {

// Running min / mean / max and a histogram of one quantity in microseconds. Fixed size,
// updated by the control thread every cycle, copied out with the published state.
class MicrosHistogram {
 public:
  static constexpr int kBinWidth_us = 5;
  static constexpr int kBins = 400;  // 0 .. 2 ms; the last bin also takes everything above

  void add(double value_us) noexcept {
    if (value_us < min_us_) min_us_ = value_us;
    if (value_us > max_us_) max_us_ = value_us;
    sum_us_ += value_us;
    ++count_;
    int bin = value_us <= 0 ? 0 : static_cast<int>(value_us / kBinWidth_us);
    if (bin >= kBins) bin = kBins - 1;
    ++bins_[static_cast<std::size_t>(bin)];
  }

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] double min_us() const noexcept { return count_ ? min_us_ : 0.0; }
  [[nodiscard]] double max_us() const noexcept { return count_ ? max_us_ : 0.0; }
  [[nodiscard]] double mean_us() const noexcept {
    return count_ ? sum_us_ / static_cast<double>(count_) : 0.0;
  }
  // Upper edge of the bin holding the q-quantile (0 < q <= 1), capped at the observed max.
  [[nodiscard]] double quantile_us(double q) const noexcept {
    if (count_ == 0) return 0.0;
    const auto wanted = static_cast<std::uint64_t>(q * static_cast<double>(count_) + 0.5);
    std::uint64_t seen = 0;
    for (int i = 0; i < kBins; ++i) {
      seen += bins_[static_cast<std::size_t>(i)];
      if (seen >= wanted && seen > 0) {
        const double edge = static_cast<double>((i + 1) * kBinWidth_us);
        return edge < max_us_ ? edge : max_us_;
      }
    }
    return max_us_;
  }
  [[nodiscard]] const std::array<std::uint32_t, kBins>& bins() const noexcept { return bins_; }

 private:
  double min_us_ = std::numeric_limits<double>::infinity();
  double max_us_ = 0;
  double sum_us_ = 0;
  std::uint64_t count_ = 0;
  std::array<std::uint32_t, kBins> bins_{};
};

// Everything the loop measures about itself.
struct LoopTiming {
  double rate_hz = 0;  // configured rate
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;  // periods skipped because a cycle ended after the next deadline
  MicrosHistogram latency;     // wake-up latency: actual wake-up minus deadline
  MicrosHistogram compute;     // time spent in the cycle
  MicrosHistogram period;      // time between consecutive wake-ups
  double last_compute_us = 0;  // compute time of the latest finished cycle
};

}  // namespace krhr::rt
