#include "control/can/virtual_bus.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <utility>

#include "control/can/fixed_ring.hpp"
#include "control/can/frame_timing.hpp"

namespace krhr::can {
namespace {

using std::chrono::nanoseconds;

constexpr std::size_t kEventCapacity = 64;
constexpr nanoseconds kNever = nanoseconds::max();

bool is_valid(const CanFrame& frame) noexcept {
  return frame.id <= kMaxStandardId && frame.dlc <= kMaxDlc;
}

bool passes(const std::vector<CanFilter>& filters, const CanFrame& frame) noexcept {
  if (filters.empty()) return true;
  return std::any_of(filters.begin(), filters.end(),
                     [&](const CanFilter& f) { return (frame.id & f.mask) == (f.id & f.mask); });
}

struct TimedFrame {
  CanFrame frame;
  nanoseconds arrival{0};
};

}  // namespace

struct VirtualBus::Impl {
  class Port;

  // A frame in some participant's transmit queue.
  struct Queued {
    CanFrame frame;
    const void* sender = nullptr;
    nanoseconds ready{0};
    std::uint64_t seq = 0;  // queueing order: FIFO among equal identifiers
    HookAction action = HookAction::kDeliver;
  };
  struct Participant {
    const void* id = nullptr;
    std::size_t queued = 0;
  };

  Impl(VirtualBus& owner, Options opts);

  SendResult queue(const void* sender, const CanFrame& frame, nanoseconds ready) noexcept;
  Participant* participant(const void* id) noexcept;
  void discard_queued_of(const void* sender) noexcept;
  [[nodiscard]] nanoseconds earliest_ready() const noexcept;
  void start_transmission(nanoseconds at) noexcept;
  void finish_transmission() noexcept;
  void deliver(const Queued& item) noexcept;
  void run_until(nanoseconds t) noexcept;

  VirtualBus& self;
  Options options;
  std::vector<std::unique_ptr<Port>> ports;
  std::vector<VirtualNode*> nodes;
  std::vector<Participant> participants;  // ports and nodes, for the transmit-queue limits
  FrameHook hook;
  FrameMonitor monitor;
  std::vector<Queued> queued;  // capacity fixed at set-up; unordered (arbitration scans it)
  std::uint64_t next_seq = 0;
  bool on_wire = false;
  Queued wire;  // the frame being transmitted
  int wire_bits = 0;
  nanoseconds wire_end{0};
  nanoseconds now{0};
  bool bus_off = false;
  std::uint64_t total_bits = 0;
  std::uint64_t total_frames = 0;
  std::uint64_t window_bits = 0;
  std::uint64_t lost_frames = 0;
};

class VirtualBus::Impl::Port final : public CanBus {
 public:
  Port(Impl& bus, std::size_t capacity) : bus_(bus), rx_(capacity), events_(kEventCapacity) {}

  [[nodiscard]] std::string_view name() const noexcept override { return bus_.options.name; }
  [[nodiscard]] SendResult send(const CanFrame& frame) noexcept override {
    return bus_.queue(this, frame, bus_.now);
  }
  [[nodiscard]] bool receive(CanFrame& frame) noexcept override {
    nanoseconds arrival{0};
    return receive_timed(frame, arrival);
  }
  [[nodiscard]] bool receive_timed(CanFrame& frame, nanoseconds& arrival) noexcept override {
    TimedFrame t;
    if (!rx_.pop(t)) return false;
    frame = t.frame;
    arrival = t.arrival;
    return true;
  }
  // The simulation runs in one thread: waiting could never make a frame arrive.
  [[nodiscard]] bool wait_readable(nanoseconds /*timeout*/) noexcept override {
    return !rx_.empty();
  }
  [[nodiscard]] bool poll_event(BusEvent& event) noexcept override { return events_.pop(event); }
  void set_filters(std::span<const CanFilter> filters) override {
    filters_.assign(filters.begin(), filters.end());
  }

  void offer(const CanFrame& frame, nanoseconds arrival) noexcept {
    if (!passes(filters_, frame)) return;
    if (!rx_.push(TimedFrame{frame, arrival})) report(BusEventKind::kRxOverflow);
  }

  // Consecutive events of one kind are merged; `detail` counts them.
  void report(BusEventKind kind) noexcept {
    if (!events_.empty() && events_.back().kind == kind) {
      ++events_.back().detail;
      return;
    }
    if (!events_.push(BusEvent{kind, 1})) ++events_lost_;
  }

