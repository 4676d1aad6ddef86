#include "control/rt/control_loop.hpp"

#include <cmath>
#include <future>
#include <stdexcept>
#include <string>

namespace krhr::rt {

ControlLoop::ControlLoop(double rate_hz, CycleClock& clock, CycleTask& task)
    : clock_(clock), task_(task) {
  if (!(rate_hz >= kMinRate_hz && rate_hz <= kMaxRate_hz)) {
    throw std::invalid_argument("control rate " + std::to_string(rate_hz) +
                                " Hz is outside the allowed range 250..4000 Hz");
  }
  timing_.rate_hz = rate_hz;
  period_ = Nanos(static_cast<std::int64_t>(std::llround(1e9 / rate_hz)));
}

ControlLoop::~ControlLoop() {
  request_stop();
  join();
}

void ControlLoop::run_one(Nanos& next_deadline, Nanos& previous_wake) noexcept {
  clock_.sleep_until(next_deadline);
  const Nanos wake = clock_.now();
  CycleInfo info;
  info.seq = seq_++;
  info.deadline = next_deadline;
  info.period_s = static_cast<double>(period_.count()) * 1e-9;
  info.latency_us = static_cast<double>((wake - next_deadline).count()) * 1e-3;
  info.timing = &timing_;
  task_.cycle(info);
  const Nanos done = clock_.now();

  timing_.latency.add(info.latency_us);
  timing_.last_compute_us = static_cast<double>((done - wake).count()) * 1e-3;
  timing_.compute.add(timing_.last_compute_us);
  if (timing_.cycles > 0)
    timing_.period.add(static_cast<double>((wake - previous_wake).count()) * 1e-3);
  ++timing_.cycles;
  previous_wake = wake;

  next_deadline += period_;
  if (done > next_deadline) {
    const auto missed = static_cast<std::uint64_t>((done - next_deadline) / period_) + 1;
    timing_.overruns += missed;
    next_deadline += period_ * static_cast<std::int64_t>(missed);
  }
}

void ControlLoop::run_cycles(std::uint64_t cycles) noexcept {
  Nanos next = clock_.now() + period_;
  Nanos previous_wake = clock_.now();
  for (std::uint64_t i = 0; i < cycles; ++i)
    run_one(next, previous_wake);
}

ControlLoop::StartResult ControlLoop::start(const RealtimeRequest& realtime,
                                            bool require_realtime) {
  if (thread_.joinable()) throw std::logic_error("control loop already started");
  stop_.store(false);
  std::promise<StartResult> promise;
  auto future = promise.get_future();
  thread_ = std::thread([this, realtime, require_realtime, &promise] {
    StartResult result;
    result.realtime = make_thread_realtime(realtime);
    result.started = !require_realtime || result.realtime.fully_realtime();
    running_.store(result.started, std::memory_order_release);
    const bool go = result.started;
    promise.set_value(std::move(result));
    if (!go) return;
    Nanos next = clock_.now() + period_;
    Nanos previous_wake = clock_.now();
    while (!stop_.load(std::memory_order_relaxed))
      run_one(next, previous_wake);
    running_.store(false, std::memory_order_release);
  });
  return future.get();
}

void ControlLoop::join() {
  if (thread_.joinable()) thread_.join();
}

}  // namespace krhr::rt
