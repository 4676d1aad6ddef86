// Closed loop in simulation (issue 13): no live parameter lets the platform fall. Below their
// floors while enabled they are refused; a limit that got in anyway (a station built in code,
// not from a checked configuration) never cuts into the torque that carries the platform; and
// the damped stop after a fault uses its own limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "control/controller/support_floor.hpp"
#include "tests/station/station_fixture.hpp"

namespace {

using namespace krhr;
using namespace krhr::test;
using controller::CommandKind;
using controller::CommandStatus;
using controller::Mode;
using controller::ParamId;

class Support : public SimStationTest {};

TEST_F(Support, RefusesEveryValueBelowAFloorWhileEnabledAndAcceptsItWhileDisabled) {
  ASSERT_EQ(state().mode, Mode::kHold);
  const double need = station_.controller().support_need_Nm();
  const double floor = controller::support_floors(need).torque_limit_Nm;
  EXPECT_NEAR(need, 0.348, 0.005);  // at home, the figure of support_floor_test
  for (const double v : {0.0, -0.0, 1e-300, floor - 0.001}) {
    const auto r = apply(station_, param_command(ParamId::kTorqueLimit, v));
    EXPECT_EQ(r.status, CommandStatus::kRefused) << v;
    EXPECT_NE(std::string(r.message_view()).find("refused while the drives are enabled"),
              std::string::npos)
        << r.message_view();
  }
  EXPECT_EQ(set_param(ParamId::kHoldStiffness, 0.0), CommandStatus::kRefused);
  EXPECT_EQ(set_param(ParamId::kGuideStiffness, 0.0), CommandStatus::kRefused);
  EXPECT_EQ(set_param(ParamId::kTorqueRateLimit, 1.0), CommandStatus::kRefused);
  EXPECT_DOUBLE_EQ(station_.controller().params()[ParamId::kTorqueLimit], 1.0);
  EXPECT_EQ(set_param(ParamId::kTorqueLimit, floor + 0.002), CommandStatus::kOk);

  // Disabled (the power stages off), anything in range goes; enabling then says what is missing.
  ASSERT_EQ(apply(station_, set_mode(Mode::kDisabled)).status, CommandStatus::kOk);
  EXPECT_EQ(set_param(ParamId::kTorqueLimit, 0.0), CommandStatus::kOk);
  const auto enable = apply(station_, set_mode(Mode::kHold));
  EXPECT_EQ(enable.status, CommandStatus::kRefused);
  EXPECT_NE(std::string(enable.message_view()).find("cannot enable the drives: torque_limit 0"),
            std::string::npos)
      << enable.message_view();
  EXPECT_EQ(state().mode, Mode::kDisabled);
  EXPECT_EQ(set_param(ParamId::kTorqueLimit, 1.0), CommandStatus::kOk);
  EXPECT_EQ(apply(station_, set_mode(Mode::kHold)).status, CommandStatus::kOk);
}

// A whole update (a parameter set loaded, a reset) is checked against the same floors: one value
// below its floor refuses all of it, naming that parameter, and nothing changes.
TEST_F(Support, AWholeUpdateBelowAFloorWhileEnabledIsRefusedAndChangesNothing) {
  ASSERT_EQ(state().mode, Mode::kHold);
  controller::ParamUpdate u;
  u.id = 4242;
  u.values[ParamId::kHoldStiffness] = 0.0;
  u.given[static_cast<std::size_t>(ParamId::kHoldStiffness)] = true;
  u.values[ParamId::kMarginWarn] = 0.4;
  u.given[static_cast<std::size_t>(ParamId::kMarginWarn)] = true;
  const double warn_before = station_.controller().params()[ParamId::kMarginWarn];
  const double stiffness_before = station_.controller().params()[ParamId::kHoldStiffness];
  ASSERT_TRUE(station_.channels().param_updates.push(u));
  controller::Command c;
  c.kind = CommandKind::kSetParams;
  c.param_update_id = u.id;
  const auto r = apply(station_, c);
  EXPECT_EQ(r.status, CommandStatus::kRefused);
  EXPECT_EQ(std::string(r.field_view()), "hold_stiffness");
  EXPECT_NE(std::string(r.message_view()).find("refused while the drives are enabled"),
            std::string::npos)
      << r.message_view();
  EXPECT_EQ(station_.controller().params()[ParamId::kMarginWarn], warn_before);
  EXPECT_EQ(station_.controller().params()[ParamId::kHoldStiffness], stiffness_before);
}

// A station whose live limits are far below what carries the platform (torque_limit 0.1 N m
// against 0.35 N m of gravity; no guide stiffness, no redundancy damping), set in code.
rt::StationSettings weak_settings() {
  rt::StationSettings s = default_sim_settings();
  s.controller.params[ParamId::kTorqueLimit] = 0.1;
  s.controller.params[ParamId::kGuideStiffness] = 0.0;
  s.controller.params[ParamId::kRedundancyDamping] = 0.0;
  return s;
}

TEST(SupportStop, AFaultStopWithALowTorqueLimitStillHoldsThePlatform) {
  rt::Station station(weak_settings());
  station.run_for(1.0);
  const double z_hold = station.sim()->dynamics().pose().p.z();
  controller::Command estop;
  estop.kind = CommandKind::kEstop;
  ASSERT_EQ(apply(station, estop).status, CommandStatus::kOk);
  ASSERT_EQ(station.channels().state.load().mode, Mode::kFault);
  double z_min = z_hold;
  double torque_max = 0;
  for (int i = 0; i < 3000; ++i) {
    station.run_cycles(1);
    z_min = std::min(z_min, station.sim()->dynamics().pose().p.z());
    const auto torque = station.channels().state.load().torque_Nm;
    for (const double t : torque)
      torque_max = std::max(torque_max, std::abs(t));
  }
  std::printf(
      "[ figures  ] torque_limit 0.1 N m: in hold z = %.4f m; 3 s of fault stop: lowest "
      "z %.4f m, largest torque %.3f N m\n",
      z_hold, z_min, torque_max);
  EXPECT_NEAR(z_hold, 0.25, 0.002) << "hold carried the platform in spite of the limit";
  EXPECT_GT(z_min, z_hold - 0.003) << "the fault stop carried it";
  EXPECT_GT(torque_max, 0.1) << "with more torque than the live limit";
  EXPECT_EQ(station.channels().state.load().mode, Mode::kFault);
}

}  // namespace
