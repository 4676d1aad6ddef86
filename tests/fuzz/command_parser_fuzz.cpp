#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "control/controller/params.hpp"
#include "server/api/command_parser.hpp"
#include "server/api/messages.hpp"
#include "server/teach/program_rules.hpp"
#include "tests/fuzz/harness.hpp"

namespace krhr::fuzz {
namespace {

using nlohmann::json;

// The codes of protocol 1 (schema/ws/error.schema.json) the parser may answer with.
const std::set<std::string> kParserCodes = {"malformed", "too_large", "invalid", "unknown_command",
                                            "refused"};

void check_finite(double x, std::string_view what) {
  check(std::isfinite(x), std::string(what) + " is not finite");
}

void check_outcome(std::string_view text, const server::ParseOutcome& o,
                   const server::ParseContext& context) {
  if (!o.command) {
    check(kParserCodes.contains(o.error.code),
          "error code '" + o.error.code + "' not in protocol 1");
    check(!o.error.message.empty(), "error without a message");
    // The reply must be JSON whatever the input (it quotes names the client sent).
    const json reply = json::parse(server::encode_error(o.error), nullptr, false);
    check(!reply.is_discarded() && reply["code"] == o.error.code, "the error reply is not JSON");
    return;
  }
  const server::ParsedCommand& pc = *o.command;
  check(o.error.code.empty(), "a command and an error");
  const json message = json::parse(text);  // a valid command is valid JSON
  check(message.at("id").get<std::uint64_t>() == pc.id, "id not echoed");
  check(message.at("name") == pc.name, "name changed");
  const auto& c = pc.command;
  check_finite(c.value, "value");
  for (double v : c.vec)
    check_finite(v, "vec");
  for (double q : c.quat_wxyz)
    check_finite(q, "quat_wxyz");
  if (pc.target == server::ParsedCommand::Target::kController) {
    if (c.kind == controller::CommandKind::kSetParam) {
      check(
          controller::check_param(context.params, c.param, c.value) == controller::ParamCheck::kOk,
          "set_param accepted a value the controller refuses");
    }
    if (c.kind == controller::CommandKind::kGripper) {
      check(c.value >= context.grip_min_m && c.value <= context.grip_max_m,
            "gripper opening outside the geometry's range");
    }
    if (c.kind == controller::CommandKind::kSimHand ||
        c.kind == controller::CommandKind::kSimHandSpring ||
        c.kind == controller::CommandKind::kSimHandRelease) {
      check(context.simulated, "sim_hand accepted on real drives");
    }
  }
  const auto& t = pc.teach;
  if (t.dwell_s) check_finite(*t.dwell_s, "dwell");
  if (t.speed_m_s && *t.speed_m_s) check_finite(**t.speed_m_s, "speed");
  if (t.blend_m && *t.blend_m) check_finite(**t.blend_m, "blend");
  check(t.program_name.size() <= server::program_rules::kMaxNameBytes, "program name too long");
  // Names end up in acks and events, which are dumped strictly.
  (void)json(t.program_name).dump();
}

}  // namespace

// One WebSocket text message, against a simulated and a real station.
void command_parser(Input data) {
  const std::string_view text = as_text(data);
  const controller::ParamSet params = controller::default_params();
  for (bool simulated : {true, false}) {
    const server::ParseContext context{params, 0.0, 0.08, simulated};
    check_outcome(text, server::parse_command_text(text, context), context);
  }
}

}  // namespace krhr::fuzz
