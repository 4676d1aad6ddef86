#include <gtest/gtest.h>

#include "control/canopen/cia402_state.hpp"
#include "tests/station/station_fixture.hpp"

namespace {

using krhr::controller::Mode;
using krhr::test::apply;
using krhr::test::default_sim_settings;
using krhr::test::set_mode;

TEST(StationBringUp, NineSimulatedDrivesComeUpOverFramesAndEnableOnHold) {
  auto settings = default_sim_settings();
  settings.start_mode = Mode::kDisabled;
  krhr::rt::Station station(settings);
  EXPECT_FALSE(station.bring_up_report().lines.empty());
  station.run_cycles(50);
  auto s = station.channels().state.load();
  EXPECT_EQ(s.mode, Mode::kDisabled);
  for (const auto& d : s.drives) {
    EXPECT_TRUE(d.fresh);
    // Disabled = CiA 402 shutdown: power stage off, ready to be switched on.
    EXPECT_EQ(d.state, static_cast<std::uint8_t>(krhr::canopen::Cia402State::kReadyToSwitchOn));
  }
  EXPECT_NEAR(s.p[2], 0.25, 1e-3);  // parked at home

  EXPECT_EQ(apply(station, set_mode(Mode::kHold)).status, krhr::controller::CommandStatus::kOk);
  station.run_cycles(200);
  s = station.channels().state.load();
  EXPECT_EQ(s.mode, Mode::kHold);
  EXPECT_FALSE(s.enabling);
  for (const auto& d : s.drives) {
    EXPECT_EQ(d.state, static_cast<std::uint8_t>(krhr::canopen::Cia402State::kOperationEnabled));
  }
  station.run_for(1.0);
  s = station.channels().state.load();
  EXPECT_NEAR(s.p[0], 0.0, 1e-3);
  EXPECT_NEAR(s.p[1], 0.0, 1e-3);
  EXPECT_NEAR(s.p[2], 0.25, 1e-3);
}

TEST(StationBringUp, SimulationStartsHoldingTheRobotWhereItRests) {
  krhr::rt::Station station(default_sim_settings());
  station.run_for(0.5);
  const auto s = station.channels().state.load();
  EXPECT_EQ(s.mode, Mode::kHold);
  EXPECT_FALSE(s.enabling);
  EXPECT_NEAR(s.p[2], 0.25, 1e-3);
}

}  // namespace
