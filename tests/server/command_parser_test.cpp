#include "server/api/command_parser.hpp"

#include <gtest/gtest.h>

#include "tests/server/json_schema_check.hpp"

namespace krhr::server {
namespace {

using nlohmann::json;

class CommandParser : public ::testing::Test {
 protected:
  ParseOutcome parse(const json& message) { return parse_command(message, context); }
  ParseOutcome command(const std::string& name, json args = json::object()) {
    return parse({{"type", "command"}, {"id", 3}, {"name", name}, {"args", args}});
  }
  controller::ParamSet params = controller::default_params();
  ParseContext context{params, 0.01, 0.08, true};
};

TEST_F(CommandParser, TurnsSetParamIntoAControllerCommand) {
  const auto o = command("set_param", {{"name", "torque_limit"}, {"value", 0.8}});
  ASSERT_TRUE(o.command) << o.error.message;
  EXPECT_EQ(o.command->id, 3U);
  EXPECT_EQ(o.command->command.kind, controller::CommandKind::kSetParam);
  EXPECT_EQ(o.command->command.param, controller::ParamId::kTorqueLimit);
  EXPECT_DOUBLE_EQ(o.command->command.value, 0.8);
}

TEST_F(CommandParser, RefusesAnOutOfRangeParameterNamingTheFieldAndTheRange) {
  const auto o = command("set_param", {{"name", "torque_limit"}, {"value", 2.0}});
  ASSERT_FALSE(o.command);
  EXPECT_EQ(o.error.id, 3U);
  EXPECT_EQ(o.error.field, "args.value");
  EXPECT_EQ(o.error.message, "torque_limit must be in [0, 1.03] N m");
  EXPECT_EQ(o.error.code, "invalid");
  EXPECT_EQ(test::message_violation(json::parse(encode_error(o.error))), "");
}

TEST_F(CommandParser, RefusesWrongTypesNamingTheField) {
  EXPECT_EQ(command("set_param", {{"name", "torque_limit"}, {"value", "0.8"}}).error.field,
            "args.value");
  EXPECT_EQ(command("set_param", {{"name", "torque_limit"}, {"value", true}}).error.field,
            "args.value");
  EXPECT_EQ(command("set_param", {{"name", 5}, {"value", 1}}).error.field, "args.name");
  EXPECT_EQ(command("set_param", {{"name", "nope"}, {"value", 1}}).error.field, "args.name");
  EXPECT_EQ(command("set_mode", {{"mode", 1}}).error.field, "args.mode");
  EXPECT_EQ(command("set_mode", {{"mode", "fly"}}).error.field, "args.mode");
  EXPECT_EQ(command("gripper", {{"opening", 0.5}}).error.field, "args.opening");
  EXPECT_EQ(command("gripper", {{"action", "wave"}}).error.field, "args.action");
  EXPECT_EQ(command("sim_hand", {{"force", {1, 2}}, {"torque", {0, 0, 0}}}).error.field,
            "args.force");
  EXPECT_EQ(command("sim_hand", {{"force", {1, 2, "x"}}, {"torque", {0, 0, 0}}}).error.field,
            "args.force[2]");
  EXPECT_EQ(command("estop", {{"now", true}}).error.field, "args.now");
}

TEST_F(CommandParser, ChecksTheMarginPartnersAgainstTheCurrentValues) {
  const auto o = command("set_param", {{"name", "margin_stop"}, {"value", 0.5}});
  ASSERT_FALSE(o.command);
  EXPECT_NE(o.error.message.find("below margin_warn = 0.3"), std::string::npos) << o.error.message;
}

TEST_F(CommandParser, MapsGripperActionsToTheOpeningLimits) {
  EXPECT_DOUBLE_EQ(command("gripper", {{"action", "open"}}).command->command.value, 0.08);
  EXPECT_DOUBLE_EQ(command("gripper", {{"action", "close"}}).command->command.value, 0.01);
  EXPECT_DOUBLE_EQ(command("gripper", {{"opening", 0.05}}).command->command.value, 0.05);
}

TEST_F(CommandParser, ReadsTheThreeFormsOfSimHand) {
  auto w = command("sim_hand", {{"force", {1, 2, 3}}, {"torque", {0.1, 0.2, 0.3}}});
  ASSERT_TRUE(w.command) << w.error.message;
  EXPECT_EQ(w.command->command.kind, controller::CommandKind::kSimHand);
  EXPECT_DOUBLE_EQ(w.command->command.vec[5], 0.3);
  auto s = command("sim_hand", {{"spring_to", {{"p", {0, 0, 0.3}}, {"quat_wxyz", {1, 0, 0, 0}}}}});
  ASSERT_TRUE(s.command) << s.error.message;
  EXPECT_EQ(s.command->command.kind, controller::CommandKind::kSimHandSpring);
  EXPECT_DOUBLE_EQ(s.command->command.vec[2], 0.3);
  auto r = command("sim_hand", {{"release", true}});
  ASSERT_TRUE(r.command);
  EXPECT_EQ(r.command->command.kind, controller::CommandKind::kSimHandRelease);
  context.simulated = false;
  EXPECT_EQ(command("sim_hand", {{"release", true}}).error.code, "refused");
}

TEST_F(CommandParser, AnswersNotYetImplementedCommandsPrecisely) {
  const auto o = command("jog");
  EXPECT_EQ(o.error.code, "not_available");
  EXPECT_EQ(o.error.field, "name");
  EXPECT_EQ(o.error.message, "not available yet: jog");
  EXPECT_EQ(command("fly").error.code, "unknown_command");
}

TEST_F(CommandParser, TakeControlIsForTheServer) {
  const auto o = command("take_control");
  ASSERT_TRUE(o.command);
  EXPECT_EQ(o.command->target, ParsedCommand::Target::kTakeControl);
}

TEST_F(CommandParser, RejectsMalformedEnvelopes) {
  EXPECT_TRUE(parse_command_text("{nope", context).malformed);
  EXPECT_TRUE(parse_command_text("[1,2]", context).malformed);
  EXPECT_TRUE(parse_command_text(R"({"type":"hello"})", context).malformed);
  EXPECT_TRUE(parse_command_text(std::string(100000, '['), context).malformed);
  EXPECT_EQ(parse_command_text(std::string(kMaxMessageBytes + 1, ' '), context).error.code,
            "too_large");
  const auto no_id = parse_command_text(R"({"type":"command","name":"estop"})", context);
  EXPECT_EQ(no_id.error.field, "id");
  EXPECT_FALSE(no_id.error.id);
  EXPECT_EQ(parse_command_text(R"({"type":"command","id":-1,"name":"estop"})", context).error.field,
            "id");
  EXPECT_EQ(
      parse_command_text(R"({"type":"command","id":1,"name":"estop","x":1})", context).error.field,
      "x");
  EXPECT_EQ(parse_command_text(R"({"type":"command","id":1,"name":"estop","args":[]})", context)
                .error.field,
            "args");
}

}  // namespace
}  // namespace krhr::server