 private:
  Impl& bus_;
  detail::FixedRing<TimedFrame> rx_;
  detail::FixedRing<BusEvent> events_;
  std::vector<CanFilter> filters_;
  std::uint64_t events_lost_ = 0;
};

VirtualBus::Impl::Impl(VirtualBus& owner, Options opts) : self(owner), options(std::move(opts)) {
  if (options.port_queue_capacity == 0) {
    throw std::invalid_argument("VirtualBus '" + options.name +
                                "': port_queue_capacity must be at least 1, got 0");
  }
  if (options.tx_queue_capacity == 0) {
    throw std::invalid_argument("VirtualBus '" + options.name +
                                "': tx_queue_capacity must be at least 1, got 0");
  }
  if (options.bitrate_bit_s == 0) {
    throw std::invalid_argument("VirtualBus '" + options.name +
                                "': bitrate_bit_s must be positive, got 0");
  }
}

VirtualBus::Impl::Participant* VirtualBus::Impl::participant(const void* id) noexcept {
  for (Participant& p : participants) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

SendResult VirtualBus::Impl::queue(const void* sender, const CanFrame& frame,
                                   nanoseconds ready) noexcept {
  if (!is_valid(frame)) return SendResult::kError;
  if (bus_off) return SendResult::kBusOff;
  Participant* p = participant(sender);
  if (p == nullptr) return SendResult::kError;  // a detached node
  if (p->queued >= options.tx_queue_capacity) return SendResult::kTxQueueFull;
  const HookDecision decision = hook ? hook(frame) : HookDecision{};
  Queued item;
  item.frame = frame;
  item.sender = sender;
  item.ready = std::max(ready, now);
  item.seq = next_seq++;
  item.action = decision.action;
  if (decision.action == HookAction::kDelay) {
    item.ready += std::max(decision.delay, nanoseconds{0});
    item.action = HookAction::kDeliver;
  }
  queued.push_back(item);  // within the reserved capacity: counted per participant above
  ++p->queued;
  return SendResult::kOk;
}

void VirtualBus::Impl::discard_queued_of(const void* sender) noexcept {
  for (std::size_t i = 0; i < queued.size();) {
    if (queued[i].sender == sender) {
      queued[i] = queued.back();
      queued.pop_back();
    } else {
      ++i;
    }
  }
  if (on_wire && wire.sender == sender) on_wire = false;
}

nanoseconds VirtualBus::Impl::earliest_ready() const noexcept {
  nanoseconds t = kNever;
  for (const Queued& q : queued)
    t = std::min(t, q.ready);
  return t;
}

// Arbitration at `at`: the lowest identifier among the frames ready by then (ties: the one
// queued first). Called only when some frame is ready at `at`.
void VirtualBus::Impl::start_transmission(nanoseconds at) noexcept {
  std::size_t best = queued.size();
  for (std::size_t i = 0; i < queued.size(); ++i) {
    const Queued& q = queued[i];
    if (q.ready > at) continue;
    if (best == queued.size() || q.frame.id < queued[best].frame.id ||
        (q.frame.id == queued[best].frame.id && q.seq < queued[best].seq)) {
      best = i;
    }
  }
  if (best == queued.size()) return;
  wire = queued[best];
  queued[best] = queued.back();
  queued.pop_back();
  if (Participant* p = participant(wire.sender)) --p->queued;
  on_wire = true;
  now = at;
  wire_bits = exact_frame_bits(wire.frame);
  wire_end = at + bits_duration(wire_bits, options.bitrate_bit_s);
}

void VirtualBus::Impl::finish_transmission() noexcept {
  on_wire = false;
  now = wire_end;
  const auto bits = static_cast<std::uint64_t>(wire_bits);
  total_bits += bits;
  window_bits += bits;
  ++total_frames;
  const Queued item = wire;  // on_frame() may queue frames meanwhile
  deliver(item);
}

void VirtualBus::Impl::deliver(const Queued& item) noexcept {
  if (item.action == HookAction::kDrop) return;
  const bool corrupt = item.action == HookAction::kCorrupt;
  for (const auto& port : ports) {
    if (port.get() == item.sender) continue;
    if (corrupt) {
      port->report(BusEventKind::kProtocolError);
    } else {
      port->offer(item.frame, now);
    }
  }
  if (corrupt) return;
  if (monitor) {
    const bool from_port = std::any_of(ports.begin(), ports.end(),
                                       [&](const auto& p) { return p.get() == item.sender; });
    monitor(item.frame, now, from_port);
  }
  // Indexed: a node may detach itself from inside on_frame().
  for (std::size_t i = 0; i < nodes.size();) {
    VirtualNode* node = nodes[i];
    if (node != item.sender) node->on_frame(self, item.frame);
    if (i < nodes.size() && nodes[i] == node) ++i;
  }
}

void VirtualBus::Impl::run_until(nanoseconds t) noexcept {
  for (;;) {
    if (on_wire) {
      if (wire_end > t) break;
      finish_transmission();
      continue;
    }
    const nanoseconds ready = earliest_ready();
    if (ready == kNever) break;
    const nanoseconds start = std::max(now, ready);
    if (start > t) break;
    start_transmission(start);
  }
  if (t > now) now = t;
}

VirtualBus::VirtualBus(Options options)
    : impl_(std::make_unique<Impl>(*this, std::move(options))) {}
VirtualBus::~VirtualBus() = default;

const std::string& VirtualBus::name() const noexcept {
  return impl_->options.name;
}

std::uint32_t VirtualBus::bitrate_bit_s() const noexcept {
  return impl_->options.bitrate_bit_s;
}

CanBus& VirtualBus::open_port() {
  Impl& d = *impl_;
  d.ports.push_back(std::make_unique<Impl::Port>(d, d.options.port_queue_capacity));
  d.participants.push_back({d.ports.back().get(), 0});
  d.queued.reserve(d.participants.size() * d.options.tx_queue_capacity);
  return *d.ports.back();
}

void VirtualBus::attach(VirtualNode& node) {
  Impl& d = *impl_;
  if (std::find(d.nodes.begin(), d.nodes.end(), &node) != d.nodes.end()) return;
  d.nodes.push_back(&node);
  d.participants.push_back({&node, 0});
  d.queued.reserve(d.participants.size() * d.options.tx_queue_capacity);
}

void VirtualBus::detach(VirtualNode& node) {
  Impl& d = *impl_;
  d.nodes.erase(std::remove(d.nodes.begin(), d.nodes.end(), &node), d.nodes.end());
  d.discard_queued_of(&node);
  d.participants.erase(std::remove_if(d.participants.begin(), d.participants.end(),
                                      [&](const Impl::Participant& p) { return p.id == &node; }),
                       d.participants.end());
}

void VirtualBus::transmit_from_node(const VirtualNode& sender, const CanFrame& frame) noexcept {
  transmit_from_node_at(sender, frame, impl_->now);
}

void VirtualBus::transmit_from_node_at(const VirtualNode& sender, const CanFrame& frame,
                                       std::chrono::nanoseconds ready_at) noexcept {
  if (impl_->queue(&sender, frame, ready_at) != SendResult::kOk) ++impl_->lost_frames;
}

void VirtualBus::set_hook(FrameHook hook) {
  impl_->hook = std::move(hook);
}

void VirtualBus::set_monitor(FrameMonitor monitor) {
  impl_->monitor = std::move(monitor);
}

void VirtualBus::advance_to(std::chrono::nanoseconds t) noexcept {
  impl_->run_until(t);
}

void VirtualBus::advance_time(std::chrono::nanoseconds dt) noexcept {
  if (dt.count() > 0) impl_->run_until(impl_->now + dt);
}

std::chrono::nanoseconds VirtualBus::now() const noexcept {
  return impl_->now;
}

std::chrono::nanoseconds VirtualBus::next_event_time() const noexcept {
  const Impl& d = *impl_;
  if (d.on_wire) return d.wire_end;
  const nanoseconds ready = d.earliest_ready();
  return ready == kNever ? kNever : std::max(ready, d.now);
}

bool VirtualBus::idle() const noexcept {
  return !impl_->on_wire && impl_->queued.empty();
}

void VirtualBus::set_bus_off(bool off) noexcept {
  Impl& d = *impl_;
  if (d.bus_off == off) return;
  d.bus_off = off;
  if (off) {
    d.lost_frames += d.queued.size() + (d.on_wire ? 1u : 0u);
    d.queued.clear();
    d.on_wire = false;
    for (Impl::Participant& p : d.participants)
      p.queued = 0;
  }
  for (const auto& port : d.ports) {
    port->report(off ? BusEventKind::kBusOff : BusEventKind::kBusRestarted);
  }
}

std::uint64_t VirtualBus::total_bits() const noexcept {
  return impl_->total_bits;
}
std::uint64_t VirtualBus::total_frames() const noexcept {
  return impl_->total_frames;
}
std::uint64_t VirtualBus::lost_frames() const noexcept {
  return impl_->lost_frames;
}

double VirtualBus::take_load(std::chrono::nanoseconds window) noexcept {
  const std::uint64_t bits = std::exchange(impl_->window_bits, 0);
  if (window.count() <= 0) return 0.0;
  const double capacity_bits = static_cast<double>(impl_->options.bitrate_bit_s) *
                               std::chrono::duration<double>(window).count();
  return static_cast<double>(bits) / capacity_bits;
}

}  // namespace krhr::can
