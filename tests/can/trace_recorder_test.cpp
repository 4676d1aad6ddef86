#include "control/can/trace_recorder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "control/can/can_trace.hpp"
#include "tests/support/alloc_counter.hpp"

namespace krhr::can {
namespace {

using namespace std::chrono_literals;

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::path(::testing::TempDir()) / ("krhr_" + name + ".log");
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
    f.data[i] = static_cast<std::uint8_t>(id + i);
  return f;
}

TEST(TraceRecorder, WritesOneCandumpLinePerFrameNamingItsBus) {
  const auto path = temp_file("recorder_lines");
  {
    TraceRecorder recorder(path, {"can0", "can1"});
    EXPECT_EQ(recorder.add_bus("can2"), 2u);
    EXPECT_EQ(recorder.add_bus("can1"), 1u);
    for (std::uint32_t i = 0; i < 300; ++i) {
      ASSERT_TRUE(recorder.record(i % 3, i % 2 == 0 ? TraceDirection::kTx : TraceDirection::kRx,
                                  frame_of(0x100 + i, static_cast<std::uint8_t>(i % 9)),
                                  1'700'000'000s + std::chrono::microseconds(i)));
    }
    recorder.flush();
    EXPECT_EQ(recorder.written(), 300u);
    EXPECT_EQ(recorder.recorded(TraceDirection::kTx), 150u);
    EXPECT_EQ(recorder.recorded(TraceDirection::kRx), 150u);
    EXPECT_EQ(recorder.dropped(), 0u);
    EXPECT_EQ(read_lines(path).size(), 300u);  // flushed: readable while still open
  }
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 300u);
  const char* names[] = {"can0", "can1", "can2"};
  for (std::uint32_t i = 0; i < 300; ++i) {
    const auto r = parse_candump_line(lines[i]);
    EXPECT_EQ(r.interface_name, names[i % 3]);
    EXPECT_EQ(r.frame, frame_of(0x100 + i, static_cast<std::uint8_t>(i % 9)));
    EXPECT_EQ(r.time, 1'700'000'000s + std::chrono::microseconds(i));
  }
  EXPECT_EQ(lines[1], "(1700000000.000001) can1 101#01");
}

TEST(TraceRecorder, CountsFramesThatFindTheRingFullAndWritesOnlyTheRest) {
  const auto path = temp_file("recorder_overflow");
  TraceRecorder::Options options;
  options.capacity = 4;
  options.writer_period = 1h;  // the writer sleeps until flush(): the ring fills
  TraceRecorder recorder(path, {"can0"}, options);
  int accepted = 0;
  for (std::uint32_t i = 0; i < 10; ++i) {
    accepted += recorder.record(0, TraceDirection::kRx, frame_of(i, 1), 1s) ? 1 : 0;
  }
  EXPECT_EQ(accepted, 4);
  EXPECT_EQ(recorder.dropped(), 6u);
  recorder.flush();
  EXPECT_EQ(recorder.written(), 4u);
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 4u);
  for (const auto& line : lines)
    EXPECT_NO_THROW((void)parse_candump_line(line)) << line;
  EXPECT_TRUE(recorder.record(0, TraceDirection::kRx, frame_of(0x7FF, 0), 2s));  // room again
}

TEST(TraceRecorder, RefusesUnknownBusesAndMalformedFrames) {
  TraceRecorder recorder(temp_file("recorder_refuses"), {"can0"});
  EXPECT_FALSE(recorder.record(1, TraceDirection::kTx, frame_of(0x181, 8), 1s));
  EXPECT_FALSE(recorder.record(0, TraceDirection::kTx, frame_of(0x800, 0), 1s));
  EXPECT_EQ(recorder.dropped(), 2u);
  EXPECT_THROW(recorder.add_bus("can 0"), std::invalid_argument);
  EXPECT_THROW(recorder.add_bus(""), std::invalid_argument);
}

TEST(TraceRecorder, ThrowsNamingAFileItCannotCreate) {
  const auto path = std::filesystem::path(::testing::TempDir()) / "no_such_dir" / "trace.log";
  try {
    TraceRecorder recorder(path, {"can0"});
    FAIL() << "created a file in a missing directory";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

TEST(TraceRecorder, RecordingAllocatesNothing) {
  TraceRecorder recorder(temp_file("recorder_alloc"), {"can0", "can1"});
  const CanFrame f = frame_of(0x181, 8);
  test::AllocationCounter counter;
  int accepted = 0;
  for (int i = 0; i < 20'000; ++i) {
    accepted +=
        recorder.record(static_cast<std::size_t>(i % 2), TraceDirection::kTx, f, 1s) ? 1 : 0;
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(static_cast<std::uint64_t>(accepted) + recorder.dropped(), 20'000u);
}

}  // namespace
}  // namespace krhr::can
