// Faults an operator can rehearse (issue 16): each kind injected into the stepped station ends
// as the real fault does: the fault code, a text naming the joint or bus, a damped stop, and
// reset_fault brings the robot back to hold once the cause has gone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>

#include "control/config/drives_config.hpp"
#include "control/controller/fault_code.hpp"
#include "control/sim/sim_fault.hpp"
#include "tests/station/station_fixture.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using krhr::controller::Command;
using krhr::controller::CommandKind;
using krhr::controller::CommandStatus;
using krhr::controller::FaultCode;
using krhr::controller::Mode;

struct Case {
  const char* spec;
  FaultCode code;
  const char* text;  // the fault event's text contains it
  // The robot comes to rest in the damped stop and reset_fault brings hold back. Not so when
  // a joint loses its torque (a drive in fault, silent, on a bus that is off, or saturated):
  // the robot has no brakes, the other drives cannot carry that joint's share of the weight
  // (each joint angle is a coordinate of its own), so the platform sinks along it onto the hard
  // stops, where the simulated dynamics stop (README, "Faults an operator can rehearse").
  bool comes_to_rest;
};

class RehearsedFault : public krhr::test::SimStationTest,
                       public ::testing::WithParamInterface<Case> {};

double fastest_joint(const krhr::rt::StateSnapshot& s) {
  double v = 0;
  for (const double x : s.theta_dot)
    v = std::max(v, std::abs(x));
  return v;
}

TEST_P(RehearsedFault, EndsInItsFaultWithADampedStopAndResetBringsHoldBack) {
  const Case c = GetParam();
  const krhr::config::DrivesConfig drives;
  const krhr::sim::SimFault fault = krhr::sim::parse_sim_fault(c.spec, drives);
  (void)drain_events();
  Command command;
  command.id = 4242;
  command.actor = krhr::rt::Actor::kOperator;
  ASSERT_TRUE(station_.post_sim_fault(fault, command));
  const double z0 = sim().dynamics().pose().p.z();

  double t_fault = -1;
  std::string fault_text, fault_name;
  bool injected = false;
  bool result_ok = false;
  double t = 0;
  for (int i = 0; i < 3000 && t_fault < 0; ++i) {
    station_.run_cycles(1);
    t += 1e-3;
    krhr::controller::CommandResult r;
    while (station_.channels().results.pop(r))
      result_ok = result_ok || (r.id == 4242 && r.status == CommandStatus::kOk);
    for (const auto& e : drain_events()) {
      if (e.kind == krhr::rt::EventKind::kOperatorAction && e.name_view() == "sim_fault") {
        injected = true;
        EXPECT_TRUE(e.text_view().starts_with("simulation: injected")) << e.text_view();
        EXPECT_EQ(e.actor, krhr::rt::Actor::kOperator);
      }
      if (e.kind == krhr::rt::EventKind::kFault) {
        t_fault = t;
        fault_text = std::string(e.text_view());
        fault_name = std::string(e.name_view());
        EXPECT_EQ(e.code, static_cast<int>(c.code)) << fault_text;
      }
    }
  }
  EXPECT_TRUE(result_ok);
  EXPECT_TRUE(injected);
  ASSERT_GT(t_fault, 0) << c.spec << ": no fault within 3 s";
  EXPECT_NE(fault_text.find(c.text), std::string::npos) << fault_text;
  EXPECT_EQ(state().mode, Mode::kFault);
  EXPECT_EQ(state().fault_code, static_cast<int>(c.code));

  // The damped stop: the controller commands it (within the stop's own torque limit) for as
  // long as the fault lasts.
  const double stop_limit = station_.controller().config().stop_torque_limit_Nm;
  double rest_after = -1;
  double largest_torque = 0;
  for (int i = 0; i < 3000; ++i) {
    station_.run_cycles(1);
    for (const double tau : state().torque_Nm)
      largest_torque = std::max(largest_torque, std::abs(tau));
    EXPECT_EQ(state().mode, Mode::kFault);
    if (rest_after < 0 && i > 100 && fastest_joint(state()) < 0.02) rest_after = (i + 1) * 1e-3;
  }
  EXPECT_LE(largest_torque, stop_limit + 1e-9);
  const double z1 = sim().dynamics().pose().p.z();
  std::printf("%-34s fault %2d after %5.3f s: %s; at rest %.3f s later, platform z %+.1f mm\n",
              c.spec, static_cast<int>(c.code), t_fault, fault_text.c_str(), rest_after,
              (z1 - z0) * 1e3);
  if (!c.comes_to_rest) return;
  EXPECT_GT(rest_after, 0) << "still moving 3 s after the fault";
  EXPECT_LT(fastest_joint(state()), 0.02);
  EXPECT_GT(z1, z0 - 0.02);  // it stopped, it did not fall

  // Once the cause has gone, reset_fault goes back to hold.
  Command reset;
  reset.kind = CommandKind::kResetFault;
  EXPECT_EQ(krhr::test::apply(station_, reset).status, CommandStatus::kOk);
  station_.run_for(1.0);
  EXPECT_EQ(state().mode, Mode::kHold) << c.spec;
  for (const auto& d : state().drives)
    EXPECT_FALSE(d.fault);
}

INSTANTIATE_TEST_SUITE_P(
    EveryKind, RehearsedFault,
    ::testing::Values(
        Case{"drive:can1:2:emcy", FaultCode::kDriveFault,
             "joint th_22 (motor 5), EMCY 0x2310 continuous overcurrent", false},
        Case{"silent:can0:3", FaultCode::kDriveSilent, "joint th_13 (motor 3)", false},
        Case{"busoff:can2", FaultCode::kBusFault, "can2 is bus-off", false},
        Case{"encoder_noise:can0:1", FaultCode::kVelocityLimit, "motor 1 (leg 1, joint 1)", true},
        Case{"torque_saturation", FaultCode::kTrackingError, "motor 2 (leg 1, joint 2)", false}),
    [](const auto& info) {
      std::string name = info.param.spec;
      std::replace_if(
          name.begin(), name.end(), [](char ch) { return !std::isalnum(ch); }, '_');
      return name;
    });

using ScheduledFault = krhr::test::SimStationTest;

TEST_F(ScheduledFault, AFaultAtATimeBeginsThenAndTheLoopStaysAllocationFree) {
  const krhr::config::DrivesConfig drives;
  Command command;
  command.id = 77;
  const double t_now = station_.channels().state.load().t_s;
  ASSERT_TRUE(station_.post_sim_fault(
      krhr::sim::parse_sim_fault("drive:can0:1:emcy@" + std::to_string(t_now + 0.5), drives),
      command));
  station_.run_cycles(10);
  krhr::test::AllocationCounter counter;
  station_.run_cycles(400);
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(state().mode, Mode::kHold);  // not yet
  station_.run_cycles(200);
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(state().mode, Mode::kFault);
  EXPECT_EQ(state().fault_code, static_cast<int>(FaultCode::kDriveFault));
}

}  // namespace
