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

TEST_F(CommandParser, TurnsJogIntoAControllerCommand) {
  const auto o = command("jog", {{"linear", {0.01, 0, -0.02}},
                                 {"angular", {0, 0.1, 0}},
                                 {"frame", "platform"},
                                 {"gripper", -0.01}});
  ASSERT_TRUE(o.command) << o.error.message;
  const auto& c = o.command->command;
  EXPECT_EQ(c.kind, controller::CommandKind::kJog);
  EXPECT_DOUBLE_EQ(c.vec[2], -0.02);
  EXPECT_DOUBLE_EQ(c.vec[4], 0.1);
  EXPECT_DOUBLE_EQ(c.value, -0.01);
  EXPECT_EQ(c.flags & controller::kJogPlatformFrame, controller::kJogPlatformFrame);
  EXPECT_EQ(command("jog").command->command.kind, controller::CommandKind::kJog);  // all zero
}

TEST_F(CommandParser, RefusesBadJogArgumentsNamingTheField) {
  EXPECT_EQ(command("jog", {{"linear", {0.01, 0}}}).error.field, "args.linear");
  EXPECT_EQ(command("jog", {{"linear", {5, 0, 0}}}).error.field, "args.linear[0]");
  EXPECT_EQ(command("jog", {{"angular", {0, "x", 0}}}).error.field, "args.angular[1]");
  EXPECT_EQ(command("jog", {{"frame", "tool"}}).error.field, "args.frame");
  EXPECT_EQ(command("jog", {{"gripper", 1.0}}).error.field, "args.gripper");
  EXPECT_EQ(command("jog", {{"speed", 1.0}}).error.field, "args.speed");
}

TEST_F(CommandParser, MotionCommandsGoToTheController) {
  using controller::CommandKind;
  EXPECT_EQ(command("heartbeat").command->command.kind, CommandKind::kHeartbeat);
  EXPECT_EQ(command("pause").command->command.kind, CommandKind::kPause);
  EXPECT_EQ(command("resume").command->command.kind, CommandKind::kResume);
  EXPECT_EQ(command("stop").command->command.kind, CommandKind::kStopMotion);
  const auto speed = command("set_speed", {{"scale", 0.5}});
  ASSERT_TRUE(speed.command);
  EXPECT_EQ(speed.command->command.kind, CommandKind::kSetSpeed);
  EXPECT_DOUBLE_EQ(speed.command->command.value, 0.5);
  EXPECT_EQ(command("set_speed", {{"scale", 1.5}}).error.message, "args.scale must be in [0, 1] ");
  EXPECT_EQ(command("set_speed").error.field, "args.scale");
  EXPECT_EQ(command("pause", {{"now", true}}).error.field, "args.now");
}

TEST_F(CommandParser, TeachCommandsGoToTheTeachSessionWithTypedArguments) {
  const auto rec = command("record_waypoint", {{"dwell", 0.5}, {"speed", 0.02}});
  ASSERT_TRUE(rec.command) << rec.error.message;
  EXPECT_EQ(rec.command->target, ParsedCommand::Target::kTeach);
  EXPECT_DOUBLE_EQ(*rec.command->teach.dwell_s, 0.5);
  EXPECT_DOUBLE_EQ(**rec.command->teach.speed_m_s, 0.02);
  EXPECT_FALSE(rec.command->teach.blend_m);
  const auto clear = command("update_waypoint", {{"index", 2}, {"speed", nullptr}});
  ASSERT_TRUE(clear.command) << clear.error.message;
  EXPECT_EQ(*clear.command->teach.index, 2);
  ASSERT_TRUE(clear.command->teach.speed_m_s);
  EXPECT_FALSE(*clear.command->teach.speed_m_s);  // present, null: cleared
  const auto mv = command("move_waypoint", {{"from", 0}, {"to", 3}});
  ASSERT_TRUE(mv.command);
  EXPECT_EQ(*mv.command->teach.from, 0);
  EXPECT_EQ(*mv.command->teach.to, 3);
  EXPECT_EQ(command("save_program", {{"name", "pick"}}).command->teach.program_name, "pick");
  EXPECT_FALSE(command("play").command->teach.from);
  EXPECT_EQ(*command("play", {{"from", 1}}).command->teach.from, 1);
  EXPECT_EQ(command("step").command->target, ParsedCommand::Target::kTeach);
  EXPECT_EQ(command("new_program").command->target, ParsedCommand::Target::kTeach);
}

TEST_F(CommandParser, RefusesBadTeachArgumentsNamingTheField) {
  EXPECT_EQ(command("record_waypoint", {{"dwell", -1}}).error.field, "args.dwell");
  EXPECT_EQ(command("record_waypoint", {{"speed", 0}}).error.field, "args.speed");
  EXPECT_EQ(command("record_waypoint", {{"blend", 2}}).error.field, "args.blend");
  EXPECT_EQ(command("update_waypoint", {{"dwell", 1}}).error.field, "args.index");
  EXPECT_EQ(command("delete_waypoint", {{"index", 1.5}}).error.field, "args.index");
  EXPECT_EQ(command("delete_waypoint", {{"index", -1}}).error.field, "args.index");
  EXPECT_EQ(command("move_waypoint", {{"from", 1}}).error.field, "args.to");
  EXPECT_EQ(command("save_program", {{"name", ""}}).error.field, "args.name");
  EXPECT_EQ(command("save_program", {{"name", std::string(65, 'x')}}).error.field, "args.name");
  EXPECT_EQ(command("load_program", {{"name", 3}}).error.field, "args.name");
  EXPECT_EQ(command("play", {{"from", "first"}}).error.field, "args.from");
  EXPECT_EQ(command("step", {{"n", 1}}).error.field, "args.n");
  const auto e = command("delete_waypoint", {{"index", 1.5}}).error;
  EXPECT_EQ(e.message, "args.index must be an integer in [0, 10000]");
  EXPECT_EQ(test::message_violation(json::parse(encode_error(e))), "");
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
