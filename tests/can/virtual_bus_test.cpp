#include "control/can/virtual_bus.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "tests/support/alloc_counter.hpp"

namespace krhr::can {
namespace {

using namespace std::chrono_literals;

CanFrame make_frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t first = 0) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < dlc; ++i)
    f.data[i] = static_cast<std::uint8_t>(first + i);
  return f;
}

std::vector<CanFrame> drain(CanBus& port) {
  std::vector<CanFrame> frames;
  CanFrame f;
  while (port.receive(f))
    frames.push_back(f);
  return frames;
}

std::vector<BusEvent> drain_events(CanBus& port) {
  std::vector<BusEvent> events;
  BusEvent e;
  while (port.poll_event(e))
    events.push_back(e);
  return events;
}

class RecordingNode : public VirtualNode {
 public:
  RecordingNode() { frames.reserve(4096); }
  void on_frame(VirtualBus& /*bus*/, const CanFrame& frame) noexcept override {
    frames.push_back(frame);
  }
  std::vector<CanFrame> frames;
};

// Answers a SYNC (0x080) with its TPDO 0x180 + node_id, like a CANopen drive.
class SyncAnswerNode : public VirtualNode {
 public:
  explicit SyncAnswerNode(std::uint8_t node_id) : node_id_(node_id) {}
  void on_frame(VirtualBus& bus, const CanFrame& frame) noexcept override {
    ++depth_;
    max_depth = std::max(max_depth, depth_);
    if (frame.id == 0x080)
      bus.transmit_from_node(*this, make_frame(0x180u + node_id_, 8, node_id_));
    --depth_;
  }
  int max_depth = 0;

 private:
  std::uint8_t node_id_;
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

TEST(VirtualBus, DeliversAFrameToEveryOtherPortButNotBackToTheSender) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  CanBus& c = bus.open_port();
  const CanFrame frame = make_frame(0x201, 4, 0x10);
  ASSERT_EQ(a.send(frame), SendResult::kOk);
  EXPECT_TRUE(drain(a).empty());
  EXPECT_EQ(drain(b), std::vector<CanFrame>{frame});
  EXPECT_EQ(drain(c), std::vector<CanFrame>{frame});
  EXPECT_EQ(a.name(), "can0");
}

TEST(VirtualBus, CarriesFramesBetweenHostPortsAndNodesBothWays) {
  VirtualBus bus({});
  CanBus& port = bus.open_port();
  RecordingNode node;
  SyncAnswerNode drive(5);
  bus.attach(node);
  bus.attach(drive);
  ASSERT_EQ(port.send(make_frame(0x080, 0)), SendResult::kOk);
  // The recording node sees the SYNC and the drive's answer, the port only the answer.
  ASSERT_EQ(node.frames.size(), 2u);
  EXPECT_EQ(node.frames[0].id, 0x080u);
  EXPECT_EQ(node.frames[1], make_frame(0x185, 8, 5));
  EXPECT_EQ(drain(port), std::vector<CanFrame>{make_frame(0x185, 8, 5)});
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
  std::vector<std::uint32_t> ids;
  for (const auto& f : drain(filtered))
    ids.push_back(f.id);
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x081, 0x181, 0x1FF}));
  EXPECT_EQ(drain(open).size(), 6u);
  filtered.set_filters({});
  ASSERT_EQ(sender.send(make_frame(0x700, 1)), SendResult::kOk);
  EXPECT_EQ(drain(filtered).size(), 1u);
}

TEST(VirtualBus, QueuesNodeAnswersBehindTheFrameBeingDeliveredInFifoOrder) {
  VirtualBus bus({});
  CanBus& port = bus.open_port();
  SyncAnswerNode d1(1), d2(2), d3(3);
  RecordingNode recorder;
  bus.attach(d1);
  bus.attach(d2);
  bus.attach(d3);
  bus.attach(recorder);
  ASSERT_EQ(port.send(make_frame(0x080, 0)), SendResult::kOk);
  std::vector<std::uint32_t> ids;
  for (const auto& f : drain(port))
    ids.push_back(f.id);
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x181, 0x182, 0x183}));
  ids.clear();
  for (const auto& f : recorder.frames)
    ids.push_back(f.id);
  // The SYNC reaches every node before any answer does.
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x080, 0x181, 0x182, 0x183}));
  EXPECT_EQ(d1.max_depth, 1);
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
  EXPECT_EQ(odd.max_depth, 1);
  EXPECT_EQ(even.max_depth, 1);
  EXPECT_EQ(bus.total_frames(), 1501u);
  EXPECT_EQ(bus.lost_frames(), 0u);
  const auto frames = drain(port);
  ASSERT_EQ(frames.size(), 1500u);
  for (std::uint32_t i = 0; i < 1500; ++i)
    ASSERT_EQ(frames[i].id, i + 1);
}

