#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

#include "control/can/can_bus.hpp"
#include "control/canopen/clock.hpp"
#include "tests/support/can_frames.hpp"

namespace krhr::canopen::test {

// A clock the test moves by hand.
class ManualClock final : public Clock {
 public:
  [[nodiscard]] std::chrono::nanoseconds now() const noexcept override { return now_; }
  void advance(std::chrono::nanoseconds dt) noexcept { now_ += dt; }

 private:
  std::chrono::nanoseconds now_{std::chrono::seconds(1)};
};

class FakeCanBus;

// Something on the fake bus that sees every frame the host sends and may answer at once.
class FakeNode {
 public:
  virtual ~FakeNode() = default;
  virtual void on_frame(FakeCanBus& bus, const can::CanFrame& frame) = 0;
};

// A CanBus for tests: frames the host sends are recorded and handed to the attached nodes
// synchronously; what they answer queues for receive(). wait_readable() never sleeps: with
// nothing queued it advances the manual clock by the timeout and reports false, so timeouts
// are deterministic. Fixed-capacity queues: nothing allocates once `sent` is reserved or
// recording is off.
class FakeCanBus final : public can::CanBus {
 public:
  FakeCanBus(std::string name, ManualClock& clock) : name_(std::move(name)), clock_(clock) {
    sent.reserve(4096);
  }

  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

  [[nodiscard]] can::SendResult send(const can::CanFrame& frame) noexcept override {
    if (send_result != can::SendResult::kOk) return send_result;
    if (record_sent) sent.push_back(frame);
    for (FakeNode* n : nodes)
      n->on_frame(*this, frame);
    return can::SendResult::kOk;
  }

  [[nodiscard]] bool receive(can::CanFrame& frame) noexcept override {
    if (rx_head_ == rx_tail_) return false;
    frame = rx_[rx_head_++ % rx_.size()];
    return true;
  }

  [[nodiscard]] bool wait_readable(std::chrono::nanoseconds timeout) noexcept override {
    ++waits;
    if (rx_head_ != rx_tail_) return true;
    clock_.advance(timeout);
    return false;
  }

  [[nodiscard]] bool poll_event(can::BusEvent& event) noexcept override {
    if (ev_head_ == ev_tail_) return false;
    event = events_[ev_head_++ % events_.size()];
    return true;
  }

  void set_filters(std::span<const can::CanFilter>) override {}

  // What a node (or the test) puts on the bus for the host.
  void push_rx(const can::CanFrame& frame) noexcept {
    if (rx_tail_ - rx_head_ < rx_.size()) rx_[rx_tail_++ % rx_.size()] = frame;
  }
  void push_event(const can::BusEvent& event) noexcept {
    if (ev_tail_ - ev_head_ < events_.size()) events_[ev_tail_++ % events_.size()] = event;
  }
  [[nodiscard]] std::size_t queued() const noexcept { return rx_tail_ - rx_head_; }

  std::vector<FakeNode*> nodes;
  std::vector<can::CanFrame> sent;
  bool record_sent = true;
  can::SendResult send_result = can::SendResult::kOk;
  std::size_t waits = 0;

 private:
  std::string name_;
  ManualClock& clock_;
  std::array<can::CanFrame, 1024> rx_{};
  std::size_t rx_head_ = 0;
  std::size_t rx_tail_ = 0;
  std::array<can::BusEvent, 16> events_{};
  std::size_t ev_head_ = 0;
  std::size_t ev_tail_ = 0;
};

// Builds a frame from an id and its data bytes.
inline can::CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  return krhr::test::can_frame(id, bytes);
}

}  // namespace krhr::canopen::test
