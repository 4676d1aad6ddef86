#include "control/can/virtual_bus.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "control/can/frame_timing.hpp"
#include "tests/support/alloc_counter.hpp"

namespace krhr::can {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

CanFrame make_frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t first = 0) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < dlc; ++i)
    f.data[i] = static_cast<std::uint8_t>(first + i);
  return f;
}

// Bit time at 1 Mbit/s: one bit, one microsecond.
nanoseconds wire(const CanFrame& f) {
  return std::chrono::microseconds(exact_frame_bits(f));
}

struct Received {
  CanFrame frame;
  nanoseconds at{0};
};

std::vector<Received> drain(CanBus& port) {
  std::vector<Received> frames;
  Received r;
  while (port.receive_timed(r.frame, r.at))
    frames.push_back(r);
  return frames;
}

std::vector<std::uint32_t> ids(const std::vector<Received>& frames) {
  std::vector<std::uint32_t> out;
  for (const auto& r : frames)
    out.push_back(r.frame.id);
  return out;
}

std::vector<BusEvent> drain_events(CanBus& port) {
  std::vector<BusEvent> events;
  BusEvent e;
  while (port.poll_event(e))
    events.push_back(e);
  return events;
}

void settle(VirtualBus& bus) {
  for (int guard = 0; guard < 100'000 && !bus.idle(); ++guard)
    bus.advance_to(bus.next_event_time());
}

class RecordingNode : public VirtualNode {
 public:
  RecordingNode() { frames.reserve(4096); }
  void on_frame(VirtualBus& bus, const CanFrame& frame) noexcept override {
    frames.push_back({frame, bus.now()});
  }
  std::vector<Received> frames;
};

// Answers a SYNC (0x080) with its TPDO 0x180 + node_id, `latency` after the SYNC ended.
class SyncAnswerNode : public VirtualNode {
 public:
  explicit SyncAnswerNode(std::uint8_t node_id, nanoseconds latency = 0ns)
      : node_id_(node_id), latency_(latency) {}
  void on_frame(VirtualBus& bus, const CanFrame& frame) noexcept override {
    ++depth_;
    max_depth = std::max(max_depth, depth_);
    if (frame.id == 0x080) {
      bus.transmit_from_node_at(*this, make_frame(0x180u + node_id_, 8, node_id_),
                                bus.now() + latency_);
    }
    --depth_;
  }
  int max_depth = 0;

 private:
  std::uint8_t node_id_;
  nanoseconds latency_;
  int depth_ = 0;
};

// Answers a frame with id < limit and of its parity by the frame with id + 1: two of them
// play a long ping-pong of answers.
class ChainNode : public VirtualNode {
 public:
  ChainNode(std::uint32_t parity, std::uint32_t limit) : parity_(parity), limit_(limit) {}
  void on_frame(VirtualBus& bus, const CanFrame& frame) noexcept override {
    ++depth_;
    max_depth = std::max(max_depth, depth_);
    if (frame.id < limit_ && frame.id % 2 == parity_) {
      bus.transmit_from_node(*this, make_frame(frame.id + 1, 0));
    }
    --depth_;
  }
  int max_depth = 0;

 private:
  std::uint32_t parity_;
  std::uint32_t limit_;
  int depth_ = 0;
};

TEST(VirtualBus, DeliversAFrameWhenItsLastBitIsOnTheWireToEveryOtherPort) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  CanBus& c = bus.open_port();
  const CanFrame frame = make_frame(0x201, 4, 0x10);
  ASSERT_EQ(a.send(frame), SendResult::kOk);
  EXPECT_FALSE(b.wait_readable(1s)) << "nothing is on the wire before time passes";
  bus.advance_to(wire(frame) - 1ns);
  EXPECT_TRUE(drain(b).empty());
  bus.advance_to(wire(frame));
  const auto at_b = drain(b);
  ASSERT_EQ(at_b.size(), 1u);
  EXPECT_EQ(at_b[0].frame, frame);
  EXPECT_EQ(at_b[0].at, wire(frame));
  EXPECT_EQ(ids(drain(c)), std::vector<std::uint32_t>{0x201});
  EXPECT_TRUE(drain(a).empty()) << "not back to the sender";
  EXPECT_EQ(a.name(), "can0");
  EXPECT_TRUE(bus.idle());
}

