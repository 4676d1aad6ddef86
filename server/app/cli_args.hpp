#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "server/app/station_options.hpp"

namespace krhr::app {

// Walks the options of a subcommand: `--name value` or `--name=value`. Throws UsageError for a
// missing value.
class ArgReader {
 public:
  explicit ArgReader(std::span<const std::string_view> args) : args_(args) {}

  [[nodiscard]] bool more() const noexcept { return next_ < args_.size(); }

  // The next option's name (without an inline value).
  std::string_view option() {
    std::string_view a = args_[next_++];
    inline_value_ = {};
    has_inline_ = false;
    if (const auto eq = a.find('='); a.starts_with("--") && eq != std::string_view::npos) {
      inline_value_ = a.substr(eq + 1);
      has_inline_ = true;
      a = a.substr(0, eq);
    }
    name_ = a;
    return a;
  }
  // The value of the option just read.
  std::string_view value() {
    if (has_inline_) return inline_value_;
    if (next_ >= args_.size()) throw UsageError(std::string(name_) + " needs a value");
    return args_[next_++];
  }

 private:
  std::span<const std::string_view> args_;
  std::size_t next_ = 0;
  std::string_view name_;
  std::string_view inline_value_;
  bool has_inline_ = false;
};

// A duration in seconds, > 0 and finite.
inline double parse_seconds(std::string_view option, std::string_view text) {
  double v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v) || v <= 0 ||
      v > 1e9) {
    throw UsageError(std::string(option) + " needs a duration in seconds (> 0), got '" +
                     std::string(text) + "'");
  }
  return v;
}

// A whole number in [min, max].
inline std::uint64_t parse_count(std::string_view option, std::string_view text, std::uint64_t min,
                                 std::uint64_t max) {
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || v < min || v > max) {
    throw UsageError(std::string(option) + " needs a whole number " + std::to_string(min) + ".." +
                     std::to_string(max) + ", got '" + std::string(text) + "'");
  }
  return v;
}

}  // namespace krhr::app
