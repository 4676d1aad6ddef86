#pragma once

#include <atomic>
#include <cstdint>
#include <thread>

#include "control/rt/cycle_clock.hpp"
#include "control/rt/realtime_setup.hpp"
#include "control/rt/timing_stats.hpp"

namespace krhr::rt {

struct CycleInfo {
  std::uint64_t seq = 0;  // cycle number since start
  Nanos deadline{0};      // when this cycle was due
  double period_s = 0;
  double latency_us = 0;               // wake-up minus deadline
  const LoopTiming* timing = nullptr;  // statistics up to the previous cycle
};

// The work of one control period. Runs on the control thread: it must not allocate, lock,
// log or block (except the CAN exchange).
class CycleTask {
 public:
  virtual ~CycleTask() = default;
  virtual void cycle(const CycleInfo& info) noexcept = 0;
};

// Runs a CycleTask at a fixed rate on absolute deadlines. A cycle that ends after the next
// deadline causes the missed periods to be skipped (not caught up) and counted as overruns.
class ControlLoop {
 public:
  static constexpr double kMinRate_hz = 250.0;
  static constexpr double kMaxRate_hz = 4000.0;

  // Throws std::invalid_argument when the rate is outside [250, 4000] Hz.
  ControlLoop(double rate_hz, CycleClock& clock, CycleTask& task);
  ~ControlLoop();
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;

  // Runs `cycles` periods in the calling thread (tests, with a SteppedClock).
  void run_cycles(std::uint64_t cycles) noexcept;

  // Starts the control thread, applies `realtime` to it and reports what it got. When
  // `require_realtime` is set and the thread could not get SCHED_FIFO and locked memory, no
  // cycle runs and `started` is false.
  struct StartResult {
    bool started = false;
    RealtimeOutcome realtime;
  };
  StartResult start(const RealtimeRequest& realtime, bool require_realtime);
  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  void join();
  [[nodiscard]] bool running() const noexcept { return running_.load(std::memory_order_acquire); }

  [[nodiscard]] double rate_hz() const noexcept { return timing_.rate_hz; }
  // Owned by the control thread while it runs; read it after join() or in stepped tests.
  [[nodiscard]] const LoopTiming& timing() const noexcept { return timing_; }

 private:
  void run_one(Nanos& next_deadline, Nanos& previous_wake) noexcept;

  CycleClock& clock_;
  CycleTask& task_;
  Nanos period_;
  LoopTiming timing_;
  std::uint64_t seq_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace krhr::rt