TEST(VirtualBus, ANodeAnswersAfterItsLatencyAndTheAnswerTakesItsOwnBitTime) {
  VirtualBus bus({});
  CanBus& port = bus.open_port();
  RecordingNode monitor;
  SyncAnswerNode drive(5, 40us);
  bus.attach(monitor);
  bus.attach(drive);
  const CanFrame sync = make_frame(0x080, 0);
  ASSERT_EQ(port.send(sync), SendResult::kOk);
  settle(bus);
  const CanFrame tpdo = make_frame(0x185, 8, 5);
  ASSERT_EQ(monitor.frames.size(), 2u);
  EXPECT_EQ(monitor.frames[0].at, 51us);  // SYNC: 51 bits at 1 Mbit/s
  EXPECT_EQ(monitor.frames[1].frame, tpdo);
  EXPECT_EQ(monitor.frames[1].at, 51us + 40us + wire(tpdo));
  const auto at_port = drain(port);
  ASSERT_EQ(at_port.size(), 1u);
  EXPECT_EQ(at_port[0].at, monitor.frames[1].at);
  EXPECT_EQ(drive.max_depth, 1);
}

TEST(VirtualBus, FramesWaitingAtSeveralNodesGoOutLowestIdentifierFirstBackToBack) {
  VirtualBus bus({});
  CanBus& host = bus.open_port();
  SyncAnswerNode d3(3), d1(1), d2(2);  // attached in this order, all answer at once
  bus.attach(d3);
  bus.attach(d1);
  bus.attach(d2);
  ASSERT_EQ(host.send(make_frame(0x080, 0)), SendResult::kOk);
  settle(bus);
  const auto frames = drain(host);
  ASSERT_EQ(ids(frames), (std::vector<std::uint32_t>{0x181, 0x182, 0x183}));
  // No gaps: each starts when the previous has left the wire.
  nanoseconds end = 51us;
  for (const auto& r : frames) {
    end += wire(r.frame);
    EXPECT_EQ(r.at, end) << std::hex << r.frame.id;
  }
}

TEST(VirtualBus, AFrameOnTheWireIsNeverPreemptedByAHigherPriorityOne) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  const CanFrame heartbeat = make_frame(0x701, 1, 5);
  const CanFrame sync = make_frame(0x080, 0);
  ASSERT_EQ(a.send(heartbeat), SendResult::kOk);
  bus.advance_to(10us);  // the heartbeat is on the wire
  ASSERT_EQ(b.send(sync), SendResult::kOk);
  settle(bus);
  const auto at_a = drain(a);
  ASSERT_EQ(at_a.size(), 1u);
  EXPECT_EQ(at_a[0].at, wire(heartbeat) + wire(sync)) << "SYNC waited for the heartbeat";
  EXPECT_EQ(drain(b)[0].at, wire(heartbeat));
  // Queued together, the SYNC wins.
  ASSERT_EQ(a.send(heartbeat), SendResult::kOk);
  ASSERT_EQ(b.send(sync), SendResult::kOk);
  const nanoseconds t0 = bus.now();
  settle(bus);
  EXPECT_EQ(drain(a)[0].at, t0 + wire(sync));
  EXPECT_EQ(drain(b)[0].at, t0 + wire(sync) + wire(heartbeat));
}

TEST(VirtualBus, ANodesOwnQueueIsOrderedByIdentifierAndFifoAmongEqualOnes) {
  VirtualBus bus({});
  CanBus& port = bus.open_port();
  RecordingNode node;
  bus.attach(node);
  for (std::uint32_t id : {0x300u, 0x100u, 0x200u, 0x100u})
    ASSERT_EQ(port.send(make_frame(id, 1, static_cast<std::uint8_t>(id >> 4))), SendResult::kOk);
  ASSERT_EQ(port.send(make_frame(0x100, 1, 0x99)), SendResult::kOk);
  settle(bus);
  ASSERT_EQ(node.frames.size(), 5u);
  EXPECT_EQ(node.frames[0].frame.id, 0x100u);
  EXPECT_EQ(node.frames[1].frame.id, 0x100u);
  EXPECT_EQ(node.frames[2].frame.data[0], 0x99) << "FIFO among equal identifiers";
  EXPECT_EQ(node.frames[3].frame.id, 0x200u);
  EXPECT_EQ(node.frames[4].frame.id, 0x300u);
}

