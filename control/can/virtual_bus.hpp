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

// A simulated device on a VirtualBus (a simulated drive, a bridge to an outside transport).
// on_frame() is called when a frame's last bit is on the wire (bus.now() is that instant), in
// the thread that advances the bus's time, for every frame except the node's own. The node
// answers through transmit_from_node() / transmit_from_node_at(); the answer waits in the
// node's transmit queue and goes on the wire when it wins arbitration.
class VirtualNode {
 public:
  virtual ~VirtualNode() = default;
  virtual void on_frame(VirtualBus& bus, const CanFrame& frame) noexcept = 0;
};

// What a FrameHook decides for one frame.
enum class HookAction : std::uint8_t { kDeliver, kDrop, kDelay, kCorrupt };
struct HookDecision {
  HookAction action = HookAction::kDeliver;
  std::chrono::nanoseconds delay{0};  // with kDelay: the frame is held back this long first
};
// Called once for every frame a port or node queues, when it is queued. Set up before use;
// the call itself must not allocate.
//   kDrop:    the frame takes its time on the wire, then nobody receives it;
//   kDelay:   the frame becomes ready for arbitration `delay` later than asked;
//   kCorrupt: the frame takes its time on the wire, then every receiver sees a protocol error
//             (BusEventKind::kProtocolError) instead of it, and it is not retransmitted.
using FrameHook = std::function<HookDecision(const CanFrame&)>;

// Called for every frame that reached the receivers, with the instant its transmission ended
// (bus time) and whether a port (the host side) sent it. Set up before use; the call must not
// allocate. This is the wire as a bus monitor (candump) sees it: every frame of every
// participant, in the order they were on the wire.
using FrameMonitor =
    std::function<void(const CanFrame&, std::chrono::nanoseconds end, bool from_port)>;

// An in-memory classical CAN bus with real timing, connecting host ports (CanBus) and
// simulated nodes.
//
// Timing model (ISO 11898-1 at the bus's bitrate, see frame_timing.hpp):
//   - every participant has a transmit queue; a queued frame is ready at once (or at the time
//     given to transmit_from_node_at()); a port's send() queues at the bus's current time;
//   - when the bus is idle, the ready frames of all participants arbitrate: the lowest
//     identifier wins (ties: the one queued first); a participant's own frames are ordered the
//     same way, as by a controller with several transmit buffers;
//   - the winner occupies the bus for its exact bit time (stuffing from its own bits, CRC-15,
//     delimiters, ACK, EOF and intermission); nothing else starts meanwhile;
//   - when its last bit is on the wire, every other participant receives it (ports subject to
//     their filters, nodes through on_frame()) and the monitor records it.
// Time is simulated and belongs to the caller: nothing happens until advance_to() or
// advance_time() moves it, and then everything due up to the new time happens in order, event
// by event (no per-bit stepping). next_event_time() tells when the next thing happens, so a
// caller can jump from event to event. A caller that maps wall-clock time onto the bus (a
// bridge to another transport) advances it to its clock and injects outside frames with
// transmit_from_node() from a node of its own.
//
// After set-up (open_port, attach, set_hook, set_monitor) nothing allocates: queues are
// fixed-capacity; a full transmit queue refuses the frame (kTxQueueFull on a port, counted in
// lost_frames() for a node); a full receive queue loses the frame and reports kRxOverflow on
// that port. Bits are counted when a frame leaves the wire (dropped and corrupted frames too).
//
// Not thread-safe: the bus, its ports and its nodes are used from one thread (the simulation
// is deterministic because of it). On a port, wait_readable() never waits (waiting could not
// make a frame arrive); it tells whether a frame is queued. Port events merge consecutive
// events of one kind; their `detail` counts them. receive_timed() gives the instant the frame
// left the wire (bus time).
class VirtualBus {
 public:
  struct Options {
    std::string name = "can0";
    std::uint32_t bitrate_bit_s = 1'000'000;
    std::size_t port_queue_capacity = 1024;  // receive queue of each port
    std::size_t tx_queue_capacity = 256;     // transmit queue of each port and node
  };
  explicit VirtualBus(Options options);
  ~VirtualBus();
  VirtualBus(const VirtualBus&) = delete;
  VirtualBus& operator=(const VirtualBus&) = delete;

  [[nodiscard]] const std::string& name() const noexcept;
  [[nodiscard]] std::uint32_t bitrate_bit_s() const noexcept;

  // A host-side endpoint. The bus owns it; the reference stays valid for the bus's lifetime.
  CanBus& open_port();
  // Attach a simulated node (not owned; it must outlive the bus or be detached). Detaching
  // discards the frames the node still had queued.
  void attach(VirtualNode& node);
  void detach(VirtualNode& node);

  // Queues a frame at the node's transmit queue, ready now / at `ready_at` (not before now).
  void transmit_from_node(const VirtualNode& sender, const CanFrame& frame) noexcept;
  void transmit_from_node_at(const VirtualNode& sender, const CanFrame& frame,
                             std::chrono::nanoseconds ready_at) noexcept;

  void set_hook(FrameHook hook);
  void set_monitor(FrameMonitor monitor);

  // Simulated time: runs every arbitration, transmission and delivery due up to `t` (no-op
  // when t is not in the future), then sets the bus time to t.
  void advance_to(std::chrono::nanoseconds t) noexcept;
  void advance_time(std::chrono::nanoseconds dt) noexcept;
  [[nodiscard]] std::chrono::nanoseconds now() const noexcept;
  // When the frame on the wire ends, or when the next queued frame can start; max() when the
  // bus is idle with nothing queued.
  [[nodiscard]] std::chrono::nanoseconds next_event_time() const noexcept;
  // Nothing on the wire and nothing queued.
  [[nodiscard]] bool idle() const noexcept;

  // Puts the bus into (or out of) bus-off: the frame on the wire and every queued frame are
  // lost, sends fail with kBusOff, and every port gets the event.
  void set_bus_off(bool off) noexcept;

  // Bit accounting (exact bits of the frames that left the wire).
  [[nodiscard]] std::uint64_t total_bits() const noexcept;
  [[nodiscard]] std::uint64_t total_frames() const noexcept;
  // Bits that left the wire since the previous call, divided by what the bitrate allows in
  // `window`.
  [[nodiscard]] double take_load(std::chrono::nanoseconds window) noexcept;

  // Frames that never reached the wire for a reason of the bus itself: queued by a node while
  // bus-off, malformed or into a full transmit queue, or still queued when the bus went off.
  [[nodiscard]] std::uint64_t lost_frames() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace krhr::can
