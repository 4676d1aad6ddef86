#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string_view>

#include "control/can/can_frame.hpp"

namespace krhr::can {

enum class SendResult : std::uint8_t {
  kOk,
  kTxQueueFull,  // ENOBUFS or a full virtual queue: the frame was NOT sent
  kBusOff,       // the controller is bus-off: nothing can be sent
  kError,        // any other failure (reported as a BusEvent too)
};

// Conditions of the bus itself, as opposed to frames. Every one is reported, none ignored.
enum class BusEventKind : std::uint8_t {
  kTxQueueFull,    // a send was refused (ENOBUFS)
  kRxOverflow,     // received frames were lost (socket or controller overrun)
  kErrorWarning,   // error counters above the warning level (96)
  kErrorPassive,   // error counters above 127
  kBusOff,         // transmit error counter above 255
  kBusRestarted,   // back to error-active after bus-off
  kProtocolError,  // bit, form, stuff, CRC or ACK error
  kTransceiverError,
  kNoAck,  // nobody acknowledged our frames (no node on the bus)
  kLostArbitration,
};

struct BusEvent {
  BusEventKind kind{};
  std::uint32_t detail = 0;  // implementation-specific detail (e.g. raw error-frame bits)
};

// Acceptance filter: a received frame passes if (frame.id & mask) == (id & mask).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};

// One CAN interface as the host sees it. All calls are non-blocking except wait_readable,
// which waits at most `timeout`. Implementations: SocketCanBus (Linux raw CAN sockets) and the
// ports of VirtualBus (in memory, for simulation and tests).
class CanBus {
 public:
  virtual ~CanBus() = default;

  // Name as the trace and the user see it ("can0").
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;

  [[nodiscard]] virtual SendResult send(const CanFrame& frame) noexcept = 0;

  // Returns true and fills `frame` when a frame that passes the filters is waiting.
  [[nodiscard]] virtual bool receive(CanFrame& frame) noexcept = 0;

  // As receive(), and `arrival` is the instant the frame's last bit left the wire, on the clock
  // of the bus (the simulated bus: its own time, which is the simulation's clock), or
  // kUnknownArrival when the transport cannot tell (the caller then uses its own clock).
  [[nodiscard]] virtual bool receive_timed(CanFrame& frame,
                                           std::chrono::nanoseconds& arrival) noexcept {
    arrival = kUnknownArrival;
    return receive(frame);
  }
  static constexpr std::chrono::nanoseconds kUnknownArrival = std::chrono::nanoseconds::min();

  // Waits until a frame is readable or `timeout` has passed; true when readable.
  [[nodiscard]] virtual bool wait_readable(std::chrono::nanoseconds timeout) noexcept = 0;

  // Returns true and fills `event` when a bus condition is pending.
  [[nodiscard]] virtual bool poll_event(BusEvent& event) noexcept = 0;

  // Replaces the acceptance filters (set-up time only; may allocate). Empty: accept all.
  virtual void set_filters(std::span<const CanFilter> filters) = 0;
};

}  // namespace krhr::can