TEST(VirtualBus, KeepsOnlyFramesThatPassAPortsFilters) {
  VirtualBus bus({});
  CanBus& sender = bus.open_port();
  CanBus& filtered = bus.open_port();
  CanBus& open = bus.open_port();
  const CanFilter filters[] = {{0x180, 0x780}, {0x081, 0x7FF}};  // all TPDO1s, and EMCY of node 1
  filtered.set_filters(filters);
  for (std::uint32_t id : {0x080u, 0x081u, 0x082u, 0x181u, 0x1FFu, 0x281u}) {
    ASSERT_EQ(sender.send(make_frame(id, 1)), SendResult::kOk);
  }
  settle(bus);
  EXPECT_EQ(ids(drain(filtered)), (std::vector<std::uint32_t>{0x081, 0x181, 0x1FF}));
  EXPECT_EQ(drain(open).size(), 6u);
  filtered.set_filters({});
  ASSERT_EQ(sender.send(make_frame(0x700, 1)), SendResult::kOk);
  settle(bus);
  EXPECT_EQ(drain(filtered).size(), 1u);
}

TEST(VirtualBus, RunsALongChainOfAnswersWithoutNestingCalls) {
  VirtualBus::Options options;
  options.port_queue_capacity = 2048;
  VirtualBus bus(options);
  CanBus& port = bus.open_port();
  ChainNode even(0, 1500), odd(1, 1500);
  bus.attach(even);
  bus.attach(odd);
  ASSERT_EQ(port.send(make_frame(0, 0)), SendResult::kOk);
  settle(bus);
  EXPECT_EQ(odd.max_depth, 1);
  EXPECT_EQ(even.max_depth, 1);
  EXPECT_EQ(bus.total_frames(), 1501u);
  EXPECT_EQ(bus.lost_frames(), 0u);
  const auto frames = drain(port);
  ASSERT_EQ(frames.size(), 1500u);
  for (std::uint32_t i = 0; i < 1500; ++i)
    ASSERT_EQ(frames[i].frame.id, i + 1);
  // One after the other: 1501 frames of 0 bytes, each its own exact bit time.
  nanoseconds total{0};
  for (std::uint32_t i = 0; i <= 1500; ++i)
    total += wire(make_frame(i, 0));
  EXPECT_EQ(bus.now(), total);
}

TEST(VirtualBus, DropHookLosesTheFrameButItTakesItsTimeAndBits) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  bus.set_hook([](const CanFrame& f) {
    return HookDecision{f.id == 0x181 ? HookAction::kDrop : HookAction::kDeliver, {}};
  });
  const CanFrame dropped = make_frame(0x181, 8);
  const CanFrame kept = make_frame(0x182, 8);
  ASSERT_EQ(a.send(dropped), SendResult::kOk);
  ASSERT_EQ(a.send(kept), SendResult::kOk);
  settle(bus);
  const auto frames = drain(b);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].frame.id, 0x182u);
  EXPECT_EQ(frames[0].at, wire(dropped) + wire(kept)) << "the dropped frame was on the wire";
  EXPECT_EQ(bus.total_bits(),
            static_cast<std::uint64_t>(exact_frame_bits(dropped) + exact_frame_bits(kept)));
  EXPECT_TRUE(drain_events(b).empty());
}

TEST(VirtualBus, DelayHookHoldsAFrameBackBeforeItArbitrates) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  RecordingNode node;
  bus.attach(node);
  bus.set_hook([](const CanFrame& f) {
    if (f.id == 0x181) return HookDecision{HookAction::kDelay, 400us};
    if (f.id == 0x182) return HookDecision{HookAction::kDelay, 200us};
    return HookDecision{};
  });
  const CanFrame f1 = make_frame(0x181, 8), f2 = make_frame(0x182, 8), f3 = make_frame(0x183, 8);
  ASSERT_EQ(a.send(f1), SendResult::kOk);
  ASSERT_EQ(a.send(f2), SendResult::kOk);
  ASSERT_EQ(a.send(f3), SendResult::kOk);
  bus.advance_to(199us);
  EXPECT_EQ(ids(drain(b)), std::vector<std::uint32_t>{0x183}) << "undelayed, at once";
  bus.advance_to(200us + wire(f2));
  auto frames = drain(b);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].frame.id, 0x182u);
  EXPECT_EQ(frames[0].at, 200us + wire(f2));
  bus.advance_to(1200us);
  frames = drain(b);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].frame.id, 0x181u);
  EXPECT_EQ(frames[0].at, 400us + wire(f1)) << "held 400 us, then its bit time";
  EXPECT_EQ(bus.now(), 1200us);
  ASSERT_EQ(node.frames.size(), 3u);
  EXPECT_EQ(node.frames[1].frame.id, 0x182u);
}

