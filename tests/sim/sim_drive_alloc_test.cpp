// The simulated drive allocates nothing per frame or per time step after set-up.
#include <gtest/gtest.h>

#include <chrono>

#include "tests/sim/drive_test_bench.hpp"
#include "tests/support/alloc_counter.hpp"

namespace krhr::sim::test {
namespace {

using namespace std::chrono_literals;

TEST(SimDriveAllocation, RunsCyclesSdoHeartbeatsAndFaultsWithoutAllocating) {
  can::VirtualBus bus({});
  can::CanBus& host = bus.open_port();
  SimDriveConfig config;  // with velocity noise
  SimDrive drive(config);
  drive.connect(bus);
  // The bus has timing: every request waits for its answer, as a host would.
  const auto send = [&](const can::CanFrame& f) {
    EXPECT_EQ(host.send(f), can::SendResult::kOk);
    while (!bus.idle())
      bus.advance_to(bus.next_event_time());
  };
  const auto sdo = [&](std::vector<std::uint8_t> bytes) { send(frame(0x601, std::move(bytes))); };
  sdo({0x2B, 0x17, 0x10, 0x00, 10, 0, 0, 0});      // heartbeat 10 ms
  sdo({0x23, 0x16, 0x10, 0x01, 100, 0, 0x7F, 0});  // watch host 0x7F, 100 ms
  sdo({0x2F, 0x60, 0x60, 0x00, 10, 0, 0, 0});      // cst
  sdo({0x2B, 0x40, 0x60, 0x00, 0x06, 0, 0, 0});
  sdo({0x2B, 0x40, 0x60, 0x00, 0x0F, 0, 0, 0});
  send(frame(0x000, {0x01, 0x01}));
  const can::CanFrame sync = frame(0x080, {});
  const can::CanFrame host_heartbeat = frame(0x77F, {0x05});
  const can::CanFrame read_position = frame(0x601, {0x40, 0x64, 0x60, 0x00, 0, 0, 0, 0});
  const can::CanFrame read_name = frame(0x601, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0});
  const can::CanFrame segment0 = frame(0x601, {0x60, 0, 0, 0, 0, 0, 0, 0});
  const can::CanFrame fault_reset = frame(0x601, {0x2B, 0x40, 0x60, 0x00, 0x80, 0, 0, 0});
  const can::CanFrame shutdown = frame(0x601, {0x2B, 0x40, 0x60, 0x00, 0x06, 0, 0, 0});
  const can::CanFrame enable = frame(0x601, {0x2B, 0x40, 0x60, 0x00, 0x0F, 0, 0, 0});
  can::CanFrame command = frame(0x201, {0x0F, 0x00, 0, 0});
  can::CanFrame received;
  std::uint64_t frames = 0;
  const auto drain = [&] {
    while (host.receive(received))
      ++frames;
  };
  drain();

  krhr::test::AllocationCounter counter;
  for (int cycle = 0; cycle < 5000; ++cycle) {
    send(sync);
    drive.set_motor_state(1e-3 * cycle, 1.0);
    command.data[2] = static_cast<std::uint8_t>(cycle);
    send(command);
    if (cycle % 10 == 0) send(host_heartbeat);
    if (cycle % 50 == 0) {
      send(read_position);
      send(read_name);
      send(segment0);
    }
    if (cycle % 1000 == 500) drive.set_fault(InjectedFault::kOvercurrent, true);
    if (cycle % 1000 == 600) {
      drive.set_fault(InjectedFault::kOvercurrent, false);
      send(fault_reset);
      send(shutdown);
      send(enable);
    }
    bus.advance_time(1ms);
    drive.advance_time(1ms);
    drain();
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_GT(frames, 10500u) << "TPDO1 and TPDO2 at every SYNC, heartbeats, SDO answers";
}

}  // namespace
}  // namespace krhr::sim::test
