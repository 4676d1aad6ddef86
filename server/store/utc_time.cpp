#include "server/store/utc_time.hpp"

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

}  // namespace krhr::store
