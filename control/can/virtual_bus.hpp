#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "control/can/can_bus.hpp"

namespace krhr::can {

class VirtualBus;

// A simulated device on a VirtualBus (a simulated drive, for instance). It is called
// synchronously when a frame reaches it, in the thread that sent the frame, so a whole
// simulated bus runs deterministically in one thread. It may answer at once through
// VirtualBus::transmit_from_node().
class VirtualNode {
 public:
  virtual ~VirtualNode() = default;
  virtual void on_frame(VirtualBus& bus, const CanFrame& frame) noexcept = 0;
};

// What a FrameHook decides for one frame.
enum class HookAction : std::uint8_t { kDeliver, kDrop, kDelay, kCorrupt };
struct HookDecision {
  HookAction action = HookAction::kDeliver;
  std::chrono::nanoseconds delay{0};  // with kDelay: delivered once bus time has advanced this much
};
// Called for every frame put on the bus (from a port or a node). Set up before use; the call
// itself must not allocate. A corrupted frame is never delivered: every receiver sees a
// protocol error instead (BusEventKind::kProtocolError), as on a real bus.
using FrameHook = std::function<HookDecision(const CanFrame&)>;

// An in-memory CAN bus connecting any number of host ports (CanBus) and simulated nodes.
// A frame sent by one participant reaches every other participant, subject to each port's
// filters. Every frame is accounted with its worst-case bit time (55 + 10 n bits); the bus
// reports its load over a window. After set-up nothing allocates: queues are fixed-capacity,
// and a full receive queue loses the frame and reports kRxOverflow on that port.
//
// Not thread-safe: the bus, its ports and its nodes are used from one thread (the simulation
// is deterministic because of it). Delivery is synchronous: when send() returns, every port
// has the frame queued and every node has seen it, together with everything the nodes sent in
// answer (in FIFO order). On a port, wait_readable() never waits; it tells whether a frame is
// queued. Port events merge consecutive events of one kind; their `detail` counts them.
// A frame's bits are counted when it goes on the wire (a delayed frame: when it is delivered).
class VirtualBus {
 public:
  struct Options {
    std::string name = "can0";
    std::uint32_t bitrate_bit_s = 1'000'000;
    std::size_t port_queue_capacity = 1024;
  };
  explicit VirtualBus(Options options);
  ~VirtualBus();
  VirtualBus(const VirtualBus&) = delete;
  VirtualBus& operator=(const VirtualBus&) = delete;

  [[nodiscard]] const std::string& name() const noexcept;

  // A host-side endpoint. The bus owns it; the reference stays valid for the bus's lifetime.
  CanBus& open_port();
  // Attach a simulated node (not owned; it must outlive the bus or be detached).
  void attach(VirtualNode& node);
  void detach(VirtualNode& node);

  // Sends a frame on behalf of a node (from inside on_frame or from a simulation step).
  void transmit_from_node(const VirtualNode& sender, const CanFrame& frame) noexcept;

  void set_hook(FrameHook hook);

  // Simulated time: delayed frames are delivered when the bus time passes their due time.
  void advance_time(std::chrono::nanoseconds dt) noexcept;
  [[nodiscard]] std::chrono::nanoseconds now() const noexcept;

  // Puts the bus into (or out of) bus-off: sends fail with kBusOff and ports get the event.
  void set_bus_off(bool off) noexcept;

  // Bit accounting.
  [[nodiscard]] std::uint64_t total_bits() const noexcept;
  [[nodiscard]] std::uint64_t total_frames() const noexcept;
  // Bits put on the bus since the previous call, divided by what the bitrate allows in `window`.
  [[nodiscard]] double take_load(std::chrono::nanoseconds window) noexcept;

  // Frames that never reached the wire for a reason of the bus itself: sent by a node while
  // bus-off or malformed, or refused because an internal (pending or delay) queue was full.
  [[nodiscard]] std::uint64_t lost_frames() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace krhr::can
