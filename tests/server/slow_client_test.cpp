// A client that stops reading must cost the others nothing, and get a current state soon
// after it reads again.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tests/server/live_station.hpp"
#include "tests/server/ws_test_client.hpp"

namespace krhr::test {
namespace {

using Clock = std::chrono::steady_clock;

TEST(SlowClient, NeitherSlowsAnotherClientNorLagsAfterItResumes) {
  LiveStation live;
  WsClient slow(live.port());
  ASSERT_EQ(slow.connect("/ws"), 101);
  ASSERT_TRUE(slow.read_type("hello"));
  ASSERT_TRUE(slow.read_type("state"));

  std::atomic<bool> stop{false};
  std::atomic<int> fast_states{0};
  std::atomic<bool> fast_ok{true};
  std::thread fast_thread([&] {
    WsClient fast(live.port());
    if (fast.connect("/ws") != 101) {
      fast_ok = false;
      return;
    }
    while (!stop) {
      const auto m = fast.read_json(500ms);
      if (!m) {
        fast_ok = false;
        return;
      }
      if ((*m)["type"] == "state") ++fast_states;
    }
  });

  // The slow client reads nothing for 10 s; the fast one is measured over the same 10 s.
  std::this_thread::sleep_for(500ms);
  const int fast_before = fast_states;
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(10s);
  const int fast_count = fast_states - fast_before;
  const double fast_rate = fast_count / std::chrono::duration<double>(Clock::now() - t0).count();

  const auto resumed = Clock::now();
  double first_staleness_s = -1;
  int stale_messages = 0;
  double time_to_current_ms = -1;
  std::uint64_t dropped = 0;
  while (Clock::now() - resumed < 2s) {
    const auto m = slow.read_json(500ms);
    ASSERT_TRUE(m);
    if ((*m)["type"] != "state") continue;
    const double staleness = live.station.channels().state.load().t_s - (*m)["t"].get<double>();
    if (first_staleness_s < 0) first_staleness_s = staleness;
    dropped = (*m)["dropped"].get<std::uint64_t>();
    if (staleness > 0.03) {
      ++stale_messages;
      continue;
    }
    time_to_current_ms = std::chrono::duration<double, std::milli>(Clock::now() - resumed).count();
    break;
  }
  stop = true;
  fast_thread.join();

  std::printf(
      "[ figures  ] other client during the stall: %.2f Hz; slow client on resuming: first state "
      "%.3f s old, %d stale states buffered in TCP, current after %.1f ms, dropped %llu\n",
      fast_rate, first_staleness_s, stale_messages, time_to_current_ms,
      static_cast<unsigned long long>(dropped));
  EXPECT_TRUE(fast_ok);
  EXPECT_NEAR(fast_rate, 100.0, 5.0);
  ASSERT_GE(time_to_current_ms, 0) << "no current state within 2 s";
  EXPECT_LT(time_to_current_ms, 200.0);
  EXPECT_GT(dropped, 900U);  // ~1000 ticks passed, a handful were in flight
}

}  // namespace
}  // namespace krhr::test
