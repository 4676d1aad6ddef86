#include "control/can/can_trace.hpp"

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace krhr::can {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

class Writer {
 public:
  explicit Writer(std::span<char> out) : out_(out) {}
  void put(char c) noexcept {
    if (pos_ < out_.size()) out_[pos_] = c;
    ++pos_;
  }
  void put(std::string_view s) noexcept {
    for (char c : s)
      put(c);
  }
  void hex(std::uint32_t value, int digits) noexcept {
    for (int i = digits - 1; i >= 0; --i)
      put(kHex[(value >> (4 * i)) & 0xFu]);
  }
  void decimal(std::uint64_t value, int min_digits) noexcept {
    std::array<char, 20> digits{};
    int n = 0;
    do {
      digits[static_cast<std::size_t>(n++)] = static_cast<char>('0' + value % 10);
      value /= 10;
    } while (value != 0);
    for (int i = n; i < min_digits; ++i)
      put('0');
    while (n > 0)
      put(digits[static_cast<std::size_t>(--n)]);
  }
  [[nodiscard]] std::size_t length() const noexcept { return pos_ <= out_.size() ? pos_ : 0; }

 private:
  std::span<char> out_;
  std::size_t pos_ = 0;
};

bool valid_name(std::string_view name) noexcept {
  if (name.empty() || name.size() > kMaxTraceNameLength) return false;
  for (char c : name) {
    if (c <= ' ' || c == '(' || c == ')' || c == '#' || c == 0x7F) return false;
  }
  return true;
}

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

[[noreturn]] void fail(std::string_view line, std::string_view what) {
  throw std::invalid_argument("candump line '" + std::string(line) + "': " + std::string(what));
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

std::string_view next_field(std::string_view& rest) {
  while (!rest.empty() && is_space(rest.front()))
    rest.remove_prefix(1);
  std::size_t n = 0;
  while (n < rest.size() && !is_space(rest[n]))
    ++n;
  const std::string_view field = rest.substr(0, n);
  rest.remove_prefix(n);
  return field;
}

std::chrono::nanoseconds parse_time(std::string_view line, std::string_view field) {
  if (field.size() < 3 || field.front() != '(' || field.back() != ')') {
    fail(line, "expected a timestamp '(seconds.micros)' first");
  }
  field = field.substr(1, field.size() - 2);
  const std::size_t dot = field.find('.');
  const std::string_view whole = field.substr(0, dot);
  const std::string_view frac = dot == std::string_view::npos ? "" : field.substr(dot + 1);
  if (whole.empty() || whole.size() > 11) fail(line, "timestamp seconds must have 1 to 11 digits");
  std::int64_t seconds = 0;
  for (char c : whole) {
    if (c < '0' || c > '9') fail(line, "timestamp seconds must be decimal digits");
    seconds = seconds * 10 + (c - '0');
  }
  // The time is held in int64 nanoseconds (up to 2262); 11 digits could exceed them.
  constexpr std::int64_t kMaxSeconds =
      std::chrono::duration_cast<std::chrono::seconds>(std::chrono::nanoseconds::max()).count() - 1;
  if (seconds > kMaxSeconds) {
    fail(line, "timestamp seconds must be at most " + std::to_string(kMaxSeconds));
  }
  std::int64_t nanos = 0;
  std::int64_t scale = 100'000'000;
  for (char c : frac) {
    if (c < '0' || c > '9') fail(line, "timestamp fraction must be decimal digits");
    nanos += (c - '0') * scale;
    scale /= 10;
  }
  return std::chrono::seconds(seconds) + std::chrono::nanoseconds(nanos);
}

CanFrame parse_frame(std::string_view line, std::string_view field) {
  const std::size_t hash = field.find('#');
  if (hash == std::string_view::npos) fail(line, "expected '<id>#<data>' after the interface");
  const std::string_view id_text = field.substr(0, hash);
  std::string_view data = field.substr(hash + 1);
  if (id_text.size() == 8) fail(line, "29-bit identifiers are not supported");
  if (id_text.size() != 3) fail(line, "identifier must have 3 hex digits");
  CanFrame frame;
  for (char c : id_text) {
    const int v = hex_value(c);
    if (v < 0) fail(line, "identifier must be hexadecimal");
    frame.id = frame.id * 16 + static_cast<std::uint32_t>(v);
  }
  if (frame.id > kMaxStandardId) fail(line, "identifier above 7FF");
  if (!data.empty() && data.front() == '#') fail(line, "CAN FD frames are not supported");
  if (!data.empty() && (data.front() == 'R' || data.front() == 'r')) {
    frame.rtr = true;
    if (data.size() > 2) fail(line, "a remote frame takes at most one length digit after 'R'");
    if (data.size() == 2) {
      const int len = hex_value(data[1]);
      if (len < 0 || len > kMaxDlc) fail(line, "remote frame length must be 0 to 8");
      frame.dlc = static_cast<std::uint8_t>(len);
    }
    return frame;
  }
  while (!data.empty()) {
    if (data.front() == '.') {
      data.remove_prefix(1);
      continue;
    }
    if (data.size() < 2) fail(line, "data must be whole bytes (pairs of hex digits)");
    const int hi = hex_value(data[0]);
    const int lo = hex_value(data[1]);
    if (hi < 0 || lo < 0) fail(line, "data must be hexadecimal");
    if (frame.dlc == kMaxDlc) fail(line, "more than 8 data bytes");
    frame.data[frame.dlc++] = static_cast<std::uint8_t>(hi * 16 + lo);
    data.remove_prefix(2);
  }
  return frame;
}

}  // namespace

std::size_t format_candump_line(std::span<char> out, std::chrono::nanoseconds time,
                                std::string_view interface_name, const CanFrame& frame) noexcept {
  if (!valid_name(interface_name) || frame.id > kMaxStandardId || frame.dlc > kMaxDlc) return 0;
  const std::int64_t ns = time.count() < 0 ? 0 : time.count();
  Writer w(out);
  w.put('(');
  w.decimal(static_cast<std::uint64_t>(ns / 1'000'000'000), 10);
  w.put('.');
  w.decimal(static_cast<std::uint64_t>(ns % 1'000'000'000 / 1000), 6);
  w.put(") ");
  w.put(interface_name);
  w.put(' ');
  w.hex(frame.id, 3);
  w.put('#');
  if (frame.rtr) {
    w.put('R');
    if (frame.dlc > 0) w.put(kHex[frame.dlc]);
  } else {
    for (std::uint8_t i = 0; i < frame.dlc; ++i)
      w.hex(frame.data[i], 2);
  }
  return w.length();
}

std::string format_candump_line(std::chrono::nanoseconds time, std::string_view interface_name,
                                const CanFrame& frame) {
  std::array<char, kMaxCandumpLineLength> buffer{};
  const std::size_t n = format_candump_line(buffer, time, interface_name, frame);
  if (n == 0) {
    throw std::invalid_argument("candump line: interface name '" + std::string(interface_name) +
                                "' (1 to " + std::to_string(kMaxTraceNameLength) +
                                " printable characters, no spaces) or frame id " +
                                std::to_string(frame.id) + " (0..2047) / dlc " +
                                std::to_string(frame.dlc) + " (0..8) not allowed");
  }
  return {buffer.data(), n};
}

CandumpRecord parse_candump_line(std::string_view line) {
  std::string_view rest = line;
  CandumpRecord record;
  record.time = parse_time(line, next_field(rest));
  const std::string_view name = next_field(rest);
  if (!valid_name(name)) fail(line, "expected an interface name after the timestamp");
  record.interface_name = std::string(name);
  record.frame = parse_frame(line, next_field(rest));
  return record;
}

}  // namespace krhr::can
