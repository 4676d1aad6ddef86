#include "control/can/tracing_bus.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "control/can/can_trace.hpp"
#include "control/can/virtual_bus.hpp"
#include "tests/support/alloc_counter.hpp"

namespace krhr::can {
namespace {

using namespace std::chrono_literals;

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::path(::testing::TempDir()) / ("krhr_" + name);
}

std::vector<std::string> read_lines(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

CanFrame frame_of(std::uint32_t id, std::uint8_t dlc) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < dlc; ++i)
    f.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  return f;
}

// A drive that answers SYNC with an 8-byte TPDO.
class Drive : public VirtualNode {
 public:
  explicit Drive(std::uint32_t node_id) : node_id_(node_id) {}
  void on_frame(VirtualBus& bus, const CanFrame& frame) noexcept override {
    if (frame.id == 0x080) bus.transmit_from_node(*this, frame_of(0x180 + node_id_, 8));
  }

 private:
  std::uint32_t node_id_;
};

// Deterministic clock: every reading is 100 us after the previous one.
TraceClock stepping_clock(std::chrono::nanoseconds& t) {
  return [&t] { return t += 100us; };
}

// Two buses of one leg each (SYNC, 3 TPDOs in, 3 RPDOs out per cycle) traced into one file.
struct TwoBusRig {
  explicit TwoBusRig(const std::filesystem::path& path)
      : bus0({.name = "can0"}), bus1({.name = "can1"}), recorder(path) {
    bus0.attach(d1);
    bus0.attach(d2);
    bus1.attach(d3);
  }
  // The buses have timing: the drives' answers come once the SYNC and they were on the wire.
  static void settle(VirtualBus& bus) {
    while (!bus.idle())
      bus.advance_to(bus.next_event_time());
  }
  bool cycle(TracingBus& a, TracingBus& b) {
    bool ok = true;
    for (TracingBus* host : {&a, &b}) {
      ok = host->send(frame_of(0x080, 0)) == SendResult::kOk && ok;
      settle(host == &a ? bus0 : bus1);
      CanFrame f;
      while (host->receive(f))
        ok = host->send(frame_of(0x200 + (f.id & 0x7F), 4)) == SendResult::kOk && ok;
    }
    return ok;
  }
  VirtualBus bus0;
  VirtualBus bus1;
  Drive d1{1}, d2{2}, d3{3};
  TraceRecorder recorder;
  std::chrono::nanoseconds t = 1'700'000'000s;
};

TEST(TracingBus, RecordsEverySentAndReceivedFrameOfAVirtualBus) {
  const auto path = temp_file("tracing_two_buses.log");
  TwoBusRig rig(path);
  TracingBus host0(rig.bus0.open_port(), rig.recorder, {}, stepping_clock(rig.t));
  TracingBus host1(rig.bus1.open_port(), rig.recorder, {}, stepping_clock(rig.t));
  EXPECT_EQ(host0.name(), "can0");
  ASSERT_TRUE(rig.cycle(host0, host1));
  rig.recorder.flush();

  // can0: SYNC, TPDO 181 in, RPDO 201 out, TPDO 182 in, RPDO 202 out; then can1 likewise.
  const std::vector<std::string> expected = {
      "(1700000000.000100) can0 080#",
      "(1700000000.000200) can0 181#A0A1A2A3A4A5A6A7",
      "(1700000000.000300) can0 201#A0A1A2A3",
      "(1700000000.000400) can0 182#A0A1A2A3A4A5A6A7",
      "(1700000000.000500) can0 202#A0A1A2A3",
      "(1700000000.000600) can1 080#",
      "(1700000000.000700) can1 183#A0A1A2A3A4A5A6A7",
      "(1700000000.000800) can1 203#A0A1A2A3",
  };
  const auto lines = read_lines(path);
  EXPECT_EQ(lines, expected);
  for (const auto& line : lines) {
    const auto r = parse_candump_line(line);
    EXPECT_TRUE(r.interface_name == "can0" || r.interface_name == "can1");
  }
  EXPECT_EQ(rig.recorder.recorded(TraceDirection::kTx), 5u);
  EXPECT_EQ(rig.recorder.recorded(TraceDirection::kRx), 3u);
}

