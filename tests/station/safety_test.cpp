// The safety supervisor in closed loop on the simulated robot (stepped clock).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "control/controller/fault_code.hpp"
#include "tests/station/station_fixture.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using krhr::controller::Command;
using krhr::controller::CommandKind;
using krhr::controller::CommandStatus;
using krhr::controller::FaultCode;
using krhr::controller::Mode;
using krhr::controller::ParamId;
using krhr::kin::Vector3d;
using krhr::sim::HandInput;
using krhr::test::apply;
using krhr::test::set_mode;

using Safety = krhr::test::SimStationTest;

TEST_F(Safety, PushingTowardsASingularityStopsAtTheWallAboveTheStopLevel) {
  // Levels just below the home margin (leg I1 = 0.574), then a steady push down: the S centres
  // approach the first axes and I1 falls towards the wall.
  ASSERT_EQ(set_param(ParamId::kMarginWarn, 0.56), CommandStatus::kOk);
  ASSERT_EQ(set_param(ParamId::kMarginStop, 0.50), CommandStatus::kOk);
  ASSERT_EQ(apply(station_, set_mode(Mode::kGuide)).status, CommandStatus::kOk);
  push(Vector3d(0, 0, -3.0));
  double lowest = 1.0;
  bool wall_seen = false;
  double margin_min_last = 1.0, margin_max_last = 0.0, speed_last = 0.0;
  for (int i = 0; i < 4000; ++i) {
    station_.run_cycles(1);
    const auto s = state();
    lowest = std::min(lowest, s.worst_margin);
    wall_seen = wall_seen || s.singularity_wall;
    if (i >= 3000) {
      margin_min_last = std::min(margin_min_last, s.worst_margin);
      margin_max_last = std::max(margin_max_last, s.worst_margin);
      speed_last = std::max(speed_last, sim().dynamics().twist().head<3>().norm());
    }
  }
  std::printf(
      "steady 3 N push down: lowest margin %.4f (stop 0.50); last second: margin in "
      "[%.4f, %.4f], speed below %.1f mm/s\n",
      lowest, margin_min_last, margin_max_last, speed_last * 1e3);
  EXPECT_LT(margin_max_last - margin_min_last, 0.005);  // it stays at the wall
  EXPECT_LT(speed_last, 0.015);  // at most a slow creep along the wall (see README)
  EXPECT_TRUE(wall_seen);
  EXPECT_GT(lowest, 0.50);
  EXPECT_LT(lowest, 0.56);  // it really reached the wall
  EXPECT_EQ(state().mode, Mode::kGuide);
}

TEST_F(Safety, MaxMarginModeKeepsTheMarginAtLeastAsHighAsTheConstant) {
  // A deliberately poor constant (240 deg, worst margin 0.357 in GEOMETRY.md 6.1) and the
  // gripper nearly closed: the search must do at least as well everywhere along the motion.
  auto run = [&](double mode) {
    krhr::rt::Station st(krhr::test::default_sim_settings());
    st.run_for(0.3);
    Command g;
    g.kind = CommandKind::kGripper;
    g.value = 0.004;
    EXPECT_EQ(apply(st, g).status, CommandStatus::kOk);
    Command m;
    m.kind = CommandKind::kSetParam;
    m.param = ParamId::kBeta3Mode;
    m.value = mode;
    EXPECT_EQ(apply(st, m).status, CommandStatus::kOk);
    m.param = ParamId::kBeta3Target;
    m.value = -2.0943951023931953;  // 240 deg
    EXPECT_EQ(apply(st, m).status, CommandStatus::kOk);
    st.run_for(4.0);  // gripper closes, beta_3 settles
    EXPECT_EQ(apply(st, set_mode(Mode::kGuide)).status, CommandStatus::kOk);
    HandInput h;
    h.kind = HandInput::Kind::kWrench;
    double lowest = 1.0, mean = 0;
    for (int i = 0; i < 2000; ++i) {
      const double t = i * 1e-3;
      h.wrench.force_N = Vector3d(1.5 * std::sin(3 * t), 1.5 * std::cos(2 * t), 0);
      st.sim()->set_hand(h);
      st.run_cycles(1);
      const double margin = st.channels().state.load().platform_inv_cond;
      lowest = std::min(lowest, margin);
      mean += margin / 2000;
    }
    EXPECT_EQ(st.channels().state.load().mode, Mode::kGuide);
    return std::pair(lowest, mean);
  };
  const auto constant = run(0.0);
  const auto best = run(1.0);
  std::printf(
      "platform margin while guiding, gripper closed: constant beta_3 min %.3f mean %.3f; "
      "max-margin min %.3f mean %.3f\n",
      constant.first, constant.second, best.first, best.second);
  EXPECT_GE(best.first, constant.first);
  EXPECT_GT(best.second, constant.second);
}

