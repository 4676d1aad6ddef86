// The store's time text and its reading back as Unix nanoseconds.
#include <gtest/gtest.h>

#include <chrono>
#include <random>

#include "server/store/utc_time.hpp"

namespace krhr::store {
namespace {

TEST(UtcTime, ReadsBackWhatItWritesToTheMillisecond) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 1000; ++i) {
    // 1970 .. 2200, whole milliseconds (what utc_iso8601 keeps).
    const auto ms = static_cast<std::int64_t>(rng() % 7'258'118'400'000ull);
    const std::chrono::system_clock::time_point t{std::chrono::milliseconds(ms)};
    const std::string text = utc_iso8601(t);
    ASSERT_EQ(unix_ns_of_utc_iso8601(text), ms * 1'000'000) << text;
  }
}

TEST(UtcTime, KnownInstantsAndFractionsOfAnyLength) {
  EXPECT_EQ(unix_ns_of_utc_iso8601("1970-01-01T00:00:00Z"), 0);
  EXPECT_EQ(unix_ns_of_utc_iso8601("2024-05-01T12:00:00.123Z"), 1'714'564'800'123'000'000);
  EXPECT_EQ(unix_ns_of_utc_iso8601("2024-02-29T23:59:59.5Z"), 1'709'251'199'500'000'000);
  EXPECT_EQ(unix_ns_of_utc_iso8601("2024-05-01T12:00:00.000000001Z"), 1'714'564'800'000'000'001);
}

TEST(UtcTime, AnythingElseIsNotATime) {
  for (const char* bad :
       {"", "2024-05-01", "2024-05-01T12:00:00", "2024-05-01T12:00:00.123", "2024-05-01 12:00:00Z",
        "2024-13-01T12:00:00Z", "2024-05-01T24:00:00Z", "2024-05-01T12:00:00.1234567890Z",
        "2024-05-01T12:00:00.12Zx", "+024-05-01T12:00:00Z", "2024-05-01T12:0a:00Z"}) {
    EXPECT_FALSE(unix_ns_of_utc_iso8601(bad)) << bad;
  }
}

}  // namespace
}  // namespace krhr::store
