#include "control/canopen/shut_down.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "control/canopen/bring_up.hpp"
#include "tests/canopen/fake_drive.hpp"

namespace krhr::canopen {
namespace {

using test::FakeCanBus;
using test::FakeDrive;
using test::ManualClock;

class ShutDownTest : public ::testing::Test {
 protected:
  ShutDownTest() {
    (void)bring_up(bus_ptrs, config, clock);
    for (auto& b : buses)
      b->sent.clear();
  }

  ManualClock clock;
  config::DrivesConfig config;
  test::FakeNetwork net{clock};
  std::vector<std::unique_ptr<FakeCanBus>>& buses = net.buses;
  std::vector<std::unique_ptr<FakeDrive>>& drives = net.drives;
  std::vector<can::CanBus*>& bus_ptrs = net.bus_ptrs;
};

TEST_F(ShutDownTest, LeavesEveryDrivePreOperationalWithoutTheHostWatch) {
  ASSERT_EQ(drives[4]->get(0x1016, 1), 0x007F0014u);
  const std::vector<std::string> lines = shut_down_drives(bus_ptrs, config, clock);
  for (const auto& d : drives) {
    EXPECT_EQ(d->nmt, NmtState::kPreOperational);
    EXPECT_EQ(d->get(0x1016, 1), 0u) << "the drive no longer watches the host";
  }
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines.back().find("9 of 9 drives"), std::string::npos) << lines.back();
  // The host heartbeat (0x77F) went first on every bus: the drives' watch was still on.
  for (const auto& b : buses) {
    ASSERT_FALSE(b->sent.empty());
    EXPECT_EQ(b->sent.front().id, 0x77Fu);
    EXPECT_EQ(b->sent[1].id, 0x000u);
    EXPECT_EQ(b->sent[1].data[0], 0x80) << "NMT enter pre-operational";
  }
}

TEST_F(ShutDownTest, KeepsTheHostHeartbeatGoingWhileANodeDoesNotAnswer) {
  drives[3]->od.erase(FakeDrive::key(0x1016, 1));  // can1 node 1 aborts: reported, not thrown
  buses[2]->nodes.clear();  // can2: nobody answers any more: every SDO times out
  const auto start = clock.now();
  const std::vector<std::string> lines = shut_down_drives(bus_ptrs, config, clock);
  EXPECT_GE(clock.now() - start, std::chrono::milliseconds(3 * 200));
  std::size_t heartbeats = 0;
  for (const can::CanFrame& f : buses[0]->sent)
    heartbeats += f.id == 0x77Fu ? 1 : 0;
  // 600 ms of timeouts at a 10 ms heartbeat: the drives that still listen were never starved.
  EXPECT_GE(heartbeats, 50u);
  bool named = false;
  for (const auto& l : lines)
    named = named || l.find("node 1 on can1, object 0x1016:01") != std::string::npos;
  EXPECT_TRUE(named);
  EXPECT_NE(lines.back().find("5 of 9 drives"), std::string::npos) << lines.back();
}

}  // namespace
}  // namespace krhr::canopen
