#include "server/api/messages.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "control/config/robot_config.hpp"
#include "control/controller/fault_detail.hpp"
#include "control/kinematics/geometry.hpp"
#include "tests/server/json_schema_check.hpp"

namespace krhr::server {
namespace {

using nlohmann::json;

TEST(Messages, StateBodyPlusSuffixIsOneValidStateMessage) {
  rt::StateSnapshot s;
  s.t_s = 1.25;
  s.seq = 1250;
  s.mode = controller::Mode::kFault;
  s.fault_code = 1;
  s.bus_count = 3;
  const std::string open = encode_state_open(s);
  ASSERT_NE(open.back(), '}');
  const json state = json::parse(open + state_suffix(42));
  EXPECT_EQ(test::message_violation(state), "");
  EXPECT_EQ(state["dropped"], 42);
  EXPECT_EQ(state["fault"]["text"], "stop requested (STOP)");
  EXPECT_EQ(state["bus_load"].size(), 3U);
  EXPECT_EQ(state["drives"][0]["state"], "not ready to switch on");
}

TEST(Messages, HelloCarriesGeometryParamsAndModes) {
  const json hello =
      json::parse(encode_hello("viewer", config::geometry_to_json(kin::default_geometry()),
                               controller::default_params(), controller::default_params(), true,
                               {{"hand_max_force_N", 30.0}, {"hand_max_torque_Nm", 3.0}}));
  EXPECT_EQ(test::message_violation(hello), "");
  EXPECT_EQ(hello["params"].size(), controller::kParamCount);
  EXPECT_EQ(hello["modes"][5], "fault");
  EXPECT_EQ(hello["params"][0]["default"], controller::default_params().values[0]);
  EXPECT_EQ(hello["sim"]["hand_max_force_N"], 30.0);
}

TEST(Messages, EventsAndAcksMatchTheirSchemas) {
  rt::Event e;
  e.kind = rt::EventKind::kParamChange;
  e.set_name("torque_limit");
  e.old_value = 1;
  e.new_value = 0.5;
  const json event = json::parse(encode_event(e));
  EXPECT_EQ(test::message_violation(event), "");
  EXPECT_EQ(event["new"], 0.5);
  EXPECT_EQ(test::message_violation(json::parse(encode_ack(7, {{"name", "x"}, {"value", 1}}))), "");
  EXPECT_EQ(test::message_violation(json::parse(encode_lease_event(1, "viewer", 2, "t"))), "");
  EXPECT_EQ(
      test::message_violation(json::parse(encode_error({std::nullopt, "malformed", "", "x"}))), "");
}

TEST(Messages, AFaultSaysWhatCrossedItsLimitInTheStateAndTheEvent) {
  rt::StateSnapshot s;
  s.mode = controller::Mode::kFault;
  s.fault_code = static_cast<std::uint16_t>(controller::FaultCode::kMarginStop);
  s.fault_detail.set_subject("leg2_I3");
  s.fault_detail.value = 0.183;
  s.fault_detail.limit = 0.2;
  s.simulated = true;
  s.hand_active = true;
  s.hand_force_N = {0, 0, -12.5};
  const json state = json::parse(encode_state_open(s) + state_suffix(0));
  EXPECT_EQ(test::message_violation(state), "");
  EXPECT_EQ(state["fault"]["subject"], "leg2_I3");
  EXPECT_EQ(state["fault"]["detail"], "leg 2 margin I3 0.183, stop level 0.200");
  EXPECT_EQ(state["fault"]["value"], 0.183);
  EXPECT_EQ(state["fault"]["limit"], 0.2);
  EXPECT_EQ(state["sim_hand"]["force"][2], -12.5);

  rt::Event e;
  e.kind = rt::EventKind::kFault;
  e.code = 12;
  e.actor = rt::Actor::kSystem;
  e.set_name("leg2_I3");
  e.new_value = 0.183;
  e.old_value = 0.2;
  const json event = json::parse(encode_event(e));
  EXPECT_EQ(test::message_violation(event), "");
  EXPECT_EQ(event["by"], "system");
  EXPECT_EQ(event["value"], 0.183);
  EXPECT_EQ(event["limit"], 0.2);
  rt::Event stop;  // as raise_fault() makes it: no value, no limit (NaN)
  stop.kind = rt::EventKind::kFault;
  stop.actor = rt::Actor::kViewer;
  stop.new_value = std::nan("");
  stop.old_value = std::nan("");
  EXPECT_EQ(json::parse(encode_event(stop))["by"], "viewer");
  EXPECT_FALSE(json::parse(encode_event(stop)).contains("value")) << "NaN: no value";
}

TEST(FaultDetail, EveryKindIsSaidInWords) {
  const auto words = [](controller::FaultCode code, const char* subject, double value,
                        double limit) {
    controller::FaultDetail d;
    d.set_subject(subject);
    d.value = value;
    d.limit = limit;
    std::array<char, 160> out{};
    controller::describe_fault(code, d, out);
    return std::string(out.data());
  };
  using controller::FaultCode;
  EXPECT_EQ(words(FaultCode::kMarginStop, "platform_inv_cond", 0.19, 0.2),
            "platform margin 0.190, stop level 0.200");
  EXPECT_EQ(words(FaultCode::kJointLimit, "theta_4", 1.7, 1.65),
            "motor 4 (leg 2, joint 1) at 1.700 rad (97.4 deg), limit 1.650 rad (94.5 deg)");
  EXPECT_EQ(words(FaultCode::kJointLimit, "leg3_rel", -0.9, -0.88),
            "leg 3 joints 2 - 3 at -0.900 rad (-51.6 deg), limit -0.880 rad");
  EXPECT_EQ(words(FaultCode::kVelocityLimit, "theta_dot_9", -9.5, -9.0),
            "motor 9 (leg 3, joint 3) at -9.50 rad/s, fault level -9.00 rad/s");
  EXPECT_EQ(words(FaultCode::kWorkspace, "p_z", 0.4012, 0.4),
            "platform z at 401.2 mm, fault level 400.0 mm");
  EXPECT_EQ(words(FaultCode::kTrackingError, "theta_2", 0.16, 0.15),
            "motor 2 (leg 1, joint 2) off its reference by 0.160 rad, limit 0.150 rad");
  EXPECT_EQ(words(FaultCode::kCollision, "external_torque_5", -0.65, 0.6),
            "motor 5 (leg 2, joint 2) external torque 0.65 N m, limit 0.60 N m");
  EXPECT_EQ(words(FaultCode::kDriveFault, "drive_7", NAN, NAN), "motor 7 (leg 3, joint 1)");
  EXPECT_EQ(words(FaultCode::kEstop, "viewer", NAN, NAN), "pressed by a viewer");
  EXPECT_EQ(words(FaultCode::kMarginStop, "", 0.1, 0.2), "") << "nothing known, nothing said";
}

TEST(SchemaChecker, ReportsWhatIsWrong) {
  const json schema = {
      {"type", "object"},
      {"required", {"a"}},
      {"properties",
       {{"a", {{"type", "array"}, {"items", {{"type", "integer"}}}, {"maxItems", 2}}}}}};
  EXPECT_EQ(test::schema_violation(schema, {{"a", {1, 2}}}), "");
  EXPECT_NE(test::schema_violation(schema, json::object()), "");
  EXPECT_NE(test::schema_violation(schema, {{"a", {1, 2, 3}}}), "");
  EXPECT_NE(test::schema_violation(schema, {{"a", {1.5}}}), "");
}

}  // namespace
}  // namespace krhr::server
