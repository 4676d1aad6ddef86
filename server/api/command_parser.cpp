#include "server/api/command_parser.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <initializer_list>

#include "control/controller/mode.hpp"
#include "server/api/json_depth.hpp"
#include "server/teach/program_rules.hpp"

namespace krhr::server {
namespace {

using controller::CommandKind;
using nlohmann::json;

constexpr std::array<std::string_view, 25> kNames{
    "set_mode",      "reset_fault",     "estop",           "set_param",
    "gripper",       "sim_hand",        "take_control",    "jog",
    "heartbeat",     "record_waypoint", "update_waypoint", "delete_waypoint",
    "move_waypoint", "new_program",     "save_program",    "load_program",
    "play",          "pause",           "resume",          "stop",
    "step",          "set_speed",       "move_to_start",   "undo",
    "sim_fault"};

// The longest sim_fault spec accepted (the longest form with a long bus name fits easily).
constexpr std::size_t kMaxSimFaultSpecBytes = 200;

// Bounds of what a client may ask for; the controller clamps jog to its live limits.
constexpr double kMaxJogSpeed_m_s = 1.0;
constexpr double kMaxJogAngular_rad_s = 5.0;
constexpr double kMaxJogGripper_m_s = 0.2;
constexpr int kMaxWaypointIndex = 10000;

// Sim-hand bounds: generous for a person pushing the platform, small enough to keep the
// simulated dynamics integrable.
constexpr double kMaxHandForce_N = 500.0;
constexpr double kMaxHandTorque_Nm = 50.0;
constexpr double kMaxSpringOffset_m = 2.0;

std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string_view type_name(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::string:
      return "a string";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return "a number";
    default:
      return "something else";
  }
}

std::string joined(std::initializer_list<std::string_view> items) {
  std::string out;
  for (const auto item : items) {
    if (!out.empty()) out += ", ";
    out += item;
  }
  return out;
}

// Collects the first problem found; every check returns false once one is recorded.
class Checker {
 public:
  Checker(std::optional<std::uint64_t> id, std::string_view command) : command_(command) {
    error_.id = id;
  }

  bool fail(std::string code, std::string field, std::string message) {
    if (!failed_) {
      failed_ = true;
      error_.code = std::move(code);
      error_.field = std::move(field);
      error_.message = std::move(message);
    }
    return false;
  }
  bool invalid(std::string field, std::string message) {
    return fail("invalid", std::move(field), std::move(message));
  }

  // Only the listed keys may appear in `args`.
  bool only_keys(const json& args, std::initializer_list<std::string_view> allowed) {
    for (const auto& [key, value] : args.items()) {
      bool ok = false;
      for (const auto a : allowed)
        ok = ok || a == key;
      if (!ok) {
        return invalid("args." + key, "unknown argument '" + key + "' of " + std::string(command_) +
                                          (allowed.size() == 0 ? "; it takes no arguments"
                                                               : "; allowed: " + joined(allowed)));
      }
    }
    return true;
  }

  bool number(const json& j, const std::string& field, double& out) {
    if (!j.is_number()) {
      return invalid(field, field + " must be a number, not " + std::string(type_name(j)));
    }
    out = j.get<double>();
    if (!std::isfinite(out)) return invalid(field, field + " must be finite");
    return true;
  }

  bool vector(const json& j, const std::string& field, std::size_t n, double* out, double bound,
              std::string_view unit) {
    if (!j.is_array() || j.size() != n) {
      return invalid(field, field + " must be an array of " + std::to_string(n) + " numbers");
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::string item = field + "[" + std::to_string(i) + "]";
      if (!number(j[i], item, out[i])) return false;
      if (bound > 0 && std::abs(out[i]) > bound) {
        return invalid(item, item + " must be in [" + number_text(-bound) + ", " +
                                 number_text(bound) + "] " + std::string(unit));
      }
    }
    return true;
  }

