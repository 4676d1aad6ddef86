#include "control/canopen/bus_plan.hpp"

#include <gtest/gtest.h>

#include <string>

namespace krhr::canopen {
namespace {

config::DrivesConfig one_bus_nine_drives(double rate_hz) {
  config::DrivesConfig c;
  c.rate_hz = rate_hz;
  c.buses = {{"can0", 1'000'000, {1, 2, 3, 4, 5, 6, 7, 8, 9}}};
  return c;
}

TEST(BusPlan, KrhrPdoMapsGiveTheFrameSizes) {
  const PdoFrameBytes b = krhr_pdo_frame_bytes();
  EXPECT_EQ(b.sync, 0);
  EXPECT_EQ(b.rpdo1, 4);
  EXPECT_EQ(b.tpdo1, 8);
  EXPECT_EQ(b.tpdo2, 4);
  EXPECT_EQ(b.heartbeat, 1);
}

// Hand computation, default plan (per bus: 3 drives, 1 kHz, 1 Mbit/s, TPDO2 every 5th SYNC,
// heartbeats every 10 ms = every 10th cycle):
//   SYNC        1 x (55 + 0)       =  55 bits
//   RPDO1       3 x (55 + 40)      = 285
//   TPDO1       3 x (55 + 80)      = 405
//   TPDO2       3 x (55 + 40) / 5  =  57
//   heartbeats  (3 + 1) x 65 / 10  =  26   (three drives and the host)
//   total                          = 828 bits per cycle -> 828,000 bit/s -> 82.8 %
//   frames      1 + 3 + 3 + 0.6 + 0.4 = 8.0 per cycle
TEST(BusPlan, DefaultPlanMatchesTheHandComputation) {
  const BusPlan plan = compute_bus_plan(config::DrivesConfig{});
  ASSERT_EQ(plan.buses.size(), 3u);
  for (const BusLoad& b : plan.buses) {
    EXPECT_EQ(b.drives, 3u);
    EXPECT_DOUBLE_EQ(b.bits_per_cycle, 828.0) << b.name;
    EXPECT_DOUBLE_EQ(b.frames_per_cycle, 8.0) << b.name;
    EXPECT_NEAR(b.load, 0.828, 1e-12) << b.name;
    // 0.9 x 1e6 = (55 + 3 x 249) r + 4 x 65 x 100  ->  r = 874000 / 802 = 1089.8 Hz
    EXPECT_NEAR(b.max_rate_hz, 874000.0 / 802.0, 1e-9);
    // 900 - 55 - 6.5 = 838.5 bits for drives at 255.5 bits each -> 3
    EXPECT_EQ(b.max_drives, 3u);
  }
  EXPECT_EQ(plan.buses[0].name, "can0");
  EXPECT_EQ(plan.buses[2].name, "can2");
  EXPECT_TRUE(plan.acceptable());
  EXPECT_NO_THROW(check_bus_plan(plan));
}

// One bus, 9 drives at 1 kHz:
//   55 + 9 x 95 + 9 x 135 + 9 x 95 / 5 + 10 x 65 / 10 = 55 + 855 + 1215 + 171 + 65 = 2361 bits
//   -> 236.1 %: refused. Fits: (0.9e6 - 10 x 65 x 100) / 2296 = 363.7 Hz, or
//   (900 - 55 - 6.5) / 255.5 = 3.28 -> 3 drives per bus.
TEST(BusPlan, OneBusWithNineDrivesIsRefusedAt1kHz) {
  const BusPlan plan = compute_bus_plan(one_bus_nine_drives(1000));
  ASSERT_EQ(plan.buses.size(), 1u);
  EXPECT_DOUBLE_EQ(plan.buses[0].bits_per_cycle, 2361.0);
  EXPECT_NEAR(plan.buses[0].load, 2.361, 1e-12);
  EXPECT_NEAR(plan.buses[0].max_rate_hz, 835000.0 / 2296.0, 1e-9);
  EXPECT_EQ(plan.buses[0].max_drives, 3u);
  EXPECT_FALSE(plan.acceptable());
  try {
    check_bus_plan(plan);
    FAIL() << "no exception";
  } catch (const BusPlanRefused& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bus can0"), std::string::npos) << what;
    EXPECT_NE(what.find("236.1 %"), std::string::npos) << what;
    EXPECT_NE(what.find("at most 363 Hz"), std::string::npos) << what;
    EXPECT_NE(what.find("at most 3 drives per bus at 1000 Hz"), std::string::npos) << what;
  }
}

// At 250 Hz heartbeats come every 2.5 cycles:
//   55 + 855 + 1215 + 171 + 10 x 65 / 2.5 = 2296 + 260 = 2556 bits x 250 = 639,000 bit/s -> 63.9 %
TEST(BusPlan, OneBusWithNineDrivesIsAcceptedAt250Hz) {
  const BusPlan plan = compute_bus_plan(one_bus_nine_drives(250));
  EXPECT_DOUBLE_EQ(plan.buses[0].bits_per_cycle, 2556.0);
  EXPECT_NEAR(plan.buses[0].load, 0.639, 1e-12);
  EXPECT_TRUE(plan.acceptable());
  EXPECT_NO_THROW(check_bus_plan(plan));
}

TEST(BusPlan, TableListsEveryBusWithItsLoad) {
  const std::string table = format_bus_plan(compute_bus_plan(config::DrivesConfig{}));
  EXPECT_NE(table.find("frames/cycle"), std::string::npos) << table;
  EXPECT_NE(table.find("bits/cycle"), std::string::npos) << table;
  EXPECT_NE(table.find("load %"), std::string::npos) << table;
  for (const char* row : {"can0", "can1", "can2"}) {
    EXPECT_NE(table.find(row), std::string::npos) << table;
  }
  EXPECT_NE(table.find("828.0"), std::string::npos) << table;
  EXPECT_NE(table.find("82.8"), std::string::npos) << table;
  const std::string refused = format_bus_plan(compute_bus_plan(one_bus_nine_drives(1000)));
  EXPECT_NE(refused.find("236.1  (too high)"), std::string::npos) << refused;
}

TEST(BusPlan, SlowerBusesCarryLess) {
  config::DrivesConfig c;
  c.buses = {{"can0", 500'000, {1, 2, 3}}};
  const BusPlan plan = compute_bus_plan(c);
  EXPECT_NEAR(plan.buses[0].load, 1.656, 1e-12);  // twice the 1 Mbit/s figure
  EXPECT_THROW(check_bus_plan(plan), BusPlanRefused);
}

}  // namespace
}  // namespace krhr::canopen
