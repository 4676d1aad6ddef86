#include "server/store/utc_time.hpp"

#include <charconv>
#include <cstdio>
#include <ctime>

namespace krhr::store {

std::string utc_iso8601(std::chrono::system_clock::time_point time) {
  using namespace std::chrono;
  const auto ms = floor<milliseconds>(time);
  const std::time_t seconds = system_clock::to_time_t(floor<std::chrono::seconds>(ms));
  const auto millis = (ms - floor<std::chrono::seconds>(ms)).count();
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[80];  // room for any int fields, as the compiler checks
  std::snprintf(text, sizeof text, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900,
                utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec,
                static_cast<int>(millis));
  return text;
}

std::optional<std::int64_t> unix_ns_of_utc_iso8601(std::string_view text) {
  // YYYY-MM-DDTHH:MM:SS[.fraction]Z
  const auto field = [&](std::size_t at, std::size_t digits, int& value) {
    if (at + digits > text.size()) return false;
    const char* first = text.data() + at;
    const auto r = std::from_chars(first, first + digits, value);
    return r.ec == std::errc() && r.ptr == first + digits;
  };
  const auto sep = [&](std::size_t at, char c) { return at < text.size() && text[at] == c; };
  std::tm utc{};
  int year = 0, month = 0;
  if (!field(0, 4, year) || !sep(4, '-') || !field(5, 2, month) || !sep(7, '-') ||
      !field(8, 2, utc.tm_mday) || !sep(10, 'T') || !field(11, 2, utc.tm_hour) || !sep(13, ':') ||
      !field(14, 2, utc.tm_min) || !sep(16, ':') || !field(17, 2, utc.tm_sec)) {
    return std::nullopt;
  }
  if (month < 1 || month > 12 || utc.tm_mday < 1 || utc.tm_mday > 31 || utc.tm_hour > 23 ||
      utc.tm_min > 59 || utc.tm_sec > 60) {
    return std::nullopt;
  }
  std::size_t at = 19;
  std::int64_t fraction_ns = 0;
  if (sep(at, '.')) {
    std::int64_t scale = 100'000'000;
    for (++at; at < text.size() && text[at] >= '0' && text[at] <= '9'; ++at) {
      if (scale == 0) return std::nullopt;  // more than 9 digits
      fraction_ns += (text[at] - '0') * scale;
      scale /= 10;
    }
  }
  if (at + 1 != text.size() || text[at] != 'Z') return std::nullopt;
  utc.tm_year = year - 1900;
  utc.tm_mon = month - 1;
  const std::time_t seconds = timegm(&utc);
  return static_cast<std::int64_t>(seconds) * 1'000'000'000 + fraction_ns;
}

}  // namespace krhr::store
