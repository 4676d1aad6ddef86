#pragma once

#include <chrono>
#include <functional>
#include <string_view>

#include "control/can/can_bus.hpp"
#include "control/can/trace_recorder.hpp"

namespace krhr::can {

// Time since the Unix epoch for a trace line.
using TraceClock = std::function<std::chrono::nanoseconds()>;
[[nodiscard]] std::chrono::nanoseconds wall_clock_now() noexcept;

// A CanBus that forwards to another one and records every frame sent (when the send succeeded)
// and received through it. Adds no allocation, lock or system call besides the clock's.
class TracingBus final : public CanBus {
 public:
  // `trace_name` names the bus in the trace (default: the inner bus's name). The clock must not
  // throw or allocate; the default reads the wall clock.
  TracingBus(CanBus& inner, TraceRecorder& recorder, std::string_view trace_name = {},
             TraceClock clock = wall_clock_now);

  [[nodiscard]] std::string_view name() const noexcept override { return inner_.name(); }
  [[nodiscard]] SendResult send(const CanFrame& frame) noexcept override;
  [[nodiscard]] bool receive(CanFrame& frame) noexcept override;
  [[nodiscard]] bool wait_readable(std::chrono::nanoseconds timeout) noexcept override {
    return inner_.wait_readable(timeout);
  }
  [[nodiscard]] bool poll_event(BusEvent& event) noexcept override {
    return inner_.poll_event(event);
  }
  void set_filters(std::span<const CanFilter> filters) override { inner_.set_filters(filters); }

  [[nodiscard]] std::size_t trace_index() const noexcept { return index_; }

 private:
  CanBus& inner_;
  TraceRecorder& recorder_;
  std::size_t index_;
  TraceClock clock_;
};

}  // namespace krhr::can
