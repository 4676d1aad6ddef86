#include "control/can/virtual_bus.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "control/can/fixed_ring.hpp"

namespace krhr::can {
namespace {

constexpr std::size_t kEventCapacity = 64;

bool is_valid(const CanFrame& frame) noexcept {
  return frame.id <= kMaxStandardId && frame.dlc <= kMaxDlc;
}

bool passes(const std::vector<CanFilter>& filters, const CanFrame& frame) noexcept {
  if (filters.empty()) return true;
  return std::any_of(filters.begin(), filters.end(),
                     [&](const CanFilter& f) { return (frame.id & f.mask) == (f.id & f.mask); });
}

}  // namespace

struct VirtualBus::Impl {
  class Port;

  // A frame accepted onto the bus and waiting to be handed to the participants. Delivery is
  // drained by the outermost call so that a node answering from inside on_frame() queues its
  // answer behind the frame being delivered instead of recursing.
  struct Pending {
    CanFrame frame;
    const void* sender = nullptr;
    bool corrupt = false;
  };
  struct Delayed {
    CanFrame frame;
    const void* sender = nullptr;
    std::chrono::nanoseconds due{0};
  };

  Impl(VirtualBus& owner, Options opts);

  SendResult put(const void* sender, const CanFrame& frame) noexcept;
  void enqueue(const void* sender, const CanFrame& frame, bool corrupt) noexcept;
  void account(const CanFrame& frame) noexcept;
  void drain() noexcept;
  void deliver(const Pending& item) noexcept;

  VirtualBus& self;
  Options options;
  std::vector<std::unique_ptr<Port>> ports;
  std::vector<VirtualNode*> nodes;
  FrameHook hook;
  detail::FixedRing<Pending> pending;
  std::vector<Delayed> delayed;  // sorted by due time, FIFO among equal times; capacity fixed
  std::chrono::nanoseconds now{0};
  bool bus_off = false;
  bool draining = false;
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
    return bus_.put(this, frame);
  }
  [[nodiscard]] bool receive(CanFrame& frame) noexcept override { return rx_.pop(frame); }
  // The simulation runs in one thread: waiting could never make a frame arrive.
  [[nodiscard]] bool wait_readable(std::chrono::nanoseconds /*timeout*/) noexcept override {
    return !rx_.empty();
  }
  [[nodiscard]] bool poll_event(BusEvent& event) noexcept override { return events_.pop(event); }
  void set_filters(std::span<const CanFilter> filters) override {
    filters_.assign(filters.begin(), filters.end());
  }