TEST(VirtualBus, DropHookLosesTheFrameButCountsItsBits) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  bus.set_hook([](const CanFrame& f) {
    return HookDecision{f.id == 0x181 ? HookAction::kDrop : HookAction::kDeliver, {}};
  });
  ASSERT_EQ(a.send(make_frame(0x181, 8)), SendResult::kOk);
  ASSERT_EQ(a.send(make_frame(0x182, 8)), SendResult::kOk);
  const auto frames = drain(b);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].id, 0x182u);
  EXPECT_EQ(bus.total_bits(), 2u * 135u);
  EXPECT_TRUE(drain_events(b).empty());
}

TEST(VirtualBus, DelayHookDeliversWhenBusTimePassesTheDueTime) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  RecordingNode node;
  bus.attach(node);
  bus.set_hook([](const CanFrame& f) {
    if (f.id == 0x181) return HookDecision{HookAction::kDelay, 300us};
    if (f.id == 0x182) return HookDecision{HookAction::kDelay, 200us};
    return HookDecision{};
  });
  ASSERT_EQ(a.send(make_frame(0x181, 8)), SendResult::kOk);
  ASSERT_EQ(a.send(make_frame(0x182, 8)), SendResult::kOk);
  ASSERT_EQ(a.send(make_frame(0x183, 8)), SendResult::kOk);
  EXPECT_EQ(drain(b).size(), 1u);  // 0x183, undelayed
  EXPECT_EQ(bus.total_bits(), 135u);
  bus.advance_time(199us);
  EXPECT_TRUE(drain(b).empty());
  bus.advance_time(1us);
  auto frames = drain(b);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].id, 0x182u);
  bus.advance_time(1ms);
  frames = drain(b);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].id, 0x181u);
  EXPECT_EQ(bus.now(), 1200us);
  EXPECT_EQ(bus.total_bits(), 3u * 135u);
  ASSERT_EQ(node.frames.size(), 3u);
  EXPECT_EQ(node.frames[1].id, 0x182u);
}

TEST(VirtualBus, CorruptHookGivesEveryReceiverAProtocolErrorInsteadOfTheFrame) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  RecordingNode node;
  bus.attach(node);
  bus.set_hook([](const CanFrame&) { return HookDecision{HookAction::kCorrupt, {}}; });
  ASSERT_EQ(a.send(make_frame(0x181, 8)), SendResult::kOk);
  ASSERT_EQ(a.send(make_frame(0x182, 8)), SendResult::kOk);
  EXPECT_TRUE(drain(b).empty());
  EXPECT_TRUE(node.frames.empty());
  const auto events = drain_events(b);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, BusEventKind::kProtocolError);
  EXPECT_EQ(events[0].detail, 2u);  // merged: two corrupted frames
  EXPECT_TRUE(drain_events(a).empty());
}

TEST(VirtualBus, BusOffRefusesSendsAndReportsOffAndRestart) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  SyncAnswerNode drive(1);
  bus.attach(drive);
  bus.set_bus_off(true);
  EXPECT_EQ(a.send(make_frame(0x080, 0)), SendResult::kBusOff);
  bus.transmit_from_node(drive, make_frame(0x181, 8));
  EXPECT_TRUE(drain(b).empty());
  EXPECT_EQ(bus.lost_frames(), 1u);
  EXPECT_EQ(bus.total_frames(), 0u);
  bus.set_bus_off(false);
  ASSERT_EQ(a.send(make_frame(0x080, 0)), SendResult::kOk);
  EXPECT_EQ(drain(b).size(), 2u);  // SYNC and the drive's answer
  for (CanBus* port : {&a, &b}) {
    const auto events = drain_events(*port);
    ASSERT_EQ(events.size(), 2u);
    EXPECT_EQ(events[0].kind, BusEventKind::kBusOff);
    EXPECT_EQ(events[1].kind, BusEventKind::kBusRestarted);
  }
}

TEST(VirtualBus, FullPortQueueLosesNewFramesAndReportsRxOverflow) {
  VirtualBus::Options options;
  options.port_queue_capacity = 4;
  VirtualBus bus(options);
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  for (std::uint32_t i = 0; i < 7; ++i)
    ASSERT_EQ(a.send(make_frame(0x100 + i, 0)), SendResult::kOk);
  const auto frames = drain(b);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(frames[0].id, 0x100u);
  EXPECT_EQ(frames[3].id, 0x103u);
  const auto events = drain_events(b);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, BusEventKind::kRxOverflow);
  EXPECT_EQ(events[0].detail, 3u);
  ASSERT_EQ(a.send(make_frame(0x200, 0)), SendResult::kOk);
  EXPECT_EQ(drain(b).size(), 1u);
}

