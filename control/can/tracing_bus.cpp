#include "control/can/tracing_bus.hpp"

#include <utility>

namespace krhr::can {

std::chrono::nanoseconds wall_clock_now() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::system_clock::now().time_since_epoch());
}

TracingBus::TracingBus(CanBus& inner, TraceRecorder& recorder, std::string_view trace_name,
                       TraceClock clock)
    : inner_(inner),
      recorder_(recorder),
      index_(recorder.add_bus(trace_name.empty() ? inner.name() : trace_name)),
      clock_(std::move(clock)) {}

SendResult TracingBus::send(const CanFrame& frame) noexcept {
  const SendResult result = inner_.send(frame);
  if (result == SendResult::kOk) {
    (void)recorder_.record(index_, TraceDirection::kTx, frame, clock_());
  }
  return result;
}

bool TracingBus::receive(CanFrame& frame) noexcept {
  if (!inner_.receive(frame)) return false;
  (void)recorder_.record(index_, TraceDirection::kRx, frame, clock_());
  return true;
}

}  // namespace krhr::can