  void offer(const CanFrame& frame) noexcept {
    if (!passes(filters_, frame)) return;
    if (!rx_.push(frame)) report(BusEventKind::kRxOverflow);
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
  detail::FixedRing<CanFrame> rx_;
  detail::FixedRing<BusEvent> events_;
  std::vector<CanFilter> filters_;
  std::uint64_t events_lost_ = 0;
};

VirtualBus::Impl::Impl(VirtualBus& owner, Options opts)
    : self(owner),
      options(std::move(opts)),
      pending(options.port_queue_capacity == 0 ? 1 : options.port_queue_capacity) {
  if (options.port_queue_capacity == 0) {
    throw std::invalid_argument("VirtualBus '" + options.name +
                                "': port_queue_capacity must be at least 1, got 0");
  }
  if (options.bitrate_bit_s == 0) {
    throw std::invalid_argument("VirtualBus '" + options.name +
                                "': bitrate_bit_s must be positive, got 0");
  }
  delayed.reserve(options.port_queue_capacity);
}

SendResult VirtualBus::Impl::put(const void* sender, const CanFrame& frame) noexcept {
  if (!is_valid(frame)) return SendResult::kError;
  if (bus_off) return SendResult::kBusOff;
  const HookDecision decision = hook ? hook(frame) : HookDecision{};
  switch (decision.action) {
    case HookAction::kDrop:
      account(frame);  // the frame was on the wire; nobody received it
      return SendResult::kOk;
    case HookAction::kDelay:
      if (decision.delay.count() > 0) {
        if (delayed.size() == delayed.capacity()) {
          ++lost_frames;
          return SendResult::kTxQueueFull;
        }
        const auto due = now + decision.delay;
        const auto at = std::upper_bound(delayed.begin(), delayed.end(), due,
                                         [](auto t, const Delayed& d) { return t < d.due; });
        delayed.insert(at, Delayed{frame, sender, due});
        return SendResult::kOk;
      }
      break;
    case HookAction::kCorrupt:
    case HookAction::kDeliver:
      break;
  }
  if (pending.size() == pending.capacity()) {
    ++lost_frames;
    return SendResult::kTxQueueFull;
  }
  enqueue(sender, frame, decision.action == HookAction::kCorrupt);
  drain();
  return SendResult::kOk;
}

void VirtualBus::Impl::enqueue(const void* sender, const CanFrame& frame, bool corrupt) noexcept {
  if (!pending.push(Pending{frame, sender, corrupt})) {
    ++lost_frames;
    return;
  }
  account(frame);
}

void VirtualBus::Impl::account(const CanFrame& frame) noexcept {
  const auto bits = static_cast<std::uint64_t>(worst_case_frame_bits(frame.dlc));
  total_bits += bits;
  window_bits += bits;
  ++total_frames;
}

void VirtualBus::Impl::drain() noexcept {
  if (draining) return;
  draining = true;
  Pending item;
  while (pending.pop(item))
    deliver(item);
  draining = false;
}

void VirtualBus::Impl::deliver(const Pending& item) noexcept {
  for (const auto& port : ports) {
    if (port.get() == item.sender) continue;
    if (item.corrupt) {
      port->report(BusEventKind::kProtocolError);
    } else {
      port->offer(item.frame);
    }
  }
  if (item.corrupt) return;
  // Indexed: a node may detach itself from inside on_frame().
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    VirtualNode* node = nodes[i];
    if (node != item.sender) node->on_frame(self, item.frame);
  }
}

VirtualBus::VirtualBus(Options options)
    : impl_(std::make_unique<Impl>(*this, std::move(options))) {}
VirtualBus::~VirtualBus() = default;

const std::string& VirtualBus::name() const noexcept {
  return impl_->options.name;
}

CanBus& VirtualBus::open_port() {
  impl_->ports.push_back(std::make_unique<Impl::Port>(*impl_, impl_->options.port_queue_capacity));
  return *impl_->ports.back();
}

void VirtualBus::attach(VirtualNode& node) {
  auto& nodes = impl_->nodes;
  if (std::find(nodes.begin(), nodes.end(), &node) == nodes.end()) nodes.push_back(&node);
}

void VirtualBus::detach(VirtualNode& node) {
  auto& nodes = impl_->nodes;
  nodes.erase(std::remove(nodes.begin(), nodes.end(), &node), nodes.end());
}

void VirtualBus::transmit_from_node(const VirtualNode& sender, const CanFrame& frame) noexcept {
  const SendResult result = impl_->put(&sender, frame);
  // A full internal queue is already counted by put().
  if (result == SendResult::kBusOff || result == SendResult::kError) ++impl_->lost_frames;
}

void VirtualBus::set_hook(FrameHook hook) {
  impl_->hook = std::move(hook);
}

void VirtualBus::advance_time(std::chrono::nanoseconds dt) noexcept {
  Impl& d = *impl_;
  d.now += dt;
  std::size_t due = 0;
  while (due < d.delayed.size() && d.delayed[due].due <= d.now)
    ++due;
  for (std::size_t i = 0; i < due; ++i) {
    if (d.bus_off) {
      ++d.lost_frames;
    } else {
      d.enqueue(d.delayed[i].sender, d.delayed[i].frame, false);
    }
  }
  d.delayed.erase(d.delayed.begin(), d.delayed.begin() + static_cast<std::ptrdiff_t>(due));
  d.drain();
}

std::chrono::nanoseconds VirtualBus::now() const noexcept {
  return impl_->now;
}

void VirtualBus::set_bus_off(bool off) noexcept {
  if (impl_->bus_off == off) return;
  impl_->bus_off = off;
  for (const auto& port : impl_->ports) {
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