TEST(VirtualBus, AccountsWorstCaseBitsOfTheNineDriveCycle) {
  VirtualBus bus({});
  CanBus& host = bus.open_port();
  CanBus& drives = bus.open_port();
  // One cycle on a single bus: SYNC (0 bytes), nine 8-byte TPDOs, nine 4-byte RPDOs.
  ASSERT_EQ(host.send(make_frame(0x080, 0)), SendResult::kOk);
  for (std::uint32_t n = 1; n <= 9; ++n)
    ASSERT_EQ(drives.send(make_frame(0x180 + n, 8)), SendResult::kOk);
  for (std::uint32_t n = 1; n <= 9; ++n)
    ASSERT_EQ(host.send(make_frame(0x200 + n, 4)), SendResult::kOk);
  // 55 + 9 x (55 + 80) + 9 x (55 + 40) = 55 + 1215 + 855 = 2125 bits.
  EXPECT_EQ(bus.total_bits(), 2125u);
  EXPECT_EQ(bus.total_frames(), 19u);
  EXPECT_DOUBLE_EQ(bus.take_load(1ms), 2.125);  // more than one 1 ms cycle at 1 Mbit/s
  EXPECT_DOUBLE_EQ(bus.take_load(1ms), 0.0);    // the window restarts at every call
  // One leg per bus: 55 + 3 x 135 + 3 x 95 = 745 bits, 74.5 % of 1 ms.
  ASSERT_EQ(host.send(make_frame(0x080, 0)), SendResult::kOk);
  for (std::uint32_t n = 1; n <= 3; ++n)
    ASSERT_EQ(drives.send(make_frame(0x180 + n, 8)), SendResult::kOk);
  for (std::uint32_t n = 1; n <= 3; ++n)
    ASSERT_EQ(host.send(make_frame(0x200 + n, 4)), SendResult::kOk);
  EXPECT_DOUBLE_EQ(bus.take_load(1ms), 0.745);
  EXPECT_EQ(bus.total_bits(), 2125u + 745u);
}

TEST(VirtualBus, WaitReadableAnswersAtOnceWithoutSleeping) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  CanBus& b = bus.open_port();
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(b.wait_readable(10s));
  ASSERT_EQ(a.send(make_frame(0x123, 2)), SendResult::kOk);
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
  EXPECT_EQ(bus.total_frames(), 0u);
  VirtualBus::Options options;
  options.port_queue_capacity = 0;
  EXPECT_THROW(VirtualBus{options}, std::invalid_argument);
}

TEST(VirtualBus, DetachedNodeNoLongerReceives) {
  VirtualBus bus({});
  CanBus& a = bus.open_port();
  RecordingNode node;
  bus.attach(node);
  bus.attach(node);  // attaching twice is harmless
  ASSERT_EQ(a.send(make_frame(0x100, 0)), SendResult::kOk);
  bus.detach(node);
  ASSERT_EQ(a.send(make_frame(0x101, 0)), SendResult::kOk);
  ASSERT_EQ(node.frames.size(), 1u);
  EXPECT_EQ(node.frames[0].id, 0x100u);
}

TEST(VirtualBus, SteadyStateCyclesAllocateNothing) {
  VirtualBus bus({});
  CanBus& host = bus.open_port();
  CanBus& monitor = bus.open_port();
  const CanFilter filters[] = {{0x180, 0x780}};
  monitor.set_filters(filters);
  SyncAnswerNode d1(1), d2(2), d3(3);
  bus.attach(d1);
  bus.attach(d2);
  bus.attach(d3);
  std::uint64_t seen = 0;
  bus.set_hook([&seen](const CanFrame& f) {
    ++seen;
    if (f.id == 0x183 && seen % 3 == 0) return HookDecision{HookAction::kDelay, 100us};
    if (f.id == 0x182 && seen % 7 == 0) return HookDecision{HookAction::kCorrupt, {}};
    if (f.id == 0x181 && seen % 11 == 0) return HookDecision{HookAction::kDrop, {}};
    return HookDecision{};
  });
  auto cycle = [&] {
    if (host.send(make_frame(0x080, 0)) != SendResult::kOk) return false;
    for (std::uint32_t n = 1; n <= 3; ++n) {
      if (host.send(make_frame(0x200 + n, 4)) != SendResult::kOk) return false;
    }
    bus.advance_time(1ms);
    CanFrame f;
    BusEvent e;
    while (host.receive(f)) {
    }
    while (monitor.receive(f)) {
    }
    while (host.poll_event(e) || monitor.poll_event(e)) {
    }
    (void)bus.take_load(1ms);
    return host.wait_readable(1ms) == false;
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
}

}  // namespace
}  // namespace krhr::can
