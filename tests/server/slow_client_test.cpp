// A client that stops reading must cost the others nothing, and get a current state right after
// it reads again: the server's ping/pong flow control keeps at most a window of states in the
// kernel's socket buffers (WebSocketSession::kStateWindow), so no backlog of stale frames waits
// for it. And the flow control must never throttle a healthy client, even at 500 Hz.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "server/net/websocket_session.hpp"
#include "tests/server/live_station.hpp"
#include "tests/server/ws_test_client.hpp"

namespace krhr::test {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::uint64_t kWindow = server::WebSocketSession::kStateWindow;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Reads every message on its own thread; counts states and keeps the server's `dropped` count
// of the latest one (so states received + dropped = telemetry ticks for this client).
class BackgroundReader {
 public:
  BackgroundReader(unsigned short port) : thread_([this, port] { run(port); }) {}
  ~BackgroundReader() {
    stop_ = true;
    thread_.join();
  }
  [[nodiscard]] std::uint64_t states() const { return states_.load(); }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(); }
  [[nodiscard]] bool ok() const { return ok_.load(); }
  [[nodiscard]] bool connected() const { return connected_.load(); }

 private:
  void run(unsigned short port) {
    WsClient c(port);
    if (c.connect("/ws") != 101) {
      ok_ = false;
      return;
    }
    connected_ = true;
    std::uint64_t last_seq = 0;
    while (!stop_) {
      const auto m = c.read_json(500ms);
      if (!m) {
        ok_ = false;
        return;
      }
      if ((*m)["type"] != "state") continue;
      const auto seq = (*m)["seq"].get<std::uint64_t>();
      if (seq < last_seq) ok_ = false;
      last_seq = seq;
      dropped_ = (*m)["dropped"].get<std::uint64_t>();
      ++states_;
    }
  }

  std::atomic<bool> stop_{false};
  std::atomic<bool> ok_{true};
  std::atomic<bool> connected_{false};
  std::atomic<std::uint64_t> states_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::thread thread_;
};

TEST(SlowClient, GetsCurrentStatesRightAfterItResumesAndCostsTheOthersNothing) {
  LiveStation live;
  WsClient slow(live.port());  // default socket buffers: Linux autotunes them to megabytes
  ASSERT_EQ(slow.connect("/ws"), 101);
  ASSERT_TRUE(slow.read_type("hello"));
  ASSERT_TRUE(slow.read_type("state"));

  // The slow client reads nothing for 10 s; the other one is measured over the same 10 s.
  BackgroundReader other(live.port());
  std::this_thread::sleep_for(500ms);
  ASSERT_TRUE(other.connected());
  const auto before = live.station.channels().state.load().timing;
  const std::uint64_t other_states0 = other.states();
  const std::uint64_t other_dropped0 = other.dropped();
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(10s);
  const std::uint64_t other_states = other.states() - other_states0;
  const std::uint64_t other_ticks = other_states + (other.dropped() - other_dropped0);
  const double other_rate = static_cast<double>(other_states) / seconds_since(t0);
  const auto after = live.station.channels().state.load().timing;

  // It reads again. "Backlog": a state produced more than 200 ms before it resumed reading.
  // "Current": a state at most 200 ms old when it arrives.
  const double t_resume = live.station.channels().state.load().t_s;
  const auto resumed = Clock::now();
  int backlog = 0;
  int backlog_after_current = 0;
  int late_after_current = 0;  // not backlog, yet older than 200 ms on arrival
  int states_after_current = 0;
  double first_age_s = -1;
  double first_current_ms = -1;
  double worst_age_after_current_s = 0;
  std::uint64_t dropped = 0;
  while (Clock::now() - resumed < 2s) {
    const auto m = slow.read_json(500ms);
    ASSERT_TRUE(m) << "the slow client got nothing for 500 ms after resuming";
    if ((*m)["type"] != "state") continue;
    const double t = (*m)["t"].get<double>();
    const double age = live.station.channels().state.load().t_s - t;
    dropped = (*m)["dropped"].get<std::uint64_t>();
    if (first_age_s < 0) first_age_s = age;
    const bool is_backlog = t < t_resume - 0.2;
    if (first_current_ms >= 0) {
      ++states_after_current;
      backlog_after_current += is_backlog ? 1 : 0;
      late_after_current += !is_backlog && age > 0.2 ? 1 : 0;
      worst_age_after_current_s = std::max(worst_age_after_current_s, age);
    } else if (age <= 0.2) {
      first_current_ms = 1000 * seconds_since(resumed);
    }
    backlog += is_backlog ? 1 : 0;
  }

  std::printf(
      "[ figures  ] other client during the stall: %.2f Hz, %llu of %llu ticks received; loop "
      "overruns during the stall: %llu\n"
      "[ figures  ] slow client on resuming: first state %.3f s old, %d backlog states (window "
      "%llu), first current state after %.1f ms, then %d states, the oldest %.1f ms old on "
      "arrival (%d late); dropped %llu\n",
      other_rate, static_cast<unsigned long long>(other_states),
      static_cast<unsigned long long>(other_ticks),
      static_cast<unsigned long long>(after.overruns - before.overruns), first_age_s, backlog,
      static_cast<unsigned long long>(kWindow), first_current_ms, states_after_current,
      1000 * worst_age_after_current_s, late_after_current,
      static_cast<unsigned long long>(dropped));

  // The other client: every telemetry tick reached it (the slow one delays nothing), at the
  // configured rate (loose: the shared machine's scheduler can starve the telemetry timer).
  EXPECT_TRUE(other.ok());
  EXPECT_GE(static_cast<double>(other_states), 0.95 * static_cast<double>(other_ticks));
  EXPECT_GT(other_rate, 85.0);
  // The loop is not disturbed: it never waits on the server. (Loose: on a loaded 2-core VM the
  // scheduler alone costs a few per cent of the periods; a loop held by the server loses all.)
  EXPECT_LE(after.overruns - before.overruns, (after.cycles - before.cycles) / 10);
  EXPECT_GT(after.cycles - before.cycles, 8000U);
  // No backlog: at most the flow-control window of stale states, all before the first current
  // one, which comes within 200 ms of resuming; the states after it are current too (allowing
  // one window of late ones for a stall of this test's own thread).
  EXPECT_LE(backlog, static_cast<int>(kWindow));
  EXPECT_EQ(backlog_after_current, 0);
  ASSERT_GE(first_current_ms, 0) << "no current state within 2 s";
  EXPECT_LT(first_current_ms, 200.0);
  EXPECT_GT(states_after_current, 100);
  EXPECT_LE(late_after_current, static_cast<int>(kWindow));
  // The slow client missed nearly every tick of its stall, and was told so.
  EXPECT_GE(dropped + kWindow + 5, other_ticks);
}

