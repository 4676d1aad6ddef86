#pragma once

#include <chrono>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include "control/can/can_frame.hpp"

// candump log format, one frame per line, as can-utils (candump -L, canplayer, log2asc) and
// python-can read and write it:
//   (1700000000.123456) can0 181#0011223344556677
//   (1700000000.123500) can1 701#R        remote frame, dlc 0 ("701#R1": dlc 1)
// Seconds since the Unix epoch with 6 decimals, the interface name, 3 upper-case hex digits of
// the 11-bit id, the data bytes in upper-case hex.
namespace krhr::can {

// Room for any line format_candump_line() writes (interface names up to kMaxTraceNameLength).
inline constexpr std::size_t kMaxTraceNameLength = 31;
inline constexpr std::size_t kMaxCandumpLineLength = 96;

// Writes the line (no newline, no terminating NUL) into `out` and returns its length; 0 when
// `out` is too small, the name is empty or too long, or the frame is malformed. Negative times
// are written as 0. Allocation-free.
[[nodiscard]] std::size_t format_candump_line(std::span<char> out, std::chrono::nanoseconds time,
                                              std::string_view interface_name,
                                              const CanFrame& frame) noexcept;
// The same line as a string; throws std::invalid_argument where the other returns 0.
[[nodiscard]] std::string format_candump_line(std::chrono::nanoseconds time,
                                              std::string_view interface_name,
                                              const CanFrame& frame);

struct CandumpRecord {
  std::chrono::nanoseconds time{0};  // since the Unix epoch, microsecond resolution
  std::string interface_name;
  CanFrame frame;
};

// Parses one line (a trailing newline and fields after the frame are ignored). Accepts any
// number of decimals and '.' between data bytes, as can-utils does. Throws
// std::invalid_argument quoting the line and saying what is wrong; 29-bit ids and CAN FD
// frames are refused (krhr uses neither).
[[nodiscard]] CandumpRecord parse_candump_line(std::string_view line);

}  // namespace krhr::can
