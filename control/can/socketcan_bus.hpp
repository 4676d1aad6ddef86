#pragma once

#include <cstdint>
#include <string>

#include "control/can/can_bus.hpp"
#include "control/can/fixed_ring.hpp"

namespace krhr::can {

// A Linux raw CAN socket (SocketCAN) bound to one interface ("can0", "vcan0"). Non-blocking;
// error frames are enabled (CAN_ERR_MASK) and decoded into BusEvents (see socketcan_codec.hpp
// for the mapping), kernel receive-queue drops (SO_RXQ_OVFL) become kRxOverflow events whose
// detail is the number of frames lost. A send refused with ENOBUFS returns kTxQueueFull and
// raises a kTxQueueFull event. Events raised by a failed system call carry errno in `detail`:
// ENETDOWN on send -> kBusOff, other send/receive failures -> kTransceiverError.
//
// One thread uses the bus at a time (the control thread). Data frames read while looking for
// events wait in a fixed stash; nothing allocates after construction except set_filters().
class SocketCanBus final : public CanBus {
 public:
  struct Options {
    std::size_t stash_capacity = 256;  // data frames read ahead by poll_event()
    std::size_t event_capacity = 64;
  };
  // Throws std::invalid_argument for an empty or too long name and std::runtime_error naming the
  // interface when it cannot be opened (no SocketCAN in the kernel, no such interface, ...).
  explicit SocketCanBus(std::string interface_name) : SocketCanBus(std::move(interface_name), {}) {}
  SocketCanBus(std::string interface_name, Options options);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  [[nodiscard]] std::string_view name() const noexcept override { return name_; }
  [[nodiscard]] SendResult send(const CanFrame& frame) noexcept override;
  [[nodiscard]] bool receive(CanFrame& frame) noexcept override;
  // poll() on the socket; true also when only an error frame is waiting.
  [[nodiscard]] bool wait_readable(std::chrono::nanoseconds timeout) noexcept override;
  [[nodiscard]] bool poll_event(BusEvent& event) noexcept override;
  void set_filters(std::span<const CanFilter> filters) override;

  [[nodiscard]] int fd() const noexcept { return fd_; }
  // errno of the last failed system call, 0 if none.
  [[nodiscard]] int last_errno() const noexcept { return last_errno_; }
  // Frames dropped by the kernel socket queue since the bus was opened (SO_RXQ_OVFL).
  [[nodiscard]] std::uint64_t kernel_drops() const noexcept { return kernel_drops_; }
  // Events lost because the event queue was full; frames ignored (29-bit ids, bad length).
  [[nodiscard]] std::uint64_t events_lost() const noexcept { return events_lost_; }
  [[nodiscard]] std::uint64_t frames_ignored() const noexcept { return frames_ignored_; }

 private:
  bool read_one() noexcept;  // false when nothing more is readable now
  void raise(BusEventKind kind, std::uint32_t detail) noexcept;

  std::string name_;
  int fd_ = -1;
  detail::FixedRing<CanFrame> stash_;
  detail::FixedRing<BusEvent> events_;
  std::uint32_t last_overflow_counter_ = 0;
  std::uint64_t kernel_drops_ = 0;
  std::uint64_t events_lost_ = 0;
  std::uint64_t frames_ignored_ = 0;
  int last_errno_ = 0;
};

}  // namespace krhr::can
