// Jog, playback and move_to_start: the operator's deliberate motions. Part of Controller
// (control thread, allocation-free); the paths themselves are planned and checked beforehand
// (trajectory::plan_path) and staged by the station.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "control/controller/controller.hpp"
#include "control/controller/trajectory/planned_path.hpp"
#include "control/kinematics/worst_margin.hpp"

namespace krhr::controller {
namespace {

// Moves `value` towards `target` by at most `step` (a vector step, so the direction is kept).
kin::Vector3d ramp(const kin::Vector3d& value, const kin::Vector3d& target, double step) noexcept {
  const kin::Vector3d d = target - value;
  const double n = d.norm();
  return n <= step ? target : kin::Vector3d(value + d * (step / n));
}

kin::Vector3d clamp_norm(const kin::Vector3d& v, double limit) noexcept {
  const double n = v.norm();
  return n <= limit ? v : kin::Vector3d(v * (limit / n));
}

}  // namespace

void Controller::operator_event(double t_s, std::string_view name, std::string_view text,
                                EventSink& events) noexcept {
  rt::Event e;
  e.kind = rt::EventKind::kOperatorAction;
  e.t_s = t_s;
  e.set_name(name);
  e.set_text(text);
  if (runner_.active() || runner_.state() == trajectory::RunState::kFinished) {
    const int waypoint = runner_.point().target_waypoint;
    e.detail = static_cast<std::uint32_t>(waypoint < 0 ? 0 : waypoint);
  }
  events.emit(e);
}

void Controller::motion_command(const Command& c, double t_s, CommandResult& r,
                                EventSink& events) noexcept {
  const Mode mode = status_.mode;
  const bool ready = !status_.enabling && status_.kinematics_ok && !fault_reset_pending_;
  switch (c.kind) {
    case CommandKind::kHeartbeat:
      heartbeat_t_s_ = t_s;
      return;
    case CommandKind::kJog: {
      for (double v : c.vec) {
        if (!std::isfinite(v)) return r.set(CommandStatus::kInvalid, "linear", "not finite");
      }
      if (!std::isfinite(c.value)) return r.set(CommandStatus::kInvalid, "gripper", "not finite");
      if (mode != Mode::kHold && mode != Mode::kGuide && mode != Mode::kJog) {
        return r.set(CommandStatus::kRefused, "name", "jog starts from hold or guide");
      }
      if (!ready) return r.set(CommandStatus::kRefused, "name", "drives are being enabled");
      if (shutting_down_) return r.set(CommandStatus::kRefused, "name", "the station is stopping");
      heartbeat_t_s_ = t_s;
      if (mode != Mode::kJog) set_mode(Mode::kJog, t_s, events);
      jog_.linear_target_m_s = kin::Vector3d(c.vec[0], c.vec[1], c.vec[2]);
      jog_.angular_target_rad_s = kin::Vector3d(c.vec[3], c.vec[4], c.vec[5]);
      jog_.platform_frame = (c.flags & kJogPlatformFrame) != 0;
      jog_.gripper_target_m_s = c.value;
      jog_.stopping = false;
      deadman_reported_ = false;
      return;
    }
    case CommandKind::kPlay:
    case CommandKind::kMoveToStart:
      return start_path(c, t_s, r, events);
    case CommandKind::kPause:
      if (mode != Mode::kPlayback || runner_.state() != trajectory::RunState::kRunning) {
        return r.set(CommandStatus::kRefused, "name", "nothing is playing");
      }
      runner_.pause();
      operator_event(t_s, "pause", "playback pausing", events);
      return;
    case CommandKind::kResume: {
      const auto st = runner_.state();
      if (mode != Mode::kPlayback ||
          (st != trajectory::RunState::kPaused && st != trajectory::RunState::kPausing)) {
        return r.set(CommandStatus::kRefused, "name", "playback is not paused");
      }
      if (runner_.path().hold_to_run) heartbeat_t_s_ = t_s;
      runner_.resume();
      operator_event(t_s, "resume", "playback resumed", events);
      return;
    }
    case CommandKind::kStep:
      if (mode != Mode::kPlayback || !runner_.active() ||
          runner_.state() == trajectory::RunState::kStopping) {
        return r.set(CommandStatus::kRefused, "name",
                     "step continues a paused playback (or use play with step)");
      }
      runner_.step();
      operator_event(t_s, "step", "playback to the next waypoint", events);
      return;
    case CommandKind::kStopMotion:
      if (mode == Mode::kJog) {
        jog_.stopping = true;
        return;
      }
      if (mode == Mode::kPlayback) {
        runner_.stop();
        operator_event(t_s, "stop", "playback stopping", events);
        return;
      }
      return r.set(CommandStatus::kRefused, "name", "no jog or playback to stop");
    case CommandKind::kSetSpeed:
      if (!std::isfinite(c.value) || c.value < 0 || c.value > 1) {
        return r.set(CommandStatus::kInvalid, "scale", "speed scale must be in 0..1");
      }
      status_.speed_scale = c.value;
      runner_.set_speed_scale(c.value);
      return;
    default:
      return r.set(CommandStatus::kInvalid, "name", "not a motion command");
  }
}

void Controller::start_path(const Command& c, double t_s, CommandResult& r,
                            EventSink& events) noexcept {
  if (status_.mode != Mode::kHold) {
    return r.set(CommandStatus::kRefused, "mode",
                 "playing and moving to the start begin from hold");
  }
  if (status_.enabling || !status_.kinematics_ok || fault_reset_pending_) {
    return r.set(CommandStatus::kRefused, "mode", "drives are being enabled");
  }
  if (shutting_down_) return r.set(CommandStatus::kRefused, "name", "the station is stopping");
  const trajectory::PlannedPath& path = staged_path_;
  if (path.id != c.path_id || path.segment_count <= 0) {
    return r.set(CommandStatus::kRefused, "name", "the planned path did not arrive");
  }
  const bool to_start = c.kind == CommandKind::kMoveToStart;
  if (to_start != path.hold_to_run) {
    return r.set(CommandStatus::kInvalid, "name", "path and command do not match");
  }
  const trajectory::PathPoint start = trajectory::path_start(path);
  const double distance = (start.pose.p - hold_pose_.p).norm();
  const double angle = trajectory::shortest_rotation(Eigen::Quaterniond(start.pose.Q),
                                                     Eigen::Quaterniond(hold_pose_.Q))
                           .norm();
  const double tol_m = config_.play_start_tolerance_m * (to_start ? 4.0 : 1.0);
  const double tol_rad = config_.play_start_tolerance_rad * (to_start ? 4.0 : 1.0);
  if (distance > tol_m || angle > tol_rad) {
    char text[120];
    std::snprintf(
        text, sizeof text,
        "the robot is %.1f mm and %.1f deg away from waypoint %d: move to the start first",
        distance * 1e3, angle * 180 / 3.14159265358979323846, path.first_waypoint + 1);
    return r.set(CommandStatus::kRefused, "from", text);
  }
  heartbeat_t_s_ = t_s;
  deadman_reported_ = false;
  set_mode(Mode::kPlayback, t_s, events);
  // move_to_start is planned at its own reduced speed and ignores the speed scale.
  runner_.start(path, to_start ? 1.0 : status_.speed_scale, hold_pose_);
  if ((c.flags & kPlayStep) != 0) runner_.step();
  status_.to_start = to_start;
  char text[80];
  std::snprintf(text, sizeof text, "%s waypoint %d, %.2f s nominal",
                to_start ? "move to the start at" : "play from", path.first_waypoint + 1,
                path.duration_s);
  operator_event(t_s, to_start ? "move_to_start" : "play", text, events);
}

bool Controller::jog_step_allowed(const kin::Pose& next) noexcept {
  const WorkspaceBox& box = config_.workspace;
  const kin::Vector3d lo = box.min_m.array() + box.band_m;
  const kin::Vector3d hi = box.max_m.array() - box.band_m;
  const bool inside = (next.p.array() >= lo.array()).all() && (next.p.array() <= hi.array()).all();
  const bool was_inside =
      (hold_pose_.p.array() >= lo.array()).all() && (hold_pose_.p.array() <= hi.array()).all();
  if (!inside && was_inside) return false;
  if (kin::solve_ik_gripper(geometry_, next, status_.gripper_reference_m,
                            status_.offset_reference_m, status_.beta3_target,
                            candidate_) != kin::KinStatus::kOk ||
      !candidate_.valid) {
    return false;
  }
  // Towards a singularity only while above the warn level; away from it always.
  const double margin = kin::worst_margin(candidate_);
  return margin >= params_[ParamId::kMarginWarn] || margin >= walls_.worst_margin;
}

void Controller::jog_law(double t_s, double dt_s, const RobotFeedback& fb, kin::Theta& torque,
                         EventSink& events) noexcept {
  const bool expired = t_s - heartbeat_t_s_ > config_.heartbeat_timeout_s;
  if (expired && !deadman_reported_ && !jog_.stopping) {
    deadman_reported_ = true;
    operator_event(t_s, "deadman", "no heartbeat for 300 ms: jog stops", events);
  }
  const bool stop = expired || jog_.stopping;
  kin::Vector3d linear = kin::Vector3d::Zero();
  kin::Vector3d angular = kin::Vector3d::Zero();
  if (!stop) {
    linear = jog_.linear_target_m_s;
    angular = jog_.angular_target_rad_s;
    if (jog_.platform_frame) {
      linear = hold_pose_.Q * linear;
      angular = hold_pose_.Q * angular;
    }
    linear = clamp_norm(linear, params_[ParamId::kJogSpeedLinear]);
    angular = clamp_norm(angular, params_[ParamId::kJogSpeedAngular]);
  }
  jog_.linear_m_s = ramp(jog_.linear_m_s, linear, params_[ParamId::kPlaybackAccelLinear] * dt_s);
  jog_.angular_rad_s =
      ramp(jog_.angular_rad_s, angular, params_[ParamId::kPlaybackAccelAngular] * dt_s);

  kin::Pose next = hold_pose_;
  next.p += jog_.linear_m_s * dt_s;
  next.Q = (Eigen::AngleAxisd(jog_.angular_rad_s.norm() * dt_s,
                              jog_.angular_rad_s.norm() > 0
                                  ? kin::Vector3d(jog_.angular_rad_s.normalized())
                                  : kin::Vector3d::UnitZ()) *
            Eigen::Quaterniond(hold_pose_.Q))
               .normalized()
               .toRotationMatrix();
  const bool moving = jog_.linear_m_s.norm() > 0 || jog_.angular_rad_s.norm() > 0;
  bool solved = false;
  if (moving) {
    if (jog_step_allowed(next)) {
      hold_pose_ = next;
      solved = true;
      jog_.limited = false;
    } else {
      // At a limit the reference stops where it is (jog speeds are small).
      jog_.linear_m_s.setZero();
      jog_.angular_rad_s.setZero();
      if (!jog_.limited) {
        jog_.limited = true;
        operator_event(t_s, "jog_limit",
                       "jog stopped at a limit (workspace, joint or singularity margin)", events);
      }
    }
  }
  if (!stop && jog_.gripper_target_m_s != 0) {
    const double rate = std::clamp(jog_.gripper_target_m_s, -params_[ParamId::kGripperSpeed],
                                   params_[ParamId::kGripperSpeed]);
    status_.gripper_command_m =
        std::clamp(status_.gripper_command_m + rate * dt_s, geometry_.grip_min, geometry_.grip_max);
  } else if (stop) {
    status_.gripper_command_m = status_.gripper_reference_m;
  }
  hold_law(dt_s, fb, torque, solved);
  if (stop && !moving) {
    const kin::Pose reached = hold_pose_;
    set_mode(Mode::kHold, t_s, events);
    hold_pose_ = reached;  // hold where the jog reference came to rest
  }
}

void Controller::playback_law(double t_s, double dt_s, const RobotFeedback& fb, kin::Theta& torque,
                              EventSink& events) noexcept {
  if (runner_.path().hold_to_run && t_s - heartbeat_t_s_ > config_.heartbeat_timeout_s &&
      (runner_.state() == trajectory::RunState::kRunning ||
       runner_.state() == trajectory::RunState::kPausing)) {
    runner_.stop();
    if (!deadman_reported_) {
      deadman_reported_ = true;
      operator_event(t_s, "deadman", "no heartbeat for 300 ms: move to start stops", events);
    }
  }
  const trajectory::PathPoint& point = runner_.advance(dt_s);
  hold_pose_ = point.pose;
  status_.gripper_command_m = point.gripper_m;
  status_.gripper_reference_m = point.gripper_m;
  hold_law(dt_s, fb, torque);
  if (runner_.state() == trajectory::RunState::kFinished) {
    const bool early = runner_.stopped_early();
    const bool to_start = runner_.path().hold_to_run;
    operator_event(t_s, early ? "playback_stopped" : (to_start ? "at_start" : "playback_done"),
                   early ? "stopped on the path" : "reached the last waypoint", events);
    const kin::Pose reached = hold_pose_;
    set_mode(Mode::kHold, t_s, events);
    hold_pose_ = reached;
  }
}

void Controller::publish_playback() noexcept {
  status_.playback = runner_.state();
  status_.playback_waypoint = runner_.active() ? runner_.point().target_waypoint : -1;
  status_.playback_progress =
      runner_.state() == trajectory::RunState::kIdle ? 0 : runner_.progress();
  if (status_.mode != Mode::kPlayback) status_.to_start = false;
}

}  // namespace krhr::controller
