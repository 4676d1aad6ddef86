#include "server/api/messages.hpp"

#include "control/controller/trajectory/path_runner.hpp"

#include <array>
#include <cmath>

#include "control/canopen/cia402_state.hpp"
#include "control/controller/fault_code.hpp"
#include "control/controller/mode.hpp"

namespace krhr::server {
namespace {

using nlohmann::json;

json vec3(const rt::Vec3& v) {
  return json::array({v[0], v[1], v[2]});
}

template <std::size_t N>
json array_of(const std::array<double, N>& a) {
  json out = json::array();
  for (const double x : a)
    out.push_back(x);
  return out;
}

}  // namespace

json param_json(const controller::ParamInfo& info, double value, double default_value) {
  return {{"name", info.name},
          {"value", value},
          {"default", default_value},
          {"min", info.min},
          {"max", info.max},
          {"unit", info.unit},
          {"description", info.description},
          {"safety", info.safety_relevant}};
}

json params_json(const controller::ParamSet& values, const controller::ParamSet& defaults) {
  json out = json::array();
  for (const controller::ParamInfo& info : controller::param_table()) {
    out.push_back(param_json(info, values[info.id], defaults[info.id]));
  }
  return out;
}

std::string encode_hello(std::string_view role, const json& robot,
                         const controller::ParamSet& params, const controller::ParamSet& defaults,
                         bool simulated, const json& sim, std::string_view lease_key) {
  json modes = json::array();
  for (const controller::Mode m : controller::kAllModes)
    modes.push_back(controller::to_string(m));
  const json hello = {{"type", "hello"},
                      {"protocol", kProtocolVersion},
                      {"role", role},
                      {"robot", robot},
                      {"params", params_json(params, defaults)},
                      {"modes", modes},
                      {"simulated", simulated},
                      {"version", KRHR_VERSION},
                      {"lease", lease_key.empty() ? json(nullptr) : json(lease_key)}};
  if (simulated && !sim.is_null()) {
    json with_sim = hello;
    with_sim["sim"] = sim;
    return with_sim.dump();
  }
  return hello.dump();
}

json pose_json(const rt::StateSnapshot& s) {
  return {{"p", vec3(s.p)}, {"quat_wxyz", array_of(s.quat_wxyz)}};
}

json timing_json(const rt::TimingSnapshot& t) {
  return {{"rate_hz", t.rate_hz},
          {"latency_us", {{"p99", t.latency_p99_us}, {"max", t.latency_max_us}}},
          {"compute_us", {{"mean", t.compute_mean_us}, {"max", t.compute_max_us}}},
          {"overruns", t.overruns}};
}

json drives_json(const rt::StateSnapshot& s) {
  json out = json::array();
  for (const rt::DriveSnapshot& d : s.drives) {
    out.push_back({{"state", canopen::to_string(static_cast<canopen::Cia402State>(d.state))},
                   {"fresh", d.fresh},
                   {"fault", d.fault}});
  }
  return out;
}

json fault_json(const rt::StateSnapshot& s) {
  const auto code = static_cast<controller::FaultCode>(s.fault_code);
  json out = {{"code", s.fault_code}, {"text", controller::to_string(code)}};
  const controller::FaultDetail& d = s.fault_detail;
  if (!d.known()) return out;
  std::array<char, 160> words{};
  if (controller::describe_fault(code, d, words) > 0) out["detail"] = words.data();
  out["subject"] = d.subject_view();
  if (std::isfinite(d.value)) out["value"] = d.value;
  if (std::isfinite(d.limit)) out["limit"] = d.limit;
  return out;
}

std::string_view to_string(rt::Actor actor) noexcept {
  switch (actor) {
    case rt::Actor::kOperator:
      return "operator";
    case rt::Actor::kViewer:
      return "viewer";
    case rt::Actor::kSystem:
      return "system";
  }
  return "system";
}

json playback_json(const rt::StateSnapshot& s) {
  const auto run = static_cast<trajectory::RunState>(s.playback_state);
  const bool running = run == trajectory::RunState::kRunning;
  return {{"state", s.playback_to_start && running ? "to_start" : trajectory::to_string(run)},
          {"to_start", s.playback_to_start},
          {"waypoint", s.playback_waypoint},
          {"progress", s.playback_progress},
          {"speed_scale", s.speed_scale}};
}

json bus_load_json(const rt::StateSnapshot& s) {
  json out = json::array();
  for (std::size_t b = 0; b < s.bus_count && b < s.bus_load.size(); ++b)
    out.push_back(s.bus_load[b]);
  return out;
}

json bus_timing_json(const rt::StateSnapshot& s) {
  json out = json::array();
  const auto or_null = [](double us) { return us < 0 ? json(nullptr) : json(us); };
  for (std::size_t b = 0; b < s.bus_timing_count && b < s.bus_timing.size(); ++b) {
    const rt::BusTimingSnapshot& t = s.bus_timing[b];
    out.push_back({{"worst_cycle_us", t.worst_cycle_us},
                   {"feedback_deadline_us", t.feedback_deadline_us},
                   {"last_feedback_us", or_null(t.last_feedback_us)},
                   {"max_feedback_us", or_null(t.max_feedback_us)},
                   {"late_frames", t.late_frames}});
  }
  return out;
}

json bodies_json(const rt::StateSnapshot& s) {
  json legs = json::array();
  json platform_joints = json::array();
  for (std::size_t i = 0; i < 3; ++i) {
    const rt::LegSnapshot& l = s.legs[i];
    legs.push_back(
        {{"O", vec3(l.O)}, {"E", vec3(l.E)}, {"F", vec3(l.F)}, {"G", vec3(l.G)}, {"r", vec3(l.r)}});
    platform_joints.push_back(vec3(s.platform_joints[i]));
  }
  return {{"legs", legs}, {"platform_joints", platform_joints}};
}

std::string encode_state_open(const rt::StateSnapshot& s) {
  json legs_margins = json::array();
  for (const rt::LegSnapshot& l : s.legs) {
    legs_margins.push_back({{"I1", l.I1}, {"I2", l.I2}, {"I3", l.I3}, {"II", l.II}});
  }
  json state = {
      {"type", "state"},
      {"t", s.t_s},
      {"seq", s.seq},
      {"mode", controller::to_string(s.mode)},
      {"enabling", s.enabling},
      {"pose", pose_json(s)},
      {"gripper", {{"opening", s.gripper_opening_m}, {"offset", s.gripper_offset_m}}},
      {"beta", vec3(s.beta)},
      {"margins",
       {{"platform", {{"inv_cond", s.platform_inv_cond}, {"sigma_min", s.platform_sigma_min}}},
        {"legs", legs_margins},
        {"warn", s.margin_warn},
        {"stop", s.margin_stop}}},
      {"joints",
       {{"theta", array_of(s.theta)},
        {"theta_dot", array_of(s.theta_dot)},
        {"torque", array_of(s.torque_Nm)}}},
      {"bodies", bodies_json(s)},
      {"timing", timing_json(s.timing)},
      {"drives", drives_json(s)},
      {"bus_load", bus_load_json(s)},
      {"playback", playback_json(s)},
  };
  if (s.mode == controller::Mode::kFault) state["fault"] = fault_json(s);
  if (s.simulated) {
    state["sim_hand"] = {{"active", s.hand_active},
                         {"force", vec3(s.hand_force_N)},
                         {"torque", vec3(s.hand_torque_Nm)}};
  }
  std::string text = state.dump();
  text.pop_back();  // the closing brace comes with the per-client suffix
  return text;
}

std::string state_suffix(std::uint64_t dropped) {
  return ",\"dropped\":" + std::to_string(dropped) + "}";
}

std::string encode_event(const rt::Event& e) {
  json event = {{"type", "event"},       {"kind", rt::to_string(e.kind)}, {"t", e.t_s},
                {"name", e.name_view()}, {"text", e.text_view()},         {"code", e.code},
                {"detail", e.detail},    {"by", to_string(e.actor)}};
  if (e.kind == rt::EventKind::kParamChange) {
    event["old"] = e.old_value;
    event["new"] = e.new_value;
  }
  if (e.kind == rt::EventKind::kFault) {
    if (std::isfinite(e.new_value)) event["value"] = e.new_value;
    if (std::isfinite(e.old_value)) event["limit"] = e.old_value;
  }
  // Invalid UTF-8 in a drive's text must not throw: replace it.
  return event.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string encode_lease_event(double t_s, std::string_view role, std::uint64_t holder,
                               std::string_view text, std::string_view lease_key) {
  const json event = {{"type", "event"},
                      {"kind", "lease"},
                      {"t", t_s},
                      {"name", "lease"},
                      {"text", text},
                      {"code", 0},
                      {"role", role},
                      {"holder", holder},
                      {"lease", lease_key.empty() ? json(nullptr) : json(lease_key)}};
  return event.dump();
}

std::string encode_error(const ErrorReply& e) {
  json error = {{"type", "error"},
                {"id", e.id ? json(*e.id) : json(nullptr)},
                {"code", e.code},
                {"field", e.field},
                {"message", e.message}};
  return error.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string encode_ack(std::uint64_t id, const json& extra) {
  json ack = {{"type", "ack"}, {"id", id}};
  for (const auto& [key, value] : extra.items())
    ack[key] = value;
  return ack.dump();
}

}  // namespace krhr::server
