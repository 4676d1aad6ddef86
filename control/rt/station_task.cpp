#include "control/rt/station_task.hpp"

#include <algorithm>

#include "control/canopen/emcy.hpp"
#include "control/rt/kinematics_snapshot.hpp"

namespace krhr::rt {
namespace {

template <std::size_t N>
void copy9(const kin::Theta& v, std::array<double, N>& out) noexcept {
  for (int j = 0; j < 9; ++j)
    out[static_cast<std::size_t>(j)] = v[j];
}

}  // namespace

// The controller's events go to the logger and to the server, each through its own ring.
class StationTask::Sink final : public controller::EventSink {
 public:
  explicit Sink(StationTask& task) : task_(task) {}
  void emit(const Event& e) noexcept override { task_.emit(e); }

 private:
  StationTask& task_;
};

StationTask::StationTask(controller::Controller& controller, canopen::DriveSet& drives,
                         sim::SimulatedRobot* sim, StationChannels& channels,
                         bool reference_at_parking, const canopen::BusPlan* plan)
    : controller_(controller),
      drives_(drives),
      sim_(sim),
      channels_(channels),
      reference_at_parking_(reference_at_parking) {
  // Cycles start on the simulation's physics steps, so each step is one period of the loop.
  if (sim_ != nullptr) {
    const auto step = sim_->step();
    sim_origin_ = (sim_->now() + step - std::chrono::nanoseconds(1)) / step * step;
  }
  for (std::size_t b = 0; plan != nullptr && b < plan->buses.size() && b < 4; ++b)
    worst_cycle_us_[b] = plan->buses[b].worst_cycle_us;
  window_feedback_us_.fill(-1);
  last_window_feedback_us_.fill(-1);
}

void StationTask::emit(const Event& e) noexcept {
  (void)channels_.events_for_store.push(e);
  (void)channels_.events_for_server.push(e);
}

void StationTask::forward_drive_events(double t_s) noexcept {
  for (const canopen::DriveEvent& d : drives_.events().items()) {
    Event e;
    e.t_s = t_s;
    e.kind = d.kind == canopen::DriveEventKind::kEmcy ? EventKind::kEmcy : EventKind::kDrive;
    e.code = static_cast<std::int32_t>(d.code);
    e.detail = d.node_id;
    e.new_value = d.drive;
    e.set_name(canopen::to_string(d.kind));
    e.set_text(d.text);
    emit(e);
  }
}

void StationTask::collect(const CycleInfo& info, controller::RobotFeedback& fb) noexcept {
  drives_.begin_cycle();
  (void)drives_.collect_feedback();
  if (reference_at_parking_ && !drives_.positions_referenced()) {
    (void)drives_.reference_at_parking_pose();
  }
  const auto feedback = drives_.feedback();
  bool silent = false;
  for (std::size_t j = 0; j < 9 && j < feedback.size(); ++j) {
    const canopen::DriveFeedback& d = feedback[j];
    const int k = static_cast<int>(j);
    fb.theta[k] = d.position_rad;
    fb.theta_dot[k] = d.velocity_rad_s;
    fb.fresh[j] = d.fresh;
    fb.enabled[j] = d.enabled();
    fb.faulted[j] = d.drive_fault();
    fb.emcy_code[j] = d.emcy_code;
    fb.emcy_text[j] = d.emcy_code != 0 ? canopen::emcy_code_text(d.emcy_code) : std::string_view{};
    fb.lost[j] = d.host_fault();
    silent = silent || d.host_fault();
  }
  fb.silent = silent;
  const int off = drives_.first_bus_off();
  fb.bus_fault = off >= 0;
  fb.bus_fault_name =
      off >= 0 ? drives_.bus_name(static_cast<std::size_t>(off)) : std::string_view{};
  fb.positions_known = drives_.positions_referenced();
  fb.overruns = info.timing != nullptr ? info.timing->overruns : 0;
}

void StationTask::apply_commands(double t_s) noexcept {
  Sink sink(*this);
  controller::Command c;
  for (int n = 0; n < 16 && channels_.commands.pop(c); ++n) {
    controller::CommandResult r;
    r.id = c.id;
    if (c.kind == controller::CommandKind::kSimFault) {
      apply_sim_fault(c, r);
    } else if (c.kind == controller::CommandKind::kSimHand ||
               c.kind == controller::CommandKind::kSimHandSpring ||
               c.kind == controller::CommandKind::kSimHandRelease) {
      if (sim_ == nullptr) {
        r.set(controller::CommandStatus::kRefused, "name", "sim_hand exists only in simulation");
      } else {
        sim::HandInput hand;
        if (c.kind == controller::CommandKind::kSimHand) {
          hand.kind = sim::HandInput::Kind::kWrench;
          hand.wrench.force_N = kin::Vector3d(c.vec[0], c.vec[1], c.vec[2]);
          hand.wrench.torque_Nm = kin::Vector3d(c.vec[3], c.vec[4], c.vec[5]);
        } else if (c.kind == controller::CommandKind::kSimHandSpring) {
          hand.kind = sim::HandInput::Kind::kSpring;
          hand.spring_target.p = kin::Vector3d(c.vec[0], c.vec[1], c.vec[2]);
          hand.spring_target.Q =
              Eigen::Quaterniond(c.quat_wxyz[0], c.quat_wxyz[1], c.quat_wxyz[2], c.quat_wxyz[3])
                  .normalized()
                  .toRotationMatrix();
        }
        sim_->set_hand(hand);
      }
    } else {
      if (c.kind == controller::CommandKind::kPlay ||
          c.kind == controller::CommandKind::kMoveToStart) {
        // The path was pushed before its command: take paths until the one it names.
        trajectory::PlannedPath& staged = controller_.path_staging();
        while (staged.id != c.path_id && channels_.paths.pop(staged)) {
        }
      }
      if (c.kind == controller::CommandKind::kSetParams) {
        controller::ParamUpdate& staged = controller_.param_update_staging();
        while (staged.id != c.param_update_id && channels_.param_updates.pop(staged)) {
        }
      }
      controller_.command(c, t_s, r, sink);
    }
    (void)channels_.results.push(r);
  }
}

void StationTask::apply_sim_fault(const controller::Command& c,
                                  controller::CommandResult& r) noexcept {
  // The fault was pushed before its command: take faults until the one it names.
  while (staged_fault_.id != c.sim_fault_id && channels_.sim_faults.pop(staged_fault_)) {
  }
  if (sim_ == nullptr) {
    r.set(controller::CommandStatus::kRefused, "name",
          "sim_fault exists only in simulation: this station runs real drives");
  } else if (staged_fault_.id != c.sim_fault_id) {
    r.set(controller::CommandStatus::kRefused, "name", "the fault to inject did not arrive");
  } else if (!sim_faults_.add(staged_fault_, c.actor)) {
    r.set(controller::CommandStatus::kRefused, "name",
          "16 simulated faults are pending or active already; wait until they have ended");
  }
}

void StationTask::apply_drive_request(controller::DriveRequest request) noexcept {
  switch (request) {
    case controller::DriveRequest::kEnable:
      // Retried every cycle until the drive layer accepts it (positions referenced, no fault).
      if (!enable_accepted_) enable_accepted_ = drives_.enable() == canopen::EnableResult::kOk;
      break;
    case controller::DriveRequest::kDisable:
      if (last_request_ != request) drives_.disable();
      enable_accepted_ = false;
      break;
    case controller::DriveRequest::kFaultReset:
      if (last_request_ != request) drives_.fault_reset();
      enable_accepted_ = false;
      break;
  }
  last_request_ = request;
}

void StationTask::publish(const CycleInfo& info, double t_s) noexcept {
  const controller::ControllerStatus& st = controller_.status();
  const kin::KinematicsState& k = controller_.measured();
  const controller::ParamSet& params = controller_.params();
  StateSnapshot s;
  s.t_s = t_s;
  s.seq = info.seq;
  s.mode = st.mode;
  s.fault_code = static_cast<std::uint16_t>(st.fault);
  s.fault_detail = st.fault_detail;
  s.enabling = st.enabling;
  s.kinematics_ok = st.kinematics_ok;
  s.simulated = sim_ != nullptr;
  copy_kinematics(k, s);
  s.gripper_command_m = st.gripper_command_m;
  s.beta3_target = st.beta3_target;
  s.margin_warn = params[controller::ParamId::kMarginWarn];
  s.margin_stop = params[controller::ParamId::kMarginStop];
  s.worst_margin = st.worst_margin;
  s.singularity_wall = st.singularity_wall_active;
  s.contact = st.contact;
  s.playback_state = static_cast<std::uint8_t>(st.playback);
  s.playback_to_start = st.to_start;
  s.playback_waypoint = st.playback_waypoint;
  s.playback_progress = st.playback_progress;
  s.speed_scale = st.speed_scale;
  copy9(feedback_.theta, s.theta);
  copy9(feedback_.theta_dot, s.theta_dot);
  copy9(st.torque_Nm, s.torque_Nm);
  copy9(st.reference, s.reference);
  copy9(st.external_torque_Nm, s.external_torque_Nm);
  if (sim_ != nullptr) {
    const sim::HandWrench& hand = sim_->last_hand_wrench();
    s.hand_active = sim_->hand().kind != sim::HandInput::Kind::kNone;
    for (int a = 0; a < 3; ++a) {
      s.hand_force_N[static_cast<std::size_t>(a)] = hand.force_N[a];
      s.hand_torque_Nm[static_cast<std::size_t>(a)] = hand.torque_Nm[a];
    }
  }

  if (info.timing != nullptr) {
    const LoopTiming& t = *info.timing;
    s.timing.rate_hz = t.rate_hz;
    s.timing.latency_p99_us = t.latency.quantile_us(0.99);
    s.timing.latency_max_us = t.latency.max_us();
    s.timing.compute_mean_us = t.compute.mean_us();
    s.timing.compute_max_us = t.compute.max_us();
    s.timing.overruns = t.overruns;
    s.timing.cycles = t.cycles;
    s.timing.cycle_compute_us = t.last_compute_us;
  }
  s.timing.cycle_latency_us = info.latency_us;
  const auto feedback = drives_.feedback();
  for (std::size_t j = 0; j < 9 && j < feedback.size(); ++j) {
    s.drives[j].state = static_cast<std::uint8_t>(feedback[j].state);
    s.drives[j].fresh = feedback[j].fresh;
    s.drives[j].fault = feedback[j].drive_fault() || feedback[j].host_fault();
  }
  s.bus_load = bus_load_;
  s.bus_count = static_cast<std::uint8_t>(sim_ != nullptr ? sim_->virtual_buses().size() : 0);
  s.bus_timing_count = static_cast<std::uint8_t>(std::min<std::size_t>(drives_.bus_count(), 4));
  for (std::size_t b = 0; b < s.bus_timing_count; ++b) {
    const canopen::BusFeedbackTiming& t = drives_.bus_timing(b);
    BusTimingSnapshot& out = s.bus_timing[b];
    out.feedback_deadline_us = 1e-3 * static_cast<double>(t.deadline.count());
    out.last_feedback_us = last_window_feedback_us_[b];
    out.max_feedback_us =
        t.max_arrival.count() < 0 ? -1.0 : 1e-3 * static_cast<double>(t.max_arrival.count());
    out.worst_cycle_us = worst_cycle_us_[b];
    out.late_frames = t.late_frames;
  }
  s.samples_dropped = channels_.samples.dropped();
  s.events_dropped = channels_.events_for_store.dropped() + channels_.events_for_server.dropped();
  channels_.state.store(s);

  (void)channels_.samples.push(sample_of(s));
}

void StationTask::cycle(const CycleInfo& info) noexcept {
  if (cycles_ == 0) origin_ = info.deadline;
  // Session time follows the deadlines, so skipped periods show as gaps, not as slow time.
  const double t_s = static_cast<double>((info.deadline - origin_).count()) * 1e-9;
  if (sim_ != nullptr) {
    // Lockstep: the simulated world lives through executed cycles only, so a stall of the host
    // (a skipped period) pauses it instead of making it jump.
    sim_->advance_to(sim_origin_ + sim_->step() * static_cast<std::int64_t>(cycles_));
  }
  collect(info, feedback_);
  forward_drive_events(t_s);
  apply_commands(t_s);
  Sink sink(*this);
  if (sim_ != nullptr) sim_faults_.advance(t_s, *sim_, sink);
  controller_.cycle(t_s, info.period_s, feedback_, output_, sink);
  apply_drive_request(output_.drives);
  (void)drives_.send_commands(
      std::span<const double>(output_.torque_Nm.data(), static_cast<std::size_t>(9)));
  for (std::size_t b = 0; b < drives_.bus_count() && b < window_feedback_us_.size(); ++b) {
    const auto arrival = drives_.bus_timing(b).last_arrival;
    if (arrival.count() >= 0)
      window_feedback_us_[b] =
          std::max(window_feedback_us_[b], 1e-3 * static_cast<double>(arrival.count()));
  }
  if (info.seq % 100 == 99) {
    last_window_feedback_us_ = window_feedback_us_;
    window_feedback_us_.fill(-1);
    if (sim_ != nullptr) {
      const auto window =
          std::chrono::nanoseconds(static_cast<std::int64_t>(100 * info.period_s * 1e9));
      auto buses = sim_->virtual_buses();
      for (std::size_t b = 0; b < buses.size() && b < bus_load_.size(); ++b) {
        bus_load_[b] = buses[b]->take_load(window);
      }
    }
  }
  publish(info, t_s);
  ++cycles_;
}

}  // namespace krhr::rt