// Flow control costs a healthy reader nothing: at the highest telemetry rate it still receives
// every tick (the window covers many round trips of a ping).
TEST(SlowClient, FlowControlDoesNotThrottleAHealthyClientAtFiveHundredHertz) {
  server::ServerConfig config;
  config.telemetry_hz = 500;
  LiveStation live(config);
  WsClient c(live.port());
  ASSERT_EQ(c.connect("/ws"), 101);
  ASSERT_TRUE(c.read_type("state"));
  std::this_thread::sleep_for(200ms);  // let it fall behind a little: it must catch up
  for (const auto t_catch_up = Clock::now(); Clock::now() - t_catch_up < 300ms;)
    ASSERT_TRUE(c.read_json(500ms));
  std::uint64_t states = 0;
  std::uint64_t dropped0 = 0;
  std::uint64_t dropped = 0;
  double t_first = -1;
  double t_last = 0;
  const auto t0 = Clock::now();
  while (Clock::now() - t0 < 3s) {
    const auto m = c.read_json(500ms);
    ASSERT_TRUE(m);
    if ((*m)["type"] != "state") continue;
    dropped = (*m)["dropped"].get<std::uint64_t>();
    t_last = (*m)["t"].get<double>();
    if (t_first < 0) {
      t_first = t_last;
      dropped0 = dropped;
      continue;
    }
    ++states;
  }
  const std::uint64_t ticks = states + (dropped - dropped0);
  const double rate = static_cast<double>(states) / (t_last - t_first);
  std::printf(
      "[ figures  ] 500 Hz telemetry, one reader: %.1f states per second of station time, %llu "
      "of %llu ticks received\n",
      rate, static_cast<unsigned long long>(states), static_cast<unsigned long long>(ticks));
  // Loose, for a shared 2-core machine: its scheduler can starve the telemetry timer (fewer
  // ticks) and stall this reader beyond the window (a few ticks dropped, as they should be).
  EXPECT_GE(static_cast<double>(states), 0.9 * static_cast<double>(ticks));
  EXPECT_GT(rate, 250.0);
}

}  // namespace
}  // namespace krhr::test
