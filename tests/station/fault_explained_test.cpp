// Faults and operator actions that explain themselves (issue 14), in closed loop on the
// simulated robot: a margin fault names the margin and its value, a STOP keeps the role of the
// one who pressed it, a parameter update is applied whole or not at all, the virtual hand
// pushes no harder than its configured limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <regex>
#include <string>
#include <vector>

#include "control/controller/fault_code.hpp"
#include "control/controller/fault_detail.hpp"
#include "tests/station/station_fixture.hpp"

namespace {

using krhr::controller::Command;
using krhr::controller::CommandKind;
using krhr::controller::CommandStatus;
using krhr::controller::FaultCode;
using krhr::controller::Mode;
using krhr::controller::ParamId;
using krhr::controller::ParamUpdate;
using krhr::kin::Vector3d;
using krhr::rt::Actor;
using krhr::rt::Event;
using krhr::rt::EventKind;
using krhr::test::apply;
using krhr::test::set_mode;

class FaultExplained : public krhr::test::SimStationTest {
 protected:
  // Applies `values` as one update (what POST /api/param-sets/{name}/load sends).
  CommandStatus update(const std::vector<std::pair<ParamId, double>>& values) {
    static std::uint64_t next = 1;
    ParamUpdate u;
    u.id = next++;
    for (const auto& [id, v] : values) {
      u.values[id] = v;
      u.given[static_cast<std::size_t>(id)] = true;
    }
    EXPECT_TRUE(station_.channels().param_updates.push(u));
    Command c;
    c.kind = CommandKind::kSetParams;
    c.param_update_id = u.id;
    c.actor = Actor::kOperator;
    return apply(station_, c).status;
  }
};

TEST_F(FaultExplained, AMarginFaultNamesTheMarginAndItsValue) {
  // A narrow band just below the home margin (leg I1 = 0.574) and a firm push down in guide:
  // the weak drives cannot hold the wall against 30 N, the margin crosses the stop level.
  ASSERT_EQ(set_param(ParamId::kMarginWarn, 0.56), CommandStatus::kOk);
  ASSERT_EQ(set_param(ParamId::kMarginStop, 0.55), CommandStatus::kOk);
  ASSERT_EQ(apply(station_, set_mode(Mode::kGuide)).status, CommandStatus::kOk);
  (void)drain_events();
  push(Vector3d(0, 0, -30.0));
  for (int i = 0; i < 6000 && state().mode != Mode::kFault; ++i)
    station_.run_cycles(1);
  ASSERT_EQ(state().mode, Mode::kFault);
  ASSERT_EQ(state().fault_code, static_cast<std::uint16_t>(FaultCode::kMarginStop));
  const std::vector<Event> events = drain_events();
  const Event* fault = nullptr;
  for (const Event& e : events) {
    if (e.kind == EventKind::kFault) fault = &e;
  }
  ASSERT_NE(fault, nullptr);
  const std::string name(fault->name_view());
  const std::string text(fault->text_view());
  std::printf("fault event: name %s, value %.4f, limit %.4f, text \"%s\"\n", name.c_str(),
              fault->new_value, fault->old_value, text.c_str());
  // The subject is the sample column of the margin, and its value is below the level passed.
  EXPECT_TRUE(std::regex_match(name, std::regex("leg[123]_(I1|I2|I3|II)|platform_inv_cond")))
      << name;
  EXPECT_LT(fault->new_value, fault->old_value);
  EXPECT_NEAR(fault->old_value, 0.55, 1e-9);
  EXPECT_GT(fault->new_value, 0.3);  // a value at the fault, not a later one
  // The words name it too: "leg 2 margin I1 0.549, stop level 0.550".
  const std::string words = name.rfind("leg", 0) == 0
                                ? "leg " + name.substr(3, 1) + " margin " + name.substr(5)
                                : "platform margin";
  EXPECT_NE(text.find(words), std::string::npos) << text;
  EXPECT_NE(text.find("stop level 0.550"), std::string::npos) << text;
  // The state carries the same detail (the banner of a client that connects later).
  EXPECT_EQ(state().fault_detail.subject_view(), name);
  EXPECT_EQ(fault->actor, Actor::kSystem);
}

TEST_F(FaultExplained, StopKeepsTheRoleOfWhoPressedIt) {
  (void)drain_events();
  Command estop;
  estop.kind = CommandKind::kEstop;
  estop.actor = Actor::kViewer;
  ASSERT_EQ(apply(station_, estop).status, CommandStatus::kOk);
  std::vector<Event> events = drain_events();
  ASSERT_FALSE(events.empty());
  for (const Event& e : events)
    EXPECT_EQ(e.actor, Actor::kViewer) << e.name_view();
  EXPECT_NE(events.front().text_view().find("by a viewer"), std::string_view::npos);

  Command reset;
  reset.kind = CommandKind::kResetFault;
  reset.actor = Actor::kOperator;
  ASSERT_EQ(apply(station_, reset).status, CommandStatus::kOk);
  station_.run_for(0.2);
  estop.actor = Actor::kOperator;
  ASSERT_EQ(apply(station_, estop).status, CommandStatus::kOk);
  events = drain_events();
  bool fault_by_operator = false;
  for (const Event& e : events) {
    if (e.kind == EventKind::kFault) fault_by_operator = e.actor == Actor::kOperator;
  }
  EXPECT_TRUE(fault_by_operator);
}

TEST_F(FaultExplained, AParameterUpdateIsAppliedWholeOrNotAtAll) {
  const auto before = station_.controller().params();
  // Raising both levels: margin_stop 0.35 alone is refused (it must stay below margin_warn 0.30),
  // together with margin_warn 0.40 it is consistent.
  ASSERT_EQ(set_param(ParamId::kMarginStop, 0.35), CommandStatus::kInvalid);
  (void)drain_events();
  EXPECT_EQ(update({{ParamId::kMarginStop, 0.35},
                    {ParamId::kMarginWarn, 0.40},
                    {ParamId::kGuideDampingLinear, before[ParamId::kGuideDampingLinear]}}),
            CommandStatus::kOk);
  auto p = station_.controller().params();
  EXPECT_EQ(p[ParamId::kMarginStop], 0.35);
  EXPECT_EQ(p[ParamId::kMarginWarn], 0.40);
  int changes = 0;
  for (const Event& e : drain_events()) {
    if (e.kind != EventKind::kParamChange) continue;
    ++changes;
    EXPECT_EQ(e.actor, Actor::kOperator);
  }
  EXPECT_EQ(changes, 2);  // an unchanged value makes no event

  // One bad value refuses the whole update: nothing changes.
  EXPECT_EQ(update({{ParamId::kHoldDamping, 0.5}, {ParamId::kTorqueLimit, 7.0}}),
            CommandStatus::kInvalid);
  p = station_.controller().params();
  EXPECT_EQ(p[ParamId::kHoldDamping], before[ParamId::kHoldDamping]);
  EXPECT_EQ(p[ParamId::kTorqueLimit], before[ParamId::kTorqueLimit]);
  EXPECT_TRUE(drain_events().empty());
}

TEST_F(FaultExplained, HoldGivesWayToAFirmPushAndSpringsBackOrStopsAtALimit) {
  // What the Operate page says of a push in hold: the weak drives resist a light push and the
  // platform springs back; a firm one overpowers them and may drive the platform into a safety
  // limit, which stops it with a fault that names the limit.
  for (const double force : {3.0, 5.0, 10.0, station_.settings().physics.hand_max_force_N}) {
    const bool light = force <= 5.0;
    ASSERT_EQ(state().mode, Mode::kHold);
    const Vector3d start = sim().dynamics().pose().p;
    push(Vector3d(force, 0, 0));
    double moved = 0;
    for (int i = 0; i < 800 && state().mode == Mode::kHold; ++i) {
      station_.run_cycles(1);
      moved = std::max(moved, (sim().dynamics().pose().p - start).norm());
    }
    release();
    station_.run_for(2.0);
    const double back = (sim().dynamics().pose().p - start).norm();
    std::array<char, 160> words{};
    krhr::controller::describe_fault(static_cast<FaultCode>(state().fault_code),
                                     state().fault_detail, words);
    std::printf(
        "hold against %.0f N for 0.8 s: moved %.1f mm; 2 s after the release %s%s, "
        "%.2f mm from the start\n",
        force, moved * 1e3, state().mode == Mode::kFault ? "in fault: " : "in hold", words.data(),
        back * 1e3);
    EXPECT_GT(moved, 0.002) << "a push moves the platform in hold";
    if (light) {
      EXPECT_EQ(state().mode, Mode::kHold) << force << " N";
      EXPECT_LT(back, 0.001) << "released after a light push, it springs back";
    }
    if (state().mode == Mode::kFault) {
      EXPECT_TRUE(state().fault_detail.known()) << "a fault names the limit";
      Command reset;
      reset.kind = CommandKind::kResetFault;
      ASSERT_EQ(apply(station_, reset).status, CommandStatus::kOk);
      station_.run_for(0.5);
    } else {
      EXPECT_LT(back, 0.002) << "released, it springs back";
    }
  }
}

TEST_F(FaultExplained, TheVirtualHandPushesNoHarderThanItsLimit) {
  ASSERT_EQ(apply(station_, set_mode(Mode::kGuide)).status, CommandStatus::kOk);
  push(Vector3d(400.0, 0, 0), Vector3d(0, 0, 40.0));
  station_.run_cycles(5);
  const auto& w = sim().last_hand_wrench();
  const auto& limits = station_.settings().physics;
  EXPECT_NEAR(w.force_N.norm(), limits.hand_max_force_N, 1e-9);
  EXPECT_NEAR(w.torque_Nm.norm(), limits.hand_max_torque_Nm, 1e-9);
  EXPECT_GT(w.force_N.x(), 0);  // the direction is kept
  // The state publishes what the hand applies.
  const auto s = state();
  EXPECT_TRUE(s.hand_active);
  EXPECT_NEAR(s.hand_force_N[0], w.force_N.x(), 1e-9);
}

}  // namespace