TEST(VirtualBus, CorruptHookGivesEveryReceiverAProtocolErrorAfterTheFramesTime) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  RecordingNode node;
  bus.attach(node);
  bus.set_hook([](const CanFrame&) { return HookDecision{HookAction::kCorrupt, {}}; });
  const CanFrame f = make_frame(0x181, 8);
  ASSERT_EQ(a.send(f), SendResult::kOk);
  ASSERT_EQ(a.send(make_frame(0x182, 8)), SendResult::kOk);
  bus.advance_to(wire(f) - 1ns);
  EXPECT_TRUE(drain_events(b).empty());
  settle(bus);
  EXPECT_TRUE(drain(b).empty());
  EXPECT_TRUE(node.frames.empty());
  const auto events = drain_events(b);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, BusEventKind::kProtocolError);
  EXPECT_EQ(events[0].detail, 2u);  // merged: two corrupted frames
  EXPECT_TRUE(drain_events(a).empty());
}

TEST(VirtualBus, BusOffLosesQueuedFramesRefusesSendsAndReportsOffAndRestart) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  SyncAnswerNode drive(1);
  bus.attach(drive);
  ASSERT_EQ(a.send(make_frame(0x201, 4)), SendResult::kOk);  // queued, not yet on the wire
  bus.set_bus_off(true);
  EXPECT_EQ(bus.lost_frames(), 1u);
  EXPECT_EQ(a.send(make_frame(0x080, 0)), SendResult::kBusOff);
  bus.transmit_from_node(drive, make_frame(0x181, 8));
  settle(bus);
  EXPECT_TRUE(drain(b).empty());
  EXPECT_EQ(bus.lost_frames(), 2u);
  EXPECT_EQ(bus.total_frames(), 0u);
  bus.set_bus_off(false);
  ASSERT_EQ(a.send(make_frame(0x080, 0)), SendResult::kOk);
  settle(bus);
  EXPECT_EQ(drain(b).size(), 2u);  // SYNC and the drive's answer
  for (CanBus* port : {&a, &b}) {
    const auto events = drain_events(*port);
    ASSERT_EQ(events.size(), 2u);
    EXPECT_EQ(events[0].kind, BusEventKind::kBusOff);
    EXPECT_EQ(events[1].kind, BusEventKind::kBusRestarted);
  }
}

TEST(VirtualBus, FullQueuesRefuseOrLoseFramesAndSayWhich) {
  VirtualBus::Options options;
  options.port_queue_capacity = 4;
  options.tx_queue_capacity = 5;
  VirtualBus bus(options);
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  for (std::uint32_t i = 0; i < 5; ++i)
    ASSERT_EQ(a.send(make_frame(0x100 + i, 0)), SendResult::kOk);
  EXPECT_EQ(a.send(make_frame(0x200, 0)), SendResult::kTxQueueFull) << "transmit queue full";
  settle(bus);
  const auto frames = drain(b);
  ASSERT_EQ(frames.size(), 4u) << "receive queue of 4";
  EXPECT_EQ(frames[0].frame.id, 0x100u);
  EXPECT_EQ(frames[3].frame.id, 0x103u);
  const auto events = drain_events(b);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, BusEventKind::kRxOverflow);
  EXPECT_EQ(events[0].detail, 1u);
  ASSERT_EQ(a.send(make_frame(0x200, 0)), SendResult::kOk);
  settle(bus);
  EXPECT_EQ(drain(b).size(), 1u);
}