  bool integer(const json& j, const std::string& field, int lo, int hi, int& out) {
    double v = 0;
    if (!number(j, field, v)) return false;
    if (v != std::floor(v) || v < lo || v > hi) {
      return invalid(field, field + " must be an integer in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
    }
    out = static_cast<int>(v);
    return true;
  }

  // A number in [lo, hi] (lo excluded when `open_low`).
  bool bounded(const json& j, const std::string& field, double lo, double hi, bool open_low,
               std::string_view unit, double& out) {
    if (!number(j, field, out)) return false;
    if (out < lo || out > hi || (open_low && out == lo)) {
      return invalid(field, field + " must be in " + std::string(open_low ? "(" : "[") +
                                number_text(lo) + ", " + number_text(hi) + "] " +
                                std::string(unit));
    }
    return true;
  }

  [[nodiscard]] bool failed() const noexcept { return failed_; }
  [[nodiscard]] const ErrorReply& error() const noexcept { return error_; }

 private:
  std::string_view command_;
  ErrorReply error_;
  bool failed_ = false;
};

ParseOutcome failure(const Checker& c, bool malformed = false) {
  ParseOutcome out;
  out.error = c.error();
  out.malformed = malformed;
  return out;
}

bool is_motion_or_teach(std::string_view name) {
  static constexpr std::array<std::string_view, 17> kNamesHere{"jog",
                                                               "heartbeat",
                                                               "record_waypoint",
                                                               "update_waypoint",
                                                               "delete_waypoint",
                                                               "move_waypoint",
                                                               "new_program",
                                                               "save_program",
                                                               "load_program",
                                                               "play",
                                                               "pause",
                                                               "resume",
                                                               "stop",
                                                               "step",
                                                               "set_speed",
                                                               "move_to_start",
                                                               "undo"};
  for (const auto n : kNamesHere) {
    if (n == name) return true;
  }
  return false;
}

// An optional waypoint property: absent, null (`nullable`: cleared) or a number in range.
bool optional_property(Checker& k, const json& args, const char* key, double lo, double hi,
                       bool open_low, std::string_view unit, bool nullable,
                       std::optional<std::optional<double>>& out) {
  const auto it = args.find(key);
  if (it == args.end()) return true;
  if (it->is_null()) {
    if (!nullable)
      return k.invalid(std::string("args.") + key,
                       std::string("args.") + key + " must be a number");
    out = std::optional<double>{};
    return true;
  }
  double v = 0;
  if (!k.bounded(*it, std::string("args.") + key, lo, hi, open_low, unit, v)) return false;
  out = std::optional<double>{v};
  return true;
}

bool program_name(Checker& k, const json& args, std::string& out) {
  const auto it = args.find("name");
  if (it == args.end() || !it->is_string()) {
    return k.invalid("args.name", "args.name must be a string: the program's name");
  }
  out = it->get<std::string>();
  if (auto problem = program_rules::name_problem("args.name", out)) {
    return k.invalid("args.name", *problem);
  }
  return true;
}

bool parse_motion_or_teach(Checker& k, const std::string& name, const json& args,
                           ParsedCommand& out) {
  controller::Command& cmd = out.command;
  TeachArgs& t = out.teach;
  const auto optional_index = [&](const char* key, std::optional<int>& into) {
    const auto it = args.find(key);
    if (it == args.end()) return true;
    int v = 0;
    if (!k.integer(*it, std::string("args.") + key, 0, kMaxWaypointIndex, v)) return false;
    into = v;
    return true;
  };
  const auto required_index = [&](const char* key, std::optional<int>& into) {
    if (!args.contains(key)) {
      return k.invalid(std::string("args.") + key,
                       std::string("args.") + key + " is required (a waypoint index)");
    }
    return optional_index(key, into);
  };
  if (name == "jog") {
    if (!k.only_keys(args, {"linear", "angular", "frame", "gripper"})) return false;
    if (args.contains("linear") &&
        !k.vector(args["linear"], "args.linear", 3, cmd.vec.data(), kMaxJogSpeed_m_s, "m/s")) {
      return false;
    }
    if (args.contains("angular") && !k.vector(args["angular"], "args.angular", 3,
                                              cmd.vec.data() + 3, kMaxJogAngular_rad_s, "rad/s")) {
      return false;
    }
    if (const auto f = args.find("frame"); f != args.end()) {
      if (!f->is_string() || (*f != "base" && *f != "platform")) {
        return k.invalid("args.frame", "args.frame must be \"base\" or \"platform\"");
      }
      if (*f == "platform") cmd.flags |= controller::kJogPlatformFrame;
    }
    if (const auto g = args.find("gripper"); g != args.end()) {
      if (!k.bounded(*g, "args.gripper", -kMaxJogGripper_m_s, kMaxJogGripper_m_s, false, "m/s",
                     cmd.value)) {
        return false;
      }
    }
    cmd.kind = CommandKind::kJog;
    return true;
  }
  if (name == "heartbeat" || name == "pause" || name == "resume" || name == "stop") {
    if (!k.only_keys(args, {})) return false;
    cmd.kind = name == "heartbeat" ? CommandKind::kHeartbeat
               : name == "pause"   ? CommandKind::kPause
               : name == "resume"  ? CommandKind::kResume
                                   : CommandKind::kStopMotion;
    return true;
  }
  if (name == "set_speed") {
    if (!k.only_keys(args, {"scale"})) return false;
    if (!args.contains("scale")) return k.invalid("args.scale", "args.scale is required (0..1)");
    if (!k.bounded(args["scale"], "args.scale", 0, 1, false, "", cmd.value)) return false;
    cmd.kind = CommandKind::kSetSpeed;
    return true;
  }
  out.target = ParsedCommand::Target::kTeach;
  if (name == "record_waypoint" || name == "update_waypoint") {
    const bool update = name == "update_waypoint";
    if (!k.only_keys(args, {"index", "dwell", "speed", "blend"})) return false;
    if (!(update ? required_index("index", t.index) : optional_index("index", t.index))) {
      return false;
    }
    std::optional<std::optional<double>> dwell;
    if (!optional_property(k, args, "dwell", 0, program_rules::kMaxDwell_s, false, "s", false,
                           dwell) ||
        !optional_property(k, args, "speed", 0, program_rules::kMaxSpeed_m_s, true, "m/s", true,
                           t.speed_m_s) ||
        !optional_property(k, args, "blend", 0, program_rules::kMaxBlend_m, false, "m", true,
                           t.blend_m)) {
      return false;
    }
    if (dwell) t.dwell_s = **dwell;
    return true;
  }
  if (name == "delete_waypoint") {
    return k.only_keys(args, {"index"}) && required_index("index", t.index);
  }
  if (name == "move_waypoint") {
    return k.only_keys(args, {"from", "to"}) && required_index("from", t.from) &&
           required_index("to", t.to);
  }
  if (name == "save_program" || name == "load_program") {
    return k.only_keys(args, {"name"}) && program_name(k, args, t.program_name);
  }
  if (name == "play") return k.only_keys(args, {"from"}) && optional_index("from", t.from);
  if (name == "move_to_start") {
    return k.only_keys(args, {"index"}) && optional_index("index", t.index);
  }
  return k.only_keys(args, {});  // new_program, step, undo
}

}  // namespace

std::span<const std::string_view> known_command_names() noexcept {
  return kNames;
}

std::optional<ErrorReply> check_param_value(const controller::ParamSet& current,
                                            controller::ParamId id, const json& value_json,
                                            std::string_view field_name) {
  const std::string field(field_name);
  const controller::ParamInfo& info = controller::param_info(id);
  Checker c(std::nullopt, "set_param");
  double value = 0;
  if (!c.number(value_json, field, value)) return c.error();
  const std::string range = "[" + number_text(info.min) + ", " + number_text(info.max) + "]" +
                            (info.unit.empty() ? "" : " " + std::string(info.unit));
  switch (controller::check_param(current, id, value)) {
    case controller::ParamCheck::kOk:
      return std::nullopt;
    case controller::ParamCheck::kNotFinite:
    case controller::ParamCheck::kOutOfRange:
      c.invalid(field, std::string(info.name) + " must be in " + range);
      break;
    case controller::ParamCheck::kNotAnInteger:
      c.invalid(field, std::string(info.name) + " must be 0 or 1");
      break;
    case controller::ParamCheck::kInconsistent: {
      using controller::ParamId;
      std::string rule;
      switch (id) {
        case ParamId::kMarginStop:
          rule = "below margin_warn = " + number_text(current[ParamId::kMarginWarn]);
          break;
        case ParamId::kMarginWarn:
          rule = "above margin_stop = " + number_text(current[ParamId::kMarginStop]);
          break;
        case ParamId::kContactTorque:
          rule = "below collision_torque = " + number_text(current[ParamId::kCollisionTorque]);
          break;
        default:
          rule = "above contact_torque = " + number_text(current[ParamId::kContactTorque]);
          break;
      }
      c.invalid(field, std::string(info.name) + " must be in " + range + " and " + rule);
      break;
    }
  }
  return c.error();
}

ParseOutcome parse_command_text(std::string_view text, const ParseContext& context) {
  Checker c(std::nullopt, "");
  if (text.size() > kMaxMessageBytes) {
    c.fail("too_large", "",
           "message of " + std::to_string(text.size()) + " bytes; at most " +
               std::to_string(kMaxMessageBytes) + " bytes are accepted");
    return failure(c, true);
  }
  if (json_nesting_depth(text, kMaxJsonDepth + 1) > kMaxJsonDepth) {
    c.fail("malformed", "", "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    return failure(c, true);
  }
  const json message = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (message.is_discarded()) {
    c.fail("malformed", "", "not valid JSON");
    return failure(c, true);
  }
  return parse_command(message, context);
}

ParseOutcome parse_command(const json& message, const ParseContext& context) {
  Checker envelope(std::nullopt, "");
  if (!message.is_object()) {
    envelope.fail("malformed", "",
                  "a message must be a JSON object, not " + std::string(type_name(message)));
    return failure(envelope, true);
  }
  std::optional<std::uint64_t> id;
  if (const auto it = message.find("id"); it != message.end() && it->is_number_unsigned()) {
    id = it->get<std::uint64_t>();
  } else if (it != message.end() && it->is_number_integer() && it->get<std::int64_t>() >= 0) {
    id = static_cast<std::uint64_t>(it->get<std::int64_t>());
  }
  Checker c(id, "");
  const auto type = message.find("type");
  if (type == message.end() || !type->is_string()) {
    c.fail("malformed", "type", "every message needs \"type\": \"command\"");
    return failure(c, true);
  }
  if (*type != "command") {
    c.fail(
        "malformed", "type",
        "unknown message type '" + type->get<std::string>() + "'; clients send only \"command\"");
    return failure(c, true);
  }
  if (!id) {
    c.invalid("id", "id must be a non-negative integer (it is echoed in the ack or error)");
    return failure(c);
  }
  for (const auto& [key, value] : message.items()) {
    if (key != "type" && key != "id" && key != "name" && key != "args") {
      c.invalid(key, "unknown field '" + key + "'; a command has type, id, name, args");
      return failure(c);
    }
  }
  const auto name_it = message.find("name");
  if (name_it == message.end() || !name_it->is_string()) {
    c.invalid("name", "name must be a string: one of the command names");
    return failure(c);
  }
  const std::string name = name_it->get<std::string>();
  bool known = false;
  for (const auto n : known_command_names())
    known = known || n == name;
  if (!known) {
    std::string all;
    for (const auto n : known_command_names())
      all += (all.empty() ? "" : ", ") + std::string(n);
    c.fail("unknown_command", "name", "unknown command '" + name + "'; known: " + all);
    return failure(c);
  }
  static const json kNoArgs = json::object();
  const auto args_it = message.find("args");
  if (args_it != message.end() && !args_it->is_object()) {
    c.invalid("args", "args must be an object, not " + std::string(type_name(*args_it)));
    return failure(c);
  }
  const json& args = args_it == message.end() ? kNoArgs : *args_it;
  Checker k(id, name);
  auto fail_with = [&](Checker& checker) { return failure(checker); };

  ParsedCommand out;
  out.id = *id;
  out.name = name;
  controller::Command& cmd = out.command;

  if (is_motion_or_teach(name)) {
    if (!parse_motion_or_teach(k, name, args, out)) return fail_with(k);
  } else if (name == "set_mode") {
    if (!k.only_keys(args, {"mode"})) return fail_with(k);
    const auto m = args.find("mode");
    std::string modes;
    for (const auto mode : controller::kAllModes) {
      modes += (modes.empty() ? "" : ", ") + std::string(controller::to_string(mode));
    }
    if (m == args.end() || !m->is_string()) {
      k.invalid("args.mode", "args.mode must be a string, one of " + modes);
      return fail_with(k);
    }
    const auto mode = controller::mode_from_string(m->get<std::string>());
    if (!mode) {
      k.invalid("args.mode", "unknown mode '" + m->get<std::string>() + "'; one of " + modes);
      return fail_with(k);
    }
    cmd.kind = CommandKind::kSetMode;
    cmd.mode = *mode;
  } else if (name == "reset_fault" || name == "estop" || name == "take_control") {
    if (!k.only_keys(args, {})) return fail_with(k);
    if (name == "take_control") {
      out.target = ParsedCommand::Target::kTakeControl;
    } else {
      cmd.kind = name == "estop" ? CommandKind::kEstop : CommandKind::kResetFault;
    }
  } else if (name == "set_param") {
    if (!k.only_keys(args, {"name", "value"})) return fail_with(k);
    const auto p = args.find("name");
    if (p == args.end() || !p->is_string()) {
      k.invalid("args.name", "args.name must be a string: a parameter name (see hello.params)");
      return fail_with(k);
    }
    const auto param = controller::param_from_name(p->get<std::string>());
    if (!param) {
      k.invalid("args.name",
                "unknown parameter '" + p->get<std::string>() + "' (see hello.params)");
      return fail_with(k);
    }
    const auto v = args.find("value");
    if (v == args.end()) {
      k.invalid("args.value", "args.value is required (a number)");
      return fail_with(k);
    }
    if (auto error = check_param_value(context.params, *param, *v, "args.value")) {
      error->id = id;
      ParseOutcome o;
      o.error = std::move(*error);
      return o;
    }
    cmd.kind = CommandKind::kSetParam;
    cmd.param = *param;
    cmd.value = v->get<double>();
  } else if (name == "gripper") {
    if (!k.only_keys(args, {"opening", "action"})) return fail_with(k);
    const auto opening = args.find("opening");
    const auto action = args.find("action");
    if ((opening == args.end()) == (action == args.end())) {
      k.invalid("args", "gripper takes either args.opening (m) or args.action (open, close)");
      return fail_with(k);
    }
    double value = 0;
    if (opening != args.end()) {
      if (!k.number(*opening, "args.opening", value)) return fail_with(k);
      if (value < context.grip_min_m || value > context.grip_max_m) {
        k.invalid("args.opening", "args.opening must be in [" + number_text(context.grip_min_m) +
                                      ", " + number_text(context.grip_max_m) + "] m");
        return fail_with(k);
      }
    } else if (action->is_string() && (*action == "open" || *action == "close")) {
      value = *action == "open" ? context.grip_max_m : context.grip_min_m;
    } else {
      k.invalid("args.action", "args.action must be \"open\" or \"close\"");
      return fail_with(k);
    }
    cmd.kind = CommandKind::kGripper;
    cmd.value = value;
  } else if (name == "sim_fault") {
    if (!context.simulated) {
      k.fail("refused", "name",
             "sim_fault exists only in simulation: this station runs real drives (--can), "
             "no fault is injected into them");
      return fail_with(k);
    }
    if (!k.only_keys(args, {"spec"})) return fail_with(k);
    const auto spec = args.find("spec");
    if (spec == args.end() || !spec->is_string() || spec->get<std::string>().empty() ||
        spec->get<std::string>().size() > kMaxSimFaultSpecBytes) {
      k.invalid("args.spec",
                "args.spec must be a fault spec of 1.." + std::to_string(kMaxSimFaultSpecBytes) +
                    " bytes, one of: drive:<bus>:<node>:emcy[@t], silent:<bus>:<node>[@t], "
                    "busoff:<bus>[@t], encoder_noise[:<bus>:<node>][@t], "
                    "torque_saturation[:<bus>:<node>][@t]");
      return fail_with(k);
    }
    out.target = ParsedCommand::Target::kSimFault;
    out.sim_fault_spec = spec->get<std::string>();
  } else if (name == "sim_hand") {
    if (!context.simulated) {
      k.fail("refused", "name", "sim_hand exists only in simulation");
      return fail_with(k);
    }
    if (!k.only_keys(args, {"force", "torque", "spring_to", "release"})) return fail_with(k);
    const bool wrench = args.contains("force") || args.contains("torque");
    const bool spring = args.contains("spring_to");
    const bool release = args.contains("release");
    if (static_cast<int>(wrench) + static_cast<int>(spring) + static_cast<int>(release) != 1) {
      k.invalid("args", "sim_hand takes one of {force, torque}, {spring_to} or {release: true}");
      return fail_with(k);
    }
    if (wrench) {
      if (!args.contains("force") || !args.contains("torque")) {
        k.invalid(args.contains("force") ? "args.torque" : "args.force",
                  "sim_hand needs both args.force [3] N and args.torque [3] N m");
        return fail_with(k);
      }
      if (!k.vector(args["force"], "args.force", 3, cmd.vec.data(), kMaxHandForce_N, "N") ||
          !k.vector(args["torque"], "args.torque", 3, cmd.vec.data() + 3, kMaxHandTorque_Nm,
                    "N m")) {
        return fail_with(k);
      }
      cmd.kind = CommandKind::kSimHand;
    } else if (spring) {
      const json& target = args["spring_to"];
      if (!target.is_object()) {
        k.invalid("args.spring_to", "args.spring_to must be an object {p: [3] m, quat_wxyz: [4]}");
        return fail_with(k);
      }
      for (const auto& [key, value] : target.items()) {
        if (key != "p" && key != "quat_wxyz") {
          k.invalid("args.spring_to." + key, "unknown argument; allowed: p, quat_wxyz");
          return fail_with(k);
        }
      }
      if (!target.contains("p") || !target.contains("quat_wxyz")) {
        k.invalid(target.contains("p") ? "args.spring_to.quat_wxyz" : "args.spring_to.p",
                  "args.spring_to needs p [3] m and quat_wxyz [4]");
        return fail_with(k);
      }
      if (!k.vector(target["p"], "args.spring_to.p", 3, cmd.vec.data(), kMaxSpringOffset_m, "m") ||
          !k.vector(target["quat_wxyz"], "args.spring_to.quat_wxyz", 4, cmd.quat_wxyz.data(), 0,
                    "")) {
        return fail_with(k);
      }
      const auto& q = cmd.quat_wxyz;
      const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (norm < 0.5 || norm > 2.0) {
        k.invalid(
            "args.spring_to.quat_wxyz",
            "args.spring_to.quat_wxyz must be a unit quaternion (norm " + number_text(norm) + ")");
        return fail_with(k);
      }
      cmd.kind = CommandKind::kSimHandSpring;
    } else {
      if (args["release"] != true) {
        k.invalid("args.release", "args.release must be true");
        return fail_with(k);
      }
      cmd.kind = CommandKind::kSimHandRelease;
    }
  }
  ParseOutcome o;
  o.command = std::move(out);
  return o;
}

}  // namespace krhr::server