TEST_F(Safety, ASilentDriveLeadsToARateLimitedDampedStopAndResetWorksWithoutRestart) {
  ASSERT_EQ(apply(station_, set_mode(Mode::kGuide)).status, CommandStatus::kOk);
  station_.run_for(0.2);
  const double rate_limit = station_.controller().params()[ParamId::kTorqueRateLimit];
  sim().drive(4).set_fault(krhr::sim::InjectedFault::kSilence, true);
  auto previous = state().torque_Nm;
  int cycles_to_fault = -1;
  double worst_step = 0;
  for (int i = 0; i < 60; ++i) {
    station_.run_cycles(1);
    const auto s = state();
    for (int j = 0; j < 9; ++j)
      worst_step = std::max(worst_step, std::abs(s.torque_Nm[j] - previous[j]));
    previous = s.torque_Nm;
    if (cycles_to_fault < 0 && s.mode == Mode::kFault) {
      cycles_to_fault = i + 1;
      EXPECT_EQ(s.fault_code, static_cast<int>(FaultCode::kDriveSilent));
    }
  }
  std::printf("silent drive: fault after %d cycles; largest torque step %.4f N m per cycle\n",
              cycles_to_fault, worst_step);
  ASSERT_GT(cycles_to_fault, 0);
  EXPECT_LE(cycles_to_fault, 5 + 2);  // max_missed_cycles + detection and command latency
  EXPECT_LE(worst_step, rate_limit * 1e-3 + 1e-9);
  EXPECT_GT(sim().dynamics().pose().p.z(), 0.2);  // it stopped, it did not fall

  sim().drive(4).set_fault(krhr::sim::InjectedFault::kSilence, false);
  Command reset;
  reset.kind = CommandKind::kResetFault;
  EXPECT_EQ(apply(station_, reset).status, CommandStatus::kOk);
  station_.run_for(0.5);
  const auto s = state();
  EXPECT_EQ(s.mode, Mode::kHold);  // reset goes back to hold where the robot is
  EXPECT_FALSE(s.enabling);
  for (const auto& d : s.drives)
    EXPECT_FALSE(d.fault);
  EXPECT_GT(sim().dynamics().pose().p.z(), 0.2);
  EXPECT_EQ(apply(station_, set_mode(Mode::kGuide)).status, CommandStatus::kOk);
}

TEST_F(Safety, ADriveFaultNamesTheJointAndItsEmcy) {
  krhr::rt::Event e;
  while (station_.channels().events_for_store.pop(e)) {
  }
  sim().drive(4).set_fault(krhr::sim::InjectedFault::kOvercurrent, true);  // th_22
  station_.run_for(0.05);
  EXPECT_EQ(state().fault_code, static_cast<int>(FaultCode::kDriveFault));
  std::string fault_text;
  bool emcy_event = false;
  while (station_.channels().events_for_store.pop(e)) {
    if (e.kind == krhr::rt::EventKind::kFault) fault_text = std::string(e.text_view());
    emcy_event = emcy_event || (e.kind == krhr::rt::EventKind::kEmcy && e.code == 0x2310);
  }
  EXPECT_TRUE(emcy_event);
  EXPECT_NE(fault_text.find("joint th_22"), std::string::npos) << fault_text;
  EXPECT_NE(fault_text.find("EMCY 0x2310 continuous overcurrent"), std::string::npos) << fault_text;
}

TEST_F(Safety, RefusesBadCommandsWithAReasonAndChangesNothing) {
  const auto before = station_.controller().params();
  EXPECT_EQ(set_param(ParamId::kTorqueLimit, 5.0), CommandStatus::kInvalid);
  EXPECT_EQ(set_param(ParamId::kGuideDampingLinear, std::numeric_limits<double>::quiet_NaN()),
            CommandStatus::kInvalid);
  EXPECT_EQ(set_param(ParamId::kMarginStop, 0.9), CommandStatus::kInvalid);  // above warn
  Command bad_param;
  bad_param.kind = CommandKind::kSetParam;
  bad_param.param = ParamId::kCount;
  EXPECT_EQ(apply(station_, bad_param).status, CommandStatus::kInvalid);
  Command g;
  g.kind = CommandKind::kGripper;
  g.value = 0.5;
  const auto r = apply(station_, g);
  EXPECT_EQ(r.status, CommandStatus::kInvalid);
  EXPECT_EQ(r.field_view(), "opening");
  EXPECT_EQ(apply(station_, set_mode(Mode::kFault)).status, CommandStatus::kInvalid);
  EXPECT_EQ(station_.controller().params().values, before.values);
  EXPECT_EQ(state().mode, Mode::kHold);

  Command estop;
  estop.kind = CommandKind::kEstop;
  EXPECT_EQ(apply(station_, estop).status, CommandStatus::kOk);
  const auto from_fault = apply(station_, set_mode(Mode::kGuide));
  EXPECT_EQ(from_fault.status, CommandStatus::kRefused);
  EXPECT_FALSE(from_fault.message_view().empty());
  EXPECT_EQ(state().mode, Mode::kFault);
}

TEST_F(Safety, TheWarmedUpLoopAllocatesNothingOverTenThousandCycles) {
  ASSERT_EQ(apply(station_, set_mode(Mode::kGuide)).status, CommandStatus::kOk);
  push(Vector3d(0.5, 0.3, 0));
  station_.run_cycles(500);
  krhr::test::AllocationCounter counter;
  station_.run_cycles(10'000);
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(state().mode, Mode::kGuide);
}

}  // namespace
