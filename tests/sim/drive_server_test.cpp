// sim-drives' server (control/sim/drive_server) over real UDP tunnels in wall-clock time: an
// outside host talks to the simulated drives exactly as over CAN. Behaviour is asserted with
// generous waits (the machine may stall); nothing is timed.
#include "control/sim/drive_server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "control/can/udp_can_bus.hpp"
#include "control/canopen/bring_up.hpp"
#include "control/canopen/clock.hpp"
#include "control/kinematics/geometry.hpp"
#include "tests/can/udp_test_support.hpp"

namespace krhr::sim {
namespace {

using namespace std::chrono_literals;

class DriveServerTest : public ::testing::Test {
 protected:
  DriveServerTest() : robot(kin::default_geometry(), RobotDynamicsParams{}, drives) {
    for (std::size_t b = 0; b < 3; ++b) {
      const std::uint16_t host_port = can::test::free_udp_port();
      const std::uint16_t server_port = can::test::free_udp_port();
      const std::string name = drives.buses[b].name;
      host.push_back(std::make_unique<can::UdpCanBus>(
          name, can::UdpEndpoint{"127.0.0.1", server_port, host_port}));
      outside.push_back(std::make_unique<can::UdpCanBus>(
          name, can::UdpEndpoint{"127.0.0.1", host_port, server_port}));
      host_ptrs.push_back(host.back().get());
      outside_ptrs.push_back(outside.back().get());
      options.wait_fds.push_back(outside.back()->fd());
    }
    server = std::make_unique<DriveServer>(robot, outside_ptrs, options);
    thread = std::thread([this] { server->run(stop, std::nullopt); });
  }
  ~DriveServerTest() override {
    stop = true;
    if (thread.joinable()) thread.join();
  }

  config::DrivesConfig drives;
  SimulatedRobot robot;
  std::vector<std::unique_ptr<can::UdpCanBus>> host;
  std::vector<std::unique_ptr<can::UdpCanBus>> outside;
  std::vector<can::CanBus*> host_ptrs;
  std::vector<can::CanBus*> outside_ptrs;
  DriveServer::Options options;
  std::unique_ptr<DriveServer> server;
  std::atomic<bool> stop{false};
  std::thread thread;
};

TEST_F(DriveServerTest, AnOutsideHostBringsTheDrivesUpAndSyncMovesTheMechanics) {
  config::DrivesConfig host_config = drives;
  host_config.sdo_timeout_ms = 2000;  // the machine may stall
  host_config.boot_timeout_ms = 20000;
  canopen::SteadyClock clock;
  const canopen::BringUpReport report = canopen::bring_up(host_ptrs, host_config, clock);
  EXPECT_TRUE(report.ok());

  // 50 SYNCs on every bus: each drive answers with TPDO1, the mechanics advance 50 periods.
  std::vector<int> tpdo1(9, 0);
  for (int k = 0; k < 50; ++k) {
    can::CanFrame sync;
    sync.id = 0x080;
    for (can::CanBus* b : host_ptrs)
      ASSERT_EQ(b->send(sync), can::SendResult::kOk);
    std::this_thread::sleep_for(1ms);
  }
  const auto until = std::chrono::steady_clock::now() + 30s;
  auto total = [&] {
    int n = 0;
    for (int v : tpdo1)
      n += v;
    return n;
  };
  while (total() < 9 * 50 && std::chrono::steady_clock::now() < until) {
    for (std::size_t b = 0; b < 3; ++b) {
      can::CanFrame f;
      while (host_ptrs[b]->receive(f)) {
        if ((f.id & 0x780) == 0x180 && f.dlc == 8) ++tpdo1[b * 3 + (f.id & 0x7F) - 1];
      }
    }
    (void)host_ptrs[0]->wait_readable(10ms);
  }
  for (int j = 0; j < 9; ++j)
    EXPECT_EQ(tpdo1[static_cast<std::size_t>(j)], 50) << "drive " << j;
  stop = true;
  thread.join();
  EXPECT_EQ(server->stats().mechanics_steps, 50u) << "one control period per SYNC";
  EXPECT_EQ(server->bridge(1).counters().send_failures, 0u);
  for (std::size_t j = 0; j < 9; ++j) {
    EXPECT_EQ(robot.drive(j).nmt_state(), NmtState::kOperational);
    EXPECT_EQ(robot.drive(j).cia402_state(), Cia402State::kSwitchOnDisabled) << "never enabled";
  }
}

}  // namespace
}  // namespace krhr::sim
