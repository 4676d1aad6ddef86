#include "server/teach/teach_session.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include "control/controller/mode.hpp"
#include "control/controller/trajectory/planned_path.hpp"
#include "server/teach/program_json.hpp"
#include "server/teach/program_rules.hpp"

namespace krhr::server {
namespace {

using controller::Mode;
using controller::ParamId;

TeachReply error(std::string code, std::string field, std::string message) {
  TeachReply r;
  r.ok = false;
  r.error.code = std::move(code);
  r.error.field = std::move(field);
  r.error.message = std::move(message);
  return r;
}

TeachReply from_outcome(const CommandOutcome& o, nlohmann::json extra) {
  if (o.kind == CommandOutcome::Kind::kTimeout) {
    return error("timeout", "", "timeout: the control loop did not answer");
  }
  if (o.kind == CommandOutcome::Kind::kQueueFull) {
    return error("busy", "", "busy: the command queue is full; retry");
  }
  if (o.result.status != controller::CommandStatus::kOk) {
    std::string field(o.result.field_view());
    if (!field.empty() && field != "name") field = "args." + field;
    return error(o.result.status == controller::CommandStatus::kRefused ? "refused" : "invalid",
                 field, std::string(o.result.message_view()));
  }
  TeachReply r;
  r.extra = std::move(extra);
  return r;
}

constexpr std::size_t kMaxUndo = 50;

// Waypoints are numbered from 1 for people; the protocol's indices start at 0.
std::string index_range(std::size_t index, std::size_t count) {
  const std::string which = "there is no waypoint " + std::to_string(index + 1) + " (index " +
                            std::to_string(index) + ")";
  return count == 0 ? which + ": the program has no waypoints"
                    : which + ": the program has " + std::to_string(count) + " (index 0.." +
                          std::to_string(count - 1) + ")";
}

std::string number(std::size_t index) {
  return std::to_string(index + 1);
}

store::Waypoint waypoint_from_state(const rt::StateSnapshot& s, const kin::Geometry& g) {
  store::Waypoint w;
  w.p_m = s.p;
  const double n = std::sqrt(s.quat_wxyz[0] * s.quat_wxyz[0] + s.quat_wxyz[1] * s.quat_wxyz[1] +
                             s.quat_wxyz[2] * s.quat_wxyz[2] + s.quat_wxyz[3] * s.quat_wxyz[3]);
  for (std::size_t i = 0; i < 4; ++i)
    w.quat_wxyz[i] = s.quat_wxyz[i] / n;
  w.gripper_opening_m = std::clamp(s.gripper_opening_m, g.grip_min, g.grip_max);
  return w;
}

// Applies dwell/speed/blend arguments; an error when a waypoint would both dwell and blend.
std::optional<TeachReply> apply_properties(const TeachArgs& a, store::Waypoint& w) {
  if (a.dwell_s) w.dwell_s = *a.dwell_s;
  if (a.speed_m_s) w.speed_m_s = *a.speed_m_s;
  if (a.blend_m) w.blend_m = *a.blend_m;
  if (program_rules::dwells_and_blends(w.dwell_s, w.blend_m.value_or(0))) {
    return error("invalid", a.blend_m ? "args.blend" : "args.dwell",
                 "a waypoint either dwells (dwell > 0) or blends (blend > 0), not both");
  }
  return std::nullopt;
}

}  // namespace

TeachSession::TeachSession(TeachDeps deps) : deps_(std::move(deps)) {}

trajectory::PathLimits TeachSession::limits(const controller::ParamSet& p) const {
  trajectory::PathLimits l;
  l.speed_m_s = p[ParamId::kPlaybackSpeedLinear];
  l.angular_speed_rad_s = p[ParamId::kPlaybackSpeedAngular];
  l.accel_m_s2 = p[ParamId::kPlaybackAccelLinear];
  l.angular_accel_rad_s2 = p[ParamId::kPlaybackAccelAngular];
  l.gripper_speed_m_s = p[ParamId::kGripperSpeed];
  l.joint_speed_rad_s = deps_.controller.playback_joint_speed_rad_s;
  l.joint_accel_rad_s2 = deps_.controller.playback_joint_accel_rad_s2;
  return l;
}

trajectory::PathChecks TeachSession::checks(const controller::ParamSet& p,
                                            const rt::StateSnapshot& state) const {
  trajectory::PathChecks c;
  c.beta3_rad = state.beta3_target;
  c.margin_stop = p[ParamId::kMarginStop];
  // Inside the soft walls of the workspace box, where nothing pushes against the path.
  const controller::WorkspaceBox& box = deps_.controller.workspace;
  c.box_min_m = box.min_m.array() + box.band_m;
  c.box_max_m = box.max_m.array() - box.band_m;
  return c;
}

std::string TeachSession::program_message() const {
  std::lock_guard lock(mutex_);
  return encode_program(name_, saved_, waypoints_, undo_.empty() ? "" : undo_.back().what);
}

std::vector<store::Waypoint> TeachSession::waypoints() const {
  std::lock_guard lock(mutex_);
  return waypoints_;
}

void TeachSession::changed() {
  pending_program_ =
      encode_program(name_, saved_, waypoints_, undo_.empty() ? "" : undo_.back().what);
}

void TeachSession::remember(std::string what) {
  if (undo_.size() == kMaxUndo) undo_.erase(undo_.begin());
  undo_.push_back({std::move(what), name_, saved_, waypoints_});
}

TeachReply TeachSession::undo() {
  std::lock_guard lock(mutex_);
  if (undo_.empty()) return error("refused", "", "nothing to undo");
  UndoStep step = std::move(undo_.back());
  undo_.pop_back();
  name_ = std::move(step.name);
  waypoints_ = std::move(step.waypoints);
  // Back to what was saved only if nothing was saved in between (the step remembers it).
  saved_ = step.saved;
  changed();
  TeachReply r;
  r.extra = {{"undone", step.what}, {"waypoints", waypoints_.size()}};
  return r;
}

void TeachSession::finish(TeachDone& done, const TeachReply& reply) {
  done(reply);
  // The program message follows the ack of the command that changed it.
  std::string message;
  {
    std::lock_guard lock(mutex_);
    message.swap(pending_program_);
  }
  if (!message.empty() && deps_.broadcast) deps_.broadcast(message);
}

void TeachSession::handle(const ParsedCommand& c, TeachDone done) {
  const std::string& name = c.name;
  const TeachArgs& a = c.teach;
  if (name == "play") return start_path(name, a.from, false, std::move(done));
  if (name == "move_to_start") return start_path(name, a.index, false, std::move(done));
  if (name == "step") return step(std::move(done));
  TeachReply reply;
  if (name == "record_waypoint") {
    reply = record(a);
  } else if (name == "update_waypoint") {
    reply = update(a);
  } else if (name == "delete_waypoint") {
    reply = remove(a);
  } else if (name == "move_waypoint") {
    reply = move(a);
  } else if (name == "new_program") {
    std::lock_guard lock(mutex_);
    if (!waypoints_.empty() || !name_.empty()) remember("new program");
    waypoints_.clear();
    name_.clear();
    saved_ = true;
    changed();
  } else if (name == "undo") {
    reply = undo();
  } else if (name == "save_program") {
    reply = save(a);
  } else if (name == "load_program") {
    reply = load(a);
  } else {
    reply = error("unknown_command", "name", "not a teach command: " + name);
  }
  finish(done, reply);
}

TeachReply TeachSession::record(const TeachArgs& a) {
  const rt::StateSnapshot s = deps_.state();
  if (s.mode != Mode::kHold && s.mode != Mode::kGuide && s.mode != Mode::kJog) {
    return error("refused", "",
                 "waypoints are recorded in hold, guide or jog (the robot is in " +
                     std::string(controller::to_string(s.mode)) + ")");
  }
  if (!s.kinematics_ok || s.enabling) {
    return error("refused", "", "the pose is not known yet (drives being enabled)");
  }
  store::Waypoint w = waypoint_from_state(s, deps_.geometry);
  if (auto e = apply_properties(a, w)) return *e;
  std::lock_guard lock(mutex_);
  if (auto problem = program_rules::waypoint_count_problem(waypoints_.size() + 1)) {
    return error("refused", "", *problem);
  }
  const std::size_t at = a.index ? static_cast<std::size_t>(*a.index) : waypoints_.size();
  if (at > waypoints_.size()) {
    return error("invalid", "args.index",
                 "a waypoint can be inserted before waypoints 1.." +
                     std::to_string(waypoints_.size() + 1) + " (index 0.." +
                     std::to_string(waypoints_.size()) + ")");
  }
  remember("record waypoint " + number(at));
  waypoints_.insert(waypoints_.begin() + static_cast<std::ptrdiff_t>(at), w);
  saved_ = false;
  changed();
  TeachReply r;
  r.extra = {{"index", at}, {"waypoint", waypoint_json(w)}};
  return r;
}

TeachReply TeachSession::update(const TeachArgs& a) {
  std::lock_guard lock(mutex_);
  const auto i = static_cast<std::size_t>(*a.index);
  if (i >= waypoints_.size()) {
    return error("invalid", "args.index", index_range(i, waypoints_.size()));
  }
  store::Waypoint w = waypoints_[i];
  if (auto e = apply_properties(a, w)) return *e;
  remember("edit waypoint " + number(i));
  waypoints_[i] = w;
  saved_ = false;
  changed();
  TeachReply r;
  r.extra = {{"index", i}};
  return r;
}

TeachReply TeachSession::remove(const TeachArgs& a) {
  std::lock_guard lock(mutex_);
  const auto i = static_cast<std::size_t>(*a.index);
  if (i >= waypoints_.size()) {
    return error("invalid", "args.index", index_range(i, waypoints_.size()));
  }
  remember("delete waypoint " + number(i));
  waypoints_.erase(waypoints_.begin() + static_cast<std::ptrdiff_t>(i));
  saved_ = false;
  changed();
  return {};
}

TeachReply TeachSession::move(const TeachArgs& a) {
  std::lock_guard lock(mutex_);
  const auto from = static_cast<std::size_t>(*a.from);
  const auto to = static_cast<std::size_t>(*a.to);
  if (from >= waypoints_.size()) {
    return error("invalid", "args.from", index_range(from, waypoints_.size()));
  }
  if (to >= waypoints_.size()) {
    return error("invalid", "args.to", index_range(to, waypoints_.size()));
  }
  if (from == to) return {};
  remember("move waypoint " + number(from) + " to " + number(to));
  const store::Waypoint w = waypoints_[from];
  waypoints_.erase(waypoints_.begin() + static_cast<std::ptrdiff_t>(from));
  waypoints_.insert(waypoints_.begin() + static_cast<std::ptrdiff_t>(to), w);
  saved_ = false;
  changed();
  return {};
}

TeachReply TeachSession::save(const TeachArgs& a) {
  if (deps_.programs == nullptr) return error("refused", "", "no program database");
  std::lock_guard lock(mutex_);
  if (waypoints_.empty()) {
    return error("refused", "", "the program has no waypoints: record some first");
  }
  std::int64_t id = 0;
  try {
    id = deps_.programs->save(a.program_name, waypoints_);
  } catch (const std::exception& e) {
    return error("refused", "", std::string("could not save: ") + e.what());
  }
  name_ = a.program_name;
  saved_ = true;
  changed();
  TeachReply r;
  r.extra = {{"name", name_}, {"program_id", id}};
  return r;
}

TeachReply TeachSession::load(const TeachArgs& a) {
  if (deps_.programs == nullptr) return error("refused", "", "no program database");
  std::optional<store::Program> program;
  try {
    program = deps_.programs->load(a.program_name);
  } catch (const std::exception& e) {
    return error("refused", "", std::string("could not load: ") + e.what());
  }
  if (!program) {
    return error("invalid", "args.name",
                 "no program named '" + a.program_name + "' (see GET /api/programs)");
  }
  // Saved before the rules were one (REST took up to 1000 waypoints): it could never be played.
  if (auto problem = program_rules::waypoint_count_problem(program->waypoints.size())) {
    return error("refused", "", "program '" + program->name + "': " + *problem);
  }
  std::lock_guard lock(mutex_);
  if (!waypoints_.empty() || !name_.empty()) remember("load program '" + program->name + "'");
  name_ = program->name;
  waypoints_ = program->waypoints;
  saved_ = true;
  changed();
  TeachReply r;
  r.extra = {{"name", name_}, {"waypoints", waypoints_.size()}};
  return r;
}

void TeachSession::start_path(const std::string& name, std::optional<int> from, bool step,
                              TeachDone done) {
  const rt::StateSnapshot s = deps_.state();
  const controller::ParamSet params = deps_.params();
  const bool to_start = name == "move_to_start";
  if (s.mode != Mode::kHold || s.enabling) {
    return done(error("refused", "",
                      std::string(to_start ? "moving to the start" : "playing") +
                          " begins from hold (the robot is in " +
                          std::string(controller::to_string(s.mode)) +
                          (s.enabling ? ", drives still enabling" : "") + ")"));
  }
  std::vector<trajectory::Waypoint> program;
  {
    std::lock_guard lock(mutex_);
    for (const auto& w : waypoints_)
      program.push_back(to_path_waypoint(w));
  }
  trajectory::PlanRequest request;
  request.waypoints = program;
  request.from = from.value_or(0);
  if (to_start) {
    request.start = to_path_waypoint(waypoint_from_state(s, deps_.geometry));
    request.speed_factor = params[ParamId::kMoveToStartScale];
  }
  trajectory::PlanResult plan =
      trajectory::plan_path(deps_.geometry, limits(params), checks(params, s), request);
  if (!plan.path) {
    std::string field = plan.error->field;
    if (field == "from") field = to_start ? "args.index" : "args.from";
    return done(error("refused", field, plan.error->message));
  }
  trajectory::PlannedPath& path = *plan.path;
  controller::Command cmd;
  cmd.kind = to_start ? controller::CommandKind::kMoveToStart : controller::CommandKind::kPlay;
  if (step) cmd.flags |= controller::kPlayStep;
  {
    std::lock_guard lock(mutex_);
    path.id = next_path_id_++;
    cmd.path_id = path.id;
    if (!deps_.push_path(path)) return done(error("busy", "", "busy: paths pending; retry"));
  }
  nlohmann::json extra = {{"from", request.from},
                          {"duration_s", path.duration_s},
                          {"segments", path.segment_count},
                          {"peak_speed_m_s", path.peak_speed_m_s}};
  deps_.submit(cmd, [done = std::move(done), extra = std::move(extra)](const CommandOutcome& o) {
    done(from_outcome(o, extra));
  });
}

void TeachSession::step(TeachDone done) {
  const rt::StateSnapshot s = deps_.state();
  if (s.mode == Mode::kPlayback) {
    controller::Command cmd;
    cmd.kind = controller::CommandKind::kStep;
    deps_.submit(cmd, [done = std::move(done)](const CommandOutcome& o) {
      done(from_outcome(o, nlohmann::json::object()));
    });
    return;
  }
  // From hold: on from the waypoint the robot is at.
  std::optional<int> at;
  {
    std::lock_guard lock(mutex_);
    double best = deps_.controller.play_start_tolerance_m;
    const Eigen::Quaterniond q(s.quat_wxyz[0], s.quat_wxyz[1], s.quat_wxyz[2], s.quat_wxyz[3]);
    for (std::size_t i = 0; i < waypoints_.size(); ++i) {
      const trajectory::Waypoint w = to_path_waypoint(waypoints_[i]);
      const double d = (w.p_m - kin::Vector3d(s.p[0], s.p[1], s.p[2])).norm();
      const double angle = trajectory::shortest_rotation(w.q, q.normalized()).norm();
      if (d <= best && angle <= deps_.controller.play_start_tolerance_rad) {
        best = d;
        at = static_cast<int>(i);
      }
    }
  }
  if (!at) {
    return done(
        error("refused", "", "the robot is not at a waypoint: move to the start first, then step"));
  }
  start_path("play", at, true, std::move(done));
}

}  // namespace krhr::server