TEST(TracingBus, DoesNotRecordRefusedSendsAndPassesEventsThrough) {
  const auto path = temp_file("tracing_bus_off.log");
  VirtualBus bus({.name = "can0"});
  TraceRecorder recorder(path);
  std::chrono::nanoseconds t = 0s;
  TracingBus host(bus.open_port(), recorder, "leg1", stepping_clock(t));
  bus.set_bus_off(true);
  EXPECT_EQ(host.send(frame_of(0x080, 0)), SendResult::kBusOff);
  BusEvent e;
  ASSERT_TRUE(host.poll_event(e));
  EXPECT_EQ(e.kind, BusEventKind::kBusOff);
  bus.set_bus_off(false);
  EXPECT_EQ(host.send(frame_of(0x080, 0)), SendResult::kOk);
  recorder.flush();
  EXPECT_EQ(read_lines(path), std::vector<std::string>{"(0000000000.000100) leg1 080#"});
}

TEST(TracingBus, DefaultClockIsTheWallClock) {
  const auto path = temp_file("tracing_wall.log");
  VirtualBus bus({});
  TraceRecorder recorder(path);
  TracingBus host(bus.open_port(), recorder);
  const auto before = wall_clock_now();
  ASSERT_EQ(host.send(frame_of(0x080, 0)), SendResult::kOk);
  const auto after = wall_clock_now();
  recorder.flush();
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 1u);
  const auto time = parse_candump_line(lines[0]).time;
  EXPECT_GE(time, std::chrono::floor<std::chrono::microseconds>(before));
  EXPECT_LE(time, after);
}

TEST(TracingBus, TracedCyclesAllocateNothing) {
  TwoBusRig rig(temp_file("tracing_alloc.log"));
  TracingBus host0(rig.bus0.open_port(), rig.recorder, {}, stepping_clock(rig.t));
  TracingBus host1(rig.bus1.open_port(), rig.recorder);  // the wall clock too
  for (int i = 0; i < 10; ++i)
    ASSERT_TRUE(rig.cycle(host0, host1));
  test::AllocationCounter counter;
  bool ok = true;
  for (int i = 0; i < 2000; ++i)
    ok = rig.cycle(host0, host1) && ok;
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(ok);
}

TEST(TracingBus, TraceFileIsAcceptedByCanUtilsLog2asc) {
  const char* log2asc = "/usr/bin/log2asc";
  if (!std::filesystem::exists(log2asc)) GTEST_SKIP() << "can-utils log2asc not installed";
  const auto path = temp_file("tracing_log2asc.log");
  const auto asc = temp_file("tracing_log2asc.asc");
  {
    TwoBusRig rig(path);
    TracingBus host0(rig.bus0.open_port(), rig.recorder, {}, stepping_clock(rig.t));
    TracingBus host1(rig.bus1.open_port(), rig.recorder, {}, stepping_clock(rig.t));
    for (int i = 0; i < 5; ++i)
      ASSERT_TRUE(rig.cycle(host0, host1));
  }
  const std::string command =
      std::string(log2asc) + " -I '" + path.string() + "' -O '" + asc.string() + "' can0 can1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  // log2asc silently skips lines it cannot read: every frame must appear, on its channel.
  std::vector<std::string> frames;
  for (const auto& line : read_lines(asc)) {
    if (line.find(" Rx ") != std::string::npos) frames.push_back(line);
  }
  ASSERT_EQ(frames.size(), 40u);
  std::istringstream first(frames[1]);
  std::string time, channel, id, dir, kind, dlc;
  first >> time >> channel >> id >> dir >> kind >> dlc;
  EXPECT_EQ(time, "0.000100");
  EXPECT_EQ(channel, "1");
  EXPECT_EQ(id, "181");
  EXPECT_EQ(dlc, "8");
  std::istringstream sixth(frames[6]);
  sixth >> time >> channel >> id;
  EXPECT_EQ(channel, "2");
  EXPECT_EQ(id, "183");
}

}  // namespace
}  // namespace krhr::can