TEST(VirtualBus, AccountsTheExactBitsOfEveryFrameAndTheLoadOverAWindow) {
  VirtualBus bus({});
  CanBus& host = bus.open_port();
  CanBus& drives = bus.open_port();
  // One leg's cycle: SYNC, three 8-byte TPDOs, three 4-byte RPDOs.
  std::vector<CanFrame> frames = {make_frame(0x080, 0)};
  for (std::uint32_t n = 1; n <= 3; ++n)
    frames.push_back(make_frame(0x180 + n, 8, static_cast<std::uint8_t>(n)));
  for (std::uint32_t n = 1; n <= 3; ++n)
    frames.push_back(make_frame(0x200 + n, 4, static_cast<std::uint8_t>(16 * n)));
  std::uint64_t expected = 0;
  for (const CanFrame& f : frames) {
    ASSERT_EQ((f.id >= 0x180 && f.id < 0x200 ? drives : host).send(f), SendResult::kOk);
    expected += static_cast<std::uint64_t>(exact_frame_bits(f));
  }
  settle(bus);
  EXPECT_EQ(bus.total_bits(), expected);
  EXPECT_EQ(bus.total_frames(), 7u);
  EXPECT_LT(expected, 55u + 3 * 135 + 3 * 95) << "below the 55 + 10 n bound of each";
  EXPECT_EQ(bus.now(), std::chrono::microseconds(expected)) << "back to back, one bit per us";
  EXPECT_DOUBLE_EQ(bus.take_load(1ms), static_cast<double>(expected) / 1000.0);
  EXPECT_DOUBLE_EQ(bus.take_load(1ms), 0.0);  // the window restarts at every call
}

TEST(VirtualBus, TheMonitorSeesEveryDeliveredFrameAtItsEndOneFrameTimeApart) {
  VirtualBus bus({});
  CanBus& host = bus.open_port();
  SyncAnswerNode d1(1, 40us), d2(2, 40us), d3(3, 40us);
  bus.attach(d1);
  bus.attach(d2);
  bus.attach(d3);
  struct Seen {
    CanFrame frame;
    nanoseconds end;
    bool from_port;
  };
  std::vector<Seen> seen;
  seen.reserve(64);
  bus.set_monitor([&](const CanFrame& f, nanoseconds end, bool from_port) {
    seen.push_back({f, end, from_port});
  });
  ASSERT_EQ(host.send(make_frame(0x080, 0)), SendResult::kOk);
  settle(bus);
  for (std::uint32_t n = 1; n <= 3; ++n)
    ASSERT_EQ(host.send(make_frame(0x200 + n, 4)), SendResult::kOk);
  settle(bus);
  ASSERT_EQ(seen.size(), 7u);
  EXPECT_TRUE(seen[0].from_port);
  EXPECT_FALSE(seen[1].from_port);
  EXPECT_EQ(seen[1].end, 51us + 40us + wire(seen[1].frame));
  for (std::size_t i = 1; i < seen.size(); ++i)
    EXPECT_GE(seen[i].end - seen[i - 1].end, wire(seen[i].frame)) << i;
}

TEST(VirtualBus, NextEventTimeLetsACallerJumpFromEventToEvent) {
  VirtualBus bus({});
  CanBus& host = bus.open_port();
  SyncAnswerNode drive(1, 40us);
  bus.attach(drive);
  EXPECT_EQ(bus.next_event_time(), nanoseconds::max());
  bus.advance_to(1ms);
  ASSERT_EQ(host.send(make_frame(0x080, 0)), SendResult::kOk);
  EXPECT_EQ(bus.next_event_time(), 1ms) << "ready now";
  bus.advance_to(bus.next_event_time());
  EXPECT_EQ(bus.next_event_time(), 1ms + 51us) << "the SYNC ends";
  bus.advance_to(bus.next_event_time());
  EXPECT_EQ(bus.next_event_time(), 1ms + 51us + 40us) << "the answer becomes ready";
  bus.advance_to(bus.next_event_time());
  const CanFrame tpdo = make_frame(0x181, 8, 1);
  EXPECT_EQ(bus.next_event_time(), 1ms + 91us + wire(tpdo));
  bus.advance_to(bus.next_event_time());
  EXPECT_TRUE(bus.idle());
  EXPECT_EQ(drain(host).size(), 1u);
}

