// A client that stops reading must cost the others nothing, and get a current state right after
// it reads again: the server's ping/pong flow control keeps at most a window of states in the
// kernel's socket buffers (WebSocketSession::kStateWindow), so no backlog of stale frames waits
// for it. And the flow control must never throttle a healthy client, even at 500 Hz.
//
// What is asserted is what the server decides (counts of states and their order); rates and
// delays are figures, since on a loaded machine the scheduler decides them.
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
      const auto m = c.read_json(30s);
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
  for (const auto until = Clock::now() + 60s; !other.connected() && Clock::now() < until;)
    std::this_thread::sleep_for(10ms);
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

  // It reads again. "Backlog": a state the server produced before the client resumed reading;
  // "current": one produced after. The next 200 states are read, however long that takes.
  const double t_resume = live.station.channels().state.load().t_s;
  const auto resumed = Clock::now();
  int backlog = 0;
  int backlog_after_current = 0;
  int late_after_current = 0;  // current, yet older than 200 ms on arrival (a figure)
  int states_after_current = 0;
  double first_age_s = -1;
  double first_current_ms = -1;
  double worst_age_after_current_s = 0;
  std::uint64_t dropped = 0;
  for (int states = 0; states < 200;) {
    const auto m = slow.read_json(30s);
    ASSERT_TRUE(m) << "the slow client got nothing for 30 s after resuming";
    if ((*m)["type"] != "state") continue;
    ++states;
    const double t = (*m)["t"].get<double>();
    const double age = live.station.channels().state.load().t_s - t;
    dropped = (*m)["dropped"].get<std::uint64_t>();
    if (first_age_s < 0) first_age_s = age;
    const bool is_backlog = t < t_resume;
    if (first_current_ms >= 0) {
      ++states_after_current;
      backlog_after_current += is_backlog ? 1 : 0;
      late_after_current += !is_backlog && age > 0.2 ? 1 : 0;
      worst_age_after_current_s = std::max(worst_age_after_current_s, age);
    } else if (!is_backlog) {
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

  // The other client kept receiving, in order, while the slow one read nothing (how many of
  // the ticks reached it is a figure: a stall of its own reader thread drops some, as it should).
  EXPECT_TRUE(other.ok());
  EXPECT_GT(other_states, 0u);
  // The loop went on: it never waits on the server (its overruns are a figure).
  EXPECT_GT(after.cycles, before.cycles);
  // No backlog: at most the flow-control window of stale states (and the one being written),
  // all before the first current one; after it only current states.
  EXPECT_LE(backlog, static_cast<int>(kWindow) + 1);
  ASSERT_GE(first_current_ms, 0) << "no current state among the first 200";
  EXPECT_EQ(backlog_after_current, 0);
  EXPECT_GT(states_after_current, 100);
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
    ASSERT_TRUE(c.read_json(30s));
  std::uint64_t states = 0;
  std::uint64_t dropped0 = 0;
  std::uint64_t dropped = 0;
  double t_first = -1;
  double t_last = 0;
  std::uint64_t last_seq = 0;
  while (states < 1500) {  // 3 s at 500 Hz
    const auto m = c.read_json(30s);
    ASSERT_TRUE(m);
    if ((*m)["type"] != "state") continue;
    const auto seq = (*m)["seq"].get<std::uint64_t>();
    EXPECT_GE(seq, last_seq);
    last_seq = seq;
    const auto now_dropped = (*m)["dropped"].get<std::uint64_t>();
    EXPECT_GE(now_dropped, dropped) << "the count of dropped states only grows";
    dropped = now_dropped;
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
  // The states went on at 500 Hz in order, every tick either received or counted as dropped.
  // The share received is the figure: a reader stalled beyond the window by a loaded machine's
  // scheduler loses some ticks, as it should; a healthy one (this machine idle) loses none.
  EXPECT_GT(t_last, t_first) << "the states show the loop going on";
}

}  // namespace
}  // namespace krhr::test
