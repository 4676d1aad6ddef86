#include "control/controller/controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "control/controller/reference_update.hpp"
#include "control/controller/support_floor.hpp"
#include "control/kinematics/statics.hpp"

namespace krhr::controller {
namespace {

bool any_drive_faulted(const RobotFeedback& fb) noexcept {
  return std::any_of(fb.faulted.begin(), fb.faulted.end(), [](bool f) { return f; });
}

bool is_motion_mode(Mode m) noexcept {
  return m == Mode::kHold || m == Mode::kGuide || m == Mode::kJog || m == Mode::kPlayback;
}

rt::Event make_event(rt::EventKind kind, double t_s) noexcept {
  rt::Event e;
  e.kind = kind;
  e.t_s = t_s;
  return e;
}

// Stamps the sender of a command on every event the command causes.
class ActorSink final : public EventSink {
 public:
  ActorSink(EventSink& inner, rt::Actor actor) noexcept : inner_(inner), actor_(actor) {}
  void emit(const rt::Event& event) noexcept override {
    rt::Event stamped = event;
    stamped.actor = actor_;
    inner_.emit(stamped);
  }

 private:
  EventSink& inner_;
  rt::Actor actor_;
};

// The joint (0..8) where |v| is largest.
int largest_at(const kin::Theta& v) noexcept {
  int at = 0;
  (void)v.cwiseAbs().maxCoeff(&at);
  return at;
}

FaultDetail motor_detail(const char* prefix, int joint, double value, double limit) noexcept {
  FaultDetail d;
  char subject[24];
  std::snprintf(subject, sizeof subject, "%s%d", prefix, joint + 1);
  d.set_subject(subject);
  d.value = value;
  d.limit = limit;
  return d;
}

}  // namespace

Controller::Controller(const kin::Geometry& geometry, const ControllerConfig& config)
    : geometry_(geometry), config_(config), params_(config.params) {
  status_.gripper_command_m = geometry_.grip_g0;
  status_.gripper_reference_m = geometry_.grip_g0;
  beta3_.reset(params_[ParamId::kBeta3Target]);
  status_.beta3_target = beta3_.target();
}

void Controller::set_mode(Mode mode, double t_s, EventSink& events) noexcept {
  if (mode == status_.mode) return;
  rt::Event e = make_event(rt::EventKind::kModeChange, t_s);
  e.set_name(to_string(mode));
  char text[64];
  std::snprintf(text, sizeof text, "%s -> %s", to_string(status_.mode).data(),
                to_string(mode).data());
  e.set_text(text);
  events.emit(e);
  const Mode previous = status_.mode;
  status_.mode = mode;
  feedforward_valid_ = false;
  if (mode != Mode::kPlayback) runner_.clear();
  if (mode == Mode::kJog) {
    jog_ = JogState{};
    deadman_reported_ = false;
  }
  if ((mode == Mode::kJog || mode == Mode::kPlayback) && previous == Mode::kGuide &&
      status_.kinematics_ok) {
    hold_pose_ = measured_.pose;  // continue from where the hand left the platform
  }
  if (is_motion_mode(mode) && !is_motion_mode(previous)) {
    // Nothing is supervised or commanded until every drive is enabled and the reference is
    // taken from where the robot is.
    status_.enabling = true;
    enabling_since_s_ = t_s;
  }
  if (mode == Mode::kHold && status_.kinematics_ok && !status_.enabling &&
      is_motion_mode(previous)) {
    hold_pose_ = measured_.pose;
  }
}

void Controller::raise_fault(FaultCode code, double t_s, EventSink& events,
                             const FaultDetail& detail) noexcept {
  if (status_.mode == Mode::kFault) return;
  status_.fault = code;
  status_.fault_detail = detail;
  rt::Event e = make_event(rt::EventKind::kFault, t_s);
  e.code = static_cast<std::int32_t>(code);
  // The event names what crossed its limit (a sample column where there is one) and carries
  // its value (new_value) and the limit (old_value); the text says it in words.
  e.set_name(detail.known() ? detail.subject_view() : std::string_view("fault"));
  e.new_value = detail.value;
  e.old_value = detail.limit;
  char words[112];
  const std::size_t n = describe_fault(code, detail, words);
  char text[160];
  int length = std::snprintf(text, sizeof text, "%s%s%s", to_string(code).data(), n ? ": " : "",
                             n ? words : "");
  if (status_.mode == Mode::kPlayback && runner_.active()) {
    const int waypoint = runner_.point().target_waypoint;
    e.detail = static_cast<std::uint32_t>(waypoint < 0 ? 0 : waypoint);
    if (length > 0 && static_cast<std::size_t>(length) < sizeof text) {
      std::snprintf(text + length, sizeof text - static_cast<std::size_t>(length),
                    " (playback towards waypoint %d)", waypoint + 1);
    }
  }
  e.set_text(text);
  events.emit(e);
  set_mode(Mode::kFault, t_s, events);
  status_.enabling = false;
}

void Controller::raise_drive_fault(const RobotFeedback& fb, double t_s,
                                   EventSink& events) noexcept {
  const auto first = std::find(fb.faulted.begin(), fb.faulted.end(), true);
  if (first == fb.faulted.end()) return raise_fault(FaultCode::kDriveFault, t_s, events);
  const auto j = static_cast<std::size_t>(first - fb.faulted.begin());
  FaultDetail detail = motor_detail("drive_", static_cast<int>(j), std::nan(""), std::nan(""));
  detail.emcy_code = fb.emcy_code[j];
  detail.emcy_text = fb.emcy_text[j];
  raise_fault(FaultCode::kDriveFault, t_s, events, detail);
}

void Controller::command(const Command& c, double t_s, CommandResult& r,
                         EventSink& outer) noexcept {
  ActorSink events(outer, c.actor);
  r = CommandResult{};
  r.id = c.id;
  switch (c.kind) {
    case CommandKind::kSetMode: {
      const Mode from = status_.mode;
      const Mode to = c.mode;
      if (to == from) return;
      if (to == Mode::kFault) {
        r.set(CommandStatus::kInvalid, "mode", "fault is entered by estop or by the supervisor");
        return;
      }
      if (from == Mode::kFault) {
        r.set(CommandStatus::kRefused, "mode",
              "the robot is in fault: reset the fault first (it returns to hold)");
        return;
      }
      if ((from == Mode::kJog || from == Mode::kPlayback) && to == Mode::kHold) {
        Command stop = c;
        stop.kind = CommandKind::kStopMotion;
        motion_command(stop, t_s, r, events);
        return;
      }
      if (from == Mode::kJog || from == Mode::kPlayback) {
        r.set(CommandStatus::kRefused, "mode", "jog or playback is running: stop it first");
        return;
      }
      if (to == Mode::kJog || to == Mode::kPlayback) {
        r.set(CommandStatus::kRefused, "mode", "jog and playback are started by their commands");
        return;
      }
      if (to == Mode::kGuide && from == Mode::kDisabled) {
        r.set(CommandStatus::kRefused, "mode",
              "the drives are off: switch to hold first, then guide");
        return;
      }
      if (is_motion_mode(to) && from == Mode::kDisabled && !last_positions_known_) {
        r.set(CommandStatus::kRefused, "mode",
              "joint offsets unknown: the robot must rest in its parking pose or be homed");
        return;
      }
      if (is_motion_mode(to) && from == Mode::kDisabled) {
        char reason[sizeof r.message - 40];
        if (first_unsupported(support_floors(support_need_Nm_), params_, reason, sizeof reason) !=
            ParamId::kCount) {
          char text[sizeof r.message];
          std::snprintf(text, sizeof text, "cannot enable the drives: %s", reason);
          r.set(CommandStatus::kRefused, "mode", text);
          return;
        }
      }
      set_mode(to, t_s, events);
      return;
    }
    case CommandKind::kResetFault: {
      if (status_.mode != Mode::kFault) {
        r.set(CommandStatus::kRefused, "", "not in fault");
        return;
      }
      rt::Event e = make_event(rt::EventKind::kFaultReset, t_s);
      e.code = static_cast<std::int32_t>(status_.fault);
      e.set_name("reset_fault");
      e.set_text(to_string(status_.fault));
      events.emit(e);
      status_.fault = FaultCode::kNone;
      status_.fault_detail = FaultDetail{};
      fault_reset_pending_ = true;
      fault_reset_since_s_ = t_s;
      // Straight back to hold where the robot is (it has no brakes: disabling would drop it).
      // The drives are reset and re-enabled first; meanwhile the damped stop continues.
      set_mode(status_.kinematics_ok ? Mode::kHold : Mode::kDisabled, t_s, events);
      return;
    }
    case CommandKind::kEstop: {
      FaultDetail who;
      who.set_subject(c.actor == rt::Actor::kViewer ? "viewer" : "operator");
      raise_fault(FaultCode::kEstop, t_s, events, who);
      return;
    }
    case CommandKind::kSetParam: {
      if (c.param >= ParamId::kCount) {
        r.set(CommandStatus::kInvalid, "name", "unknown parameter");
        return;
      }
      const ParamCheck check = check_param_change(params_, c.param, c.value);
      if (check != ParamCheck::kOk) {
        r.set(CommandStatus::kInvalid, "value", to_string(check));
        return;
      }
      char reason[sizeof r.message - 40];
      if (status_.mode != Mode::kDisabled &&
          !support_allows(support_floors(support_need_Nm_), c.param, c.value, reason,
                          sizeof reason)) {
        char text[sizeof r.message];
        std::snprintf(text, sizeof text, "refused while the drives are enabled: %s", reason);
        r.set(CommandStatus::kRefused, "value", text);
        return;
      }
      apply_param(c.param, c.value, t_s, events);
      return;
    }
    case CommandKind::kSetParams:
      set_params(c, t_s, r, events);
      return;
    case CommandKind::kGripper: {
      if (!std::isfinite(c.value) || c.value < geometry_.grip_min || c.value > geometry_.grip_max) {
        r.set(CommandStatus::kInvalid, "opening", "gripper opening outside grip_min..grip_max");
        return;
      }
      status_.gripper_command_m = c.value;
      return;
    }
    case CommandKind::kShutdown:
      shutting_down_ = true;
      shutdown_since_s_ = t_s;
      if (status_.mode == Mode::kGuide || status_.mode == Mode::kJog ||
          status_.mode == Mode::kPlayback) {
        set_mode(Mode::kHold, t_s, events);
      } else if (status_.mode != Mode::kHold) {
        set_mode(Mode::kDisabled, t_s, events);
      }
      return;
    case CommandKind::kJog:
    case CommandKind::kHeartbeat:
    case CommandKind::kPlay:
    case CommandKind::kMoveToStart:
    case CommandKind::kPause:
    case CommandKind::kResume:
    case CommandKind::kStopMotion:
    case CommandKind::kStep:
    case CommandKind::kSetSpeed:
      motion_command(c, t_s, r, events);
      return;
    case CommandKind::kSimHand:
    case CommandKind::kSimHandSpring:
    case CommandKind::kSimHandRelease:
      r.set(CommandStatus::kRefused, "name", "sim_hand is handled by the simulation");
      return;
    case CommandKind::kSimFault:
      r.set(CommandStatus::kRefused, "name", "sim_fault is handled by the simulation");
      return;
  }
  r.set(CommandStatus::kInvalid, "name", "unknown command");
}

ParamCheck Controller::check_param_change(const ParamSet& set, ParamId id,
                                          double value) const noexcept {
  return check_param(set, id, value);
}

void Controller::apply_param(ParamId id, double value, double t_s, EventSink& events) noexcept {
  const ParamInfo& info = param_info(id);
  rt::Event e = make_event(rt::EventKind::kParamChange, t_s);
  e.set_name(info.name);
  e.set_text(info.unit);
  e.old_value = params_[id];
  e.new_value = value;
  params_[id] = value;
  events.emit(e);
}

void Controller::set_params(const Command& c, double t_s, CommandResult& r,
                            EventSink& events) noexcept {
  const ParamUpdate& u = staged_params_;
  if (u.id != c.param_update_id || c.param_update_id == 0) {
    r.set(CommandStatus::kInvalid, "name", "no parameter update staged for this command");
    return;
  }
  // The whole resulting set is checked before anything changes: every value or none.
  ParamSet next = params_;
  for (std::size_t i = 0; i < kParamCount; ++i) {
    if (u.given[i]) next.values[i] = u.values.values[i];
  }
  for (std::size_t i = 0; i < kParamCount; ++i) {
    if (!u.given[i]) continue;
    const auto id = static_cast<ParamId>(i);
    const ParamCheck check = check_param_change(next, id, next[id]);
    if (check != ParamCheck::kOk) {
      char text[120];
      std::snprintf(text, sizeof text, "%s: %s; nothing was changed", param_info(id).name.data(),
                    to_string(check).data());
      r.set(CommandStatus::kInvalid, param_info(id).name, text);
      return;
    }
  }
  char reason[sizeof r.message - 60];
  if (status_.mode != Mode::kDisabled) {
    const ParamId low =
        first_unsupported(support_floors(support_need_Nm_), next, reason, sizeof reason);
    if (low < ParamId::kCount) {
      char text[sizeof r.message];
      std::snprintf(text, sizeof text,
                    "refused while the drives are enabled: %s; nothing was changed", reason);
      r.set(CommandStatus::kRefused, param_info(low).name, text);
      return;
    }
  }
  for (std::size_t i = 0; i < kParamCount; ++i) {
    const auto id = static_cast<ParamId>(i);
    if (u.given[i] && next[id] != params_[id]) apply_param(id, next[id], t_s, events);
  }
}

bool Controller::all_enabled(const RobotFeedback& fb) const noexcept {
  return std::all_of(fb.enabled.begin(), fb.enabled.end(), [](bool e) { return e; });
}

void Controller::begin_motion(const RobotFeedback& fb) noexcept {
  margin_floor_ = std::min(params_[ParamId::kMarginStop], walls_.worst_margin - 0.02);
  status_.reference = fb.theta;
  hold_pose_ = measured_.pose;
  beta3_.reset(measured_.beta[2]);
  const double g = std::clamp(measured_.gripper.opening_m, geometry_.grip_min, geometry_.grip_max);
  status_.gripper_command_m = g;
  status_.gripper_reference_m = g;
  status_.offset_reference_m = measured_.gripper.offset_m;
}

void Controller::ramp_gripper(double dt_s) noexcept {
  const double step = params_[ParamId::kGripperSpeed] * dt_s;
  const double error = status_.gripper_command_m - status_.gripper_reference_m;
  status_.gripper_reference_m += std::clamp(error, -step, step);
  // The jaw offset is pulled back to centre (GEOMETRY.md 6.3) at the same speed.
  status_.offset_reference_m -= std::clamp(status_.offset_reference_m, -step, step);
}

void Controller::hold_law(double dt_s, const RobotFeedback& fb, kin::Theta& torque,
                          bool candidate_solved) noexcept {
  kin::Theta reference_rate = kin::Theta::Zero();
  if (candidate_solved || kin::solve_ik_gripper(geometry_, hold_pose_, status_.gripper_reference_m,
                                                status_.offset_reference_m, status_.beta3_target,
                                                candidate_) == kin::KinStatus::kOk) {
    // A moving reference (jog, playback): damp the velocity error, not the velocity, so that
    // the joints follow without lag.
    const bool moving = status_.mode == Mode::kJog || status_.mode == Mode::kPlayback;
    if (moving && feedforward_valid_ && dt_s > 0) {
      const double limit = config_.joint_velocity_limit_rad_s;
      reference_rate =
          ((candidate_.theta - status_.reference) / dt_s).cwiseMax(-limit).cwiseMin(limit);
    }
    feedforward_valid_ = moving;
    status_.reference = candidate_.theta;
  }
  torque = params_[ParamId::kHoldStiffness] * (status_.reference - fb.theta) -
           params_[ParamId::kHoldDamping] * (fb.theta_dot - reference_rate) + status_.gravity_Nm;
}

void Controller::guide_law(const RobotFeedback& fb, kin::Theta& torque) noexcept {
  if (kin::solve_ik_gripper(geometry_, measured_.pose, status_.gripper_reference_m,
                            status_.offset_reference_m, status_.beta3_target,
                            candidate_) == kin::KinStatus::kOk) {
    update_reference(candidate_.theta, fb.theta_dot, params_[ParamId::kVelocityThreshold],
                     params_[ParamId::kPositionThreshold], status_.reference);
  }
  kin::Wrench damping;
  damping.head<3>() = -params_[ParamId::kGuideDampingLinear] * status_.twist.head<3>();
  damping.tail<3>() = -params_[ParamId::kGuideDampingAngular] * status_.twist.tail<3>();
  // Soft speed limits: beyond them every extra m/s (rad/s) is resisted steeply.
  const auto overspeed = [](const kin::Vector3d& v, double limit, double gain) -> kin::Vector3d {
    const double speed = v.norm();
    if (speed <= limit) return kin::Vector3d::Zero();
    return -gain * (speed - limit) * v / speed;
  };
  damping.head<3>() += overspeed(status_.twist.head<3>(), params_[ParamId::kGuideSpeedLimit],
                                 config_.overspeed_damping_Ns_m);
  damping.tail<3>() += overspeed(status_.twist.tail<3>(), params_[ParamId::kGuideAngularSpeedLimit],
                                 config_.overspeed_damping_Nms_rad);
  torque = params_[ParamId::kGuideStiffness] * (status_.reference - fb.theta) -
           params_[ParamId::kGuideJointDamping] * fb.theta_dot +
           kin::joint_torques_for_wrench(measured_, damping) + status_.gravity_Nm +
           redundancy_damping(fb, params_[ParamId::kRedundancyDamping]);
}

kin::Theta Controller::redundancy_damping(const RobotFeedback& fb, double gain_Nms) noexcept {
  // The joint motion that moves the platform with beta held fixed; the rest of theta_dot only
  // turns the redundant links. Damping that rest steadies beta without resisting the operator.
  kin::Theta pose_rates;
  if (kin::inverse_velocity(geometry_, measured_, status_.twist, kin::Beta::Zero(), pose_rates) !=
      kin::KinStatus::kOk) {
    return kin::Theta::Zero();
  }
  return -gain_Nms * (fb.theta_dot - pose_rates);
}

void Controller::stop_law(const RobotFeedback& fb, kin::Theta& torque) noexcept {
  // Damped stop: no stiffness on the pose, damping only; the redundant angles stay pulled to
  // their targets, since nothing else keeps the platform out of a type II singularity. Only the
  // configuration's stop gains: no live parameter can weaken the stop.
  torque = -config_.stop_damping_Nms * fb.theta_dot + status_.gravity_Nm;
  if (!status_.kinematics_ok) return;
  if (kin::solve_ik_gripper(geometry_, measured_.pose, status_.gripper_reference_m,
                            status_.offset_reference_m, status_.beta3_target,
                            candidate_) == kin::KinStatus::kOk) {
    status_.reference = candidate_.theta;
    torque += config_.stop_redundancy_stiffness_Nm_rad * (status_.reference - fb.theta) +
              redundancy_damping(fb, config_.stop_redundancy_damping_Nms);
  }
}

void Controller::supervise(double t_s, double dt_s, const RobotFeedback& fb,
                           EventSink& events) noexcept {
  (void)dt_s;
  const Mode mode = status_.mode;
  if (t_s - overrun_window_t_s_ >= 1.0) {
    overrun_window_t_s_ = t_s;
    overruns_window_start_ = fb.overruns;
  }
  if (!is_motion_mode(mode) || fault_reset_pending_) return;
  // A bus that is off silences its drives too: the bus is the cause to name.
  if (fb.bus_fault) {
    FaultDetail detail;
    detail.set_subject(fb.bus_fault_name.empty() ? std::string_view("bus") : fb.bus_fault_name);
    return raise_fault(FaultCode::kBusFault, t_s, events, detail);
  }
  if (fb.silent) {
    const auto lost = std::find(fb.lost.begin(), fb.lost.end(), true);
    if (lost == fb.lost.end()) return raise_fault(FaultCode::kDriveSilent, t_s, events);
    const int j = static_cast<int>(lost - fb.lost.begin());
    return raise_fault(FaultCode::kDriveSilent, t_s, events,
                       motor_detail("drive_", j, std::nan(""), std::nan("")));
  }
  if (any_drive_faulted(fb)) return raise_drive_fault(fb, t_s, events);
  if (config_.overrun_budget_per_s >= 0 &&
      fb.overruns - overruns_window_start_ >
          static_cast<std::uint64_t>(config_.overrun_budget_per_s)) {
    return raise_fault(FaultCode::kOverrunBudget, t_s, events);
  }
  if (status_.enabling) return;
  if (!status_.kinematics_ok) return raise_fault(FaultCode::kKinematicsFailed, t_s, events);
  if (walls_.violation != FaultCode::kNone) {
    return raise_fault(walls_.violation, t_s, events, walls_.violation_detail);
  }
  if (mode != Mode::kGuide) {
    const kin::Theta error = status_.reference - fb.theta;
    const int j = largest_at(error);
    if (std::abs(error[j]) > params_[ParamId::kTrackingErrorMax]) {
      return raise_fault(
          FaultCode::kTrackingError, t_s, events,
          motor_detail("theta_", j, std::abs(error[j]), params_[ParamId::kTrackingErrorMax]));
    }
  }
  const int strongest = largest_at(status_.external_torque_Nm);
  const double external = std::abs(status_.external_torque_Nm[strongest]);
  if ((mode == Mode::kJog || mode == Mode::kPlayback) &&
      external > params_[ParamId::kCollisionTorque]) {
    return raise_fault(
        FaultCode::kCollision, t_s, events,
        motor_detail("external_torque_", strongest, status_.external_torque_Nm[strongest],
                     params_[ParamId::kCollisionTorque]));
  }
  const bool contact = mode != Mode::kGuide && external > params_[ParamId::kContactTorque];
  if (contact && !status_.contact) {
    rt::Event e = make_event(rt::EventKind::kContact, t_s);
    e.set_name("contact");
    e.new_value = external;
    e.set_text("estimated external torque above contact_torque");
    events.emit(e);
  }
  status_.contact = contact;
}

void Controller::finish_torque(double dt_s, const kin::Theta& wanted, bool stopping,
                               ControllerOutput& out) noexcept {
  // The damped stop has its own limits; otherwise the live ones, but the clamp never cuts into
  // the torque that carries the platform (support_floor.hpp).
  const double ceiling = param_info(ParamId::kTorqueLimit).max;
  const double step =
      (stopping ? config_.stop_torque_rate_Nm_s : params_[ParamId::kTorqueRateLimit]) * dt_s;
  kin::Theta tau = wanted;
  for (int j = 0; j < 9; ++j) {
    const double limit =
        stopping ? config_.stop_torque_limit_Nm
                 : support_clamp_Nm(params_[ParamId::kTorqueLimit], status_.gravity_Nm[j], ceiling);
    double v = std::isfinite(tau[j]) ? tau[j] : 0.0;
    v = std::clamp(v, -limit, limit);
    const double previous = status_.torque_Nm[j];
    tau[j] = std::clamp(v, previous - step, previous + step);
  }
  status_.torque_Nm = tau;
  out.torque_Nm = tau;
}

void Controller::cycle(double t_s, double dt_s, const RobotFeedback& fb, ControllerOutput& out,
                       EventSink& events) noexcept {
  last_positions_known_ = fb.positions_known;
  const bool finite = fb.theta.allFinite() && fb.theta_dot.allFinite();
  status_.kinematics_ok =
      finite && kin::update_from_joints(geometry_, fb.theta, measured_) == kin::KinStatus::kOk;
  if (status_.kinematics_ok) {
    status_.twist = measured_.forward_velocity_map * fb.theta_dot;
    status_.gravity_Nm = kin::gravity_compensation_torques(measured_, config_.payload);
    support_need_Nm_ = controller::support_need_Nm(status_.gravity_Nm);
    // Started (or re-enabled) below the stop level, the robot may only climb out: the level
    // that faults follows the margin upwards until it is back at margin_stop.
    const double stop = params_[ParamId::kMarginStop];
    margin_floor_ = std::min(stop, std::max(margin_floor_, walls_.worst_margin - 0.02));
    evaluate_walls(geometry_, config_, measured_, fb.theta_dot, params_[ParamId::kMarginWarn],
                   margin_floor_, walls_);
  } else {
    status_.twist.setZero();
    status_.gravity_Nm.setZero();
    // Where the robot is is unknown: only the motors' peak is sure to carry it.
    support_need_Nm_ = param_info(ParamId::kTorqueLimit).max / kTorqueHeadroom;
    walls_ = WallResult{};
  }
  status_.worst_margin = walls_.worst_margin;
  status_.singularity_wall_active = walls_.singularity_wall_active;
  if (!finite && is_motion_mode(status_.mode)) {
    raise_fault(FaultCode::kNonFiniteFeedback, t_s, events);
  }
  supervise(t_s, dt_s, fb, events);
  if (shutting_down_ && status_.mode == Mode::kHold &&
      (t_s - shutdown_since_s_ > 0.3 || fb.theta_dot.cwiseAbs().maxCoeff() < 0.05)) {
    set_mode(Mode::kDisabled, t_s, events);
  }

  // A fault reset is requested for at least a few cycles (the drives act on the rising edge of
  // controlword bit 7, one cycle later) and until every drive reports clear, for at most 1 s.
  if (fault_reset_pending_ && t_s - fault_reset_since_s_ > 0.01 &&
      (!(fb.silent || any_drive_faulted(fb)) || t_s - fault_reset_since_s_ > 1.0)) {
    fault_reset_pending_ = false;
  }

  kin::Theta wanted = kin::Theta::Zero();
  bool stopping = false;  // the damped stop commands this cycle
  switch (status_.mode) {
    case Mode::kDisabled: {
      out.drives = fault_reset_pending_ ? DriveRequest::kFaultReset : DriveRequest::kDisable;
      status_.enabling = false;
      if (finite) status_.reference = fb.theta;
      status_.torque_Nm.setZero();  // the power stage is off: nothing to ramp from
      break;
    }
    case Mode::kFault: {
      out.drives = any_drive_faulted(fb) ? DriveRequest::kDisable : DriveRequest::kEnable;
      if (finite) stop_law(fb, wanted);
      stopping = true;
      break;
    }
    case Mode::kHold:
    case Mode::kGuide:
    case Mode::kJog:
    case Mode::kPlayback: {
      out.drives = fault_reset_pending_ ? DriveRequest::kFaultReset : DriveRequest::kEnable;
      if (fault_reset_pending_ || !all_enabled(fb)) {
        if (!status_.enabling) {
          status_.enabling = true;
          enabling_since_s_ = t_s;
        }
        // Drives already enabled keep the robot in a damped stop until all are back.
        if (finite) stop_law(fb, wanted);
        stopping = true;
        if (t_s - enabling_since_s_ > config_.enable_timeout_s) {
          raise_fault(FaultCode::kDriveFault, t_s, events);
        }
        break;
      }
      if (!status_.kinematics_ok) break;  // the supervisor raises the fault
      if (status_.enabling) {
        status_.enabling = false;
        begin_motion(fb);
      }
      ramp_gripper(dt_s);
      const kin::Beta beta_grip = kin::beta_from_gripper(
          geometry_, status_.gripper_reference_m, status_.offset_reference_m, status_.beta3_target);
      status_.beta3_target = beta3_.update(
          geometry_, params_[ParamId::kBeta3Mode] >= 0.5, params_[ParamId::kBeta3Target],
          params_[ParamId::kBeta3Rate], dt_s, beta_grip[0], beta_grip[1]);
      if (status_.mode == Mode::kGuide) {
        guide_law(fb, wanted);
      } else if (status_.mode == Mode::kJog) {
        jog_law(t_s, dt_s, fb, wanted, events);
      } else if (status_.mode == Mode::kPlayback) {
        playback_law(t_s, dt_s, fb, wanted, events);
      } else {
        hold_law(dt_s, fb, wanted);
      }
      wanted += walls_.torque_Nm;
      break;
    }
  }
  if (status_.mode == Mode::kDisabled) {
    out.torque_Nm.setZero();
  } else {
    finish_torque(dt_s, wanted, stopping, out);
  }
  publish_playback();
  const double alpha = dt_s / (config_.external_torque_filter_s + dt_s);
  const kin::Theta raw = -(status_.torque_Nm - status_.gravity_Nm);
  status_.external_torque_Nm += alpha * (raw - status_.external_torque_Nm);
}

}  // namespace krhr::controller