TEST(VirtualBus, WaitReadableAnswersAtOnceWithoutSleeping) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(b.wait_readable(10s));
  ASSERT_EQ(a.send(make_frame(0x123, 2)), SendResult::kOk);
  settle(bus);
  EXPECT_TRUE(b.wait_readable(10s));
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s) << "it slept its 10 s timeout";
}

TEST(VirtualBus, RefusesMalformedFramesAndBadOptions) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  EXPECT_EQ(a.send(make_frame(0x800, 0)), SendResult::kError);
  CanFrame long_frame = make_frame(0x100, 0);
  long_frame.dlc = 9;
  EXPECT_EQ(a.send(long_frame), SendResult::kError);
  settle(bus);
  EXPECT_EQ(bus.total_frames(), 0u);
  VirtualBus::Options options;
  options.port_queue_capacity = 0;
  EXPECT_THROW(VirtualBus{options}, std::invalid_argument);
  options = {};
  options.tx_queue_capacity = 0;
  EXPECT_THROW(VirtualBus{options}, std::invalid_argument);
  options = {};
  options.bitrate_bit_s = 0;
  EXPECT_THROW(VirtualBus{options}, std::invalid_argument);
}

TEST(VirtualBus, DetachedNodeNoLongerReceivesAndItsQueuedFramesAreGone) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  RecordingNode node;
  SyncAnswerNode drive(1, 100us);
  bus.attach(node);
  bus.attach(node);  // attaching twice is harmless
  bus.attach(drive);
  ASSERT_EQ(a.send(make_frame(0x080, 0)), SendResult::kOk);
  bus.advance_to(60us);  // the SYNC arrived, the answer waits
  bus.detach(drive);
  ASSERT_EQ(a.send(make_frame(0x101, 0)), SendResult::kOk);
  settle(bus);
  bus.detach(node);
  ASSERT_EQ(a.send(make_frame(0x102, 0)), SendResult::kOk);
  settle(bus);
  ASSERT_EQ(node.frames.size(), 2u);
  EXPECT_EQ(node.frames[0].frame.id, 0x080u);
  EXPECT_EQ(node.frames[1].frame.id, 0x101u);
}

TEST(VirtualBus, SteadyStateCyclesAllocateNothing) {
  VirtualBus bus({});
  CanBus& host = bus.open_port();
  CanBus& monitor = bus.open_port();
  const CanFilter filters[] = {{0x180, 0x780}};
  monitor.set_filters(filters);
  SyncAnswerNode d1(1, 40us), d2(2, 40us), d3(3, 40us);
  bus.attach(d1);
  bus.attach(d2);
  bus.attach(d3);
  std::uint64_t seen = 0;
  std::uint64_t monitored = 0;
  bus.set_hook([&seen](const CanFrame& f) {
    ++seen;
    if (f.id == 0x183 && seen % 3 == 0) return HookDecision{HookAction::kDelay, 100us};
    if (f.id == 0x182 && seen % 7 == 0) return HookDecision{HookAction::kCorrupt, {}};
    if (f.id == 0x181 && seen % 11 == 0) return HookDecision{HookAction::kDrop, {}};
    return HookDecision{};
  });
  bus.set_monitor([&monitored](const CanFrame&, nanoseconds, bool) { ++monitored; });
  nanoseconds t{0};
  auto cycle = [&] {
    if (host.send(make_frame(0x080, 0)) != SendResult::kOk) return false;
    bus.advance_to(t + 500us);
    for (std::uint32_t n = 1; n <= 3; ++n) {
      if (host.send(make_frame(0x200 + n, 4)) != SendResult::kOk) return false;
    }
    t += 1ms;
    bus.advance_to(t);
    CanFrame f;
    nanoseconds at;
    BusEvent e;
    while (host.receive_timed(f, at)) {
    }
    while (monitor.receive(f)) {
    }
    while (host.poll_event(e) || monitor.poll_event(e)) {
    }
    (void)bus.take_load(1ms);
    return bus.idle() && !host.wait_readable(1ms);
  };
  for (int i = 0; i < 100; ++i)
    ASSERT_TRUE(cycle());
  test::AllocationCounter counter;
  bool ok = true;
  for (int i = 0; i < 10'000; ++i)
    ok = cycle() && ok;
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(ok);
  EXPECT_EQ(bus.lost_frames(), 0u);
  EXPECT_GT(monitored, 60'000u);
}

}  // namespace
}  // namespace krhr::can
