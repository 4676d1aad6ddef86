#include "server/api/messages.hpp"

#include <gtest/gtest.h>

#include "control/config/robot_config.hpp"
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
  EXPECT_EQ(state["fault"]["text"], "stop requested by the operator");
  EXPECT_EQ(state["bus_load"].size(), 3U);
  EXPECT_EQ(state["drives"][0]["state"], "not ready to switch on");
}

TEST(Messages, HelloCarriesGeometryParamsAndModes) {
  const json hello =
      json::parse(encode_hello("viewer", config::geometry_to_json(kin::default_geometry()),
                               controller::default_params(), true));
  EXPECT_EQ(test::message_violation(hello), "");
  EXPECT_EQ(hello["params"].size(), controller::kParamCount);
  EXPECT_EQ(hello["modes"][5], "fault");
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
