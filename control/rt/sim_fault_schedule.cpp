#include "control/rt/sim_fault_schedule.hpp"

#include <cstdio>

namespace krhr::rt {

using sim::SimFaultKind;

bool SimFaultSchedule::add(const sim::SimFault& fault, Actor actor) noexcept {
  for (Entry& e : entries_) {
    if (e.state != State::kFree) continue;
    e.fault = fault;
    e.actor = actor;
    e.state = State::kPending;
    return true;
  }
  return false;
}

std::size_t SimFaultSchedule::pending_or_active() const noexcept {
  std::size_t n = 0;
  for (const Entry& e : entries_)
    n += e.state != State::kFree ? 1 : 0;
  return n;
}

void SimFaultSchedule::advance(double t_s, sim::SimulatedRobot& robot,
                               controller::EventSink& events) noexcept {
  for (Entry& e : entries_) {
    if (e.state == State::kPending && e.fault.at_s <= t_s) begin(e, t_s, robot, events);
    if (e.state == State::kActive && t_s >= e.end_s) end(e, t_s, robot, events);
  }
}

void SimFaultSchedule::begin(Entry& e, double t_s, sim::SimulatedRobot& robot,
                             controller::EventSink& events) noexcept {
  const sim::SimFault& f = e.fault;
  const bool on_drive = f.joint >= 0 && static_cast<std::size_t>(f.joint) < robot.drive_count();
  const auto buses = robot.virtual_buses();
  switch (f.kind) {
    case SimFaultKind::kDriveEmcy:
      if (!on_drive) break;
      // A transient overcurrent: the drive faults and reports it; the cause is gone at once,
      // the CiA 402 fault stays latched until the fault reset.
      robot.drive(static_cast<std::size_t>(f.joint))
          .set_fault(sim::InjectedFault::kOvercurrent, true);
      robot.drive(static_cast<std::size_t>(f.joint))
          .set_fault(sim::InjectedFault::kOvercurrent, false);
      break;
    case SimFaultKind::kSilent:
      if (on_drive)
        robot.drive(static_cast<std::size_t>(f.joint))
            .set_fault(sim::InjectedFault::kSilence, true);
      break;
    case SimFaultKind::kBusOff:
      if (f.bus < buses.size()) buses[f.bus]->set_bus_off(true);
      break;
    case SimFaultKind::kEncoderNoise:
      if (on_drive)
        robot.drive(static_cast<std::size_t>(f.joint)).set_encoder_noise(sim::kEncoderNoiseCounts);
      break;
    case SimFaultKind::kTorqueSaturation:
      if (on_drive)
        robot.drive(static_cast<std::size_t>(f.joint))
            .set_torque_saturation(sim::kTorqueSaturationPermille);
      break;
  }
  e.end_s = t_s + f.duration_s;
  e.state = f.duration_s > 0 ? State::kActive : State::kFree;

  Event ev;
  ev.t_s = t_s;
  ev.kind = EventKind::kOperatorAction;
  ev.actor = e.actor;
  ev.detail = f.node;
  ev.new_value = f.duration_s;
  ev.set_name("sim_fault");
  char words[112];
  (void)sim::describe_into(f, words);
  char text[160];
  std::snprintf(text, sizeof text, "simulation: injected %s", words);
  ev.set_text(text);
  events.emit(ev);
}

void SimFaultSchedule::end(Entry& e, double t_s, sim::SimulatedRobot& robot,
                           controller::EventSink& events) noexcept {
  const sim::SimFault& f = e.fault;
  const bool on_drive = f.joint >= 0 && static_cast<std::size_t>(f.joint) < robot.drive_count();
  const auto buses = robot.virtual_buses();
  const char* what = "its cause ended";
  switch (f.kind) {
    case SimFaultKind::kDriveEmcy:
      break;
    case SimFaultKind::kSilent:
      if (on_drive)
        robot.drive(static_cast<std::size_t>(f.joint))
            .set_fault(sim::InjectedFault::kSilence, false);
      what = "the node answers again";
      break;
    case SimFaultKind::kBusOff:
      if (f.bus < buses.size()) buses[f.bus]->set_bus_off(false);
      what = "the bus restarted";
      break;
    case SimFaultKind::kEncoderNoise:
      if (on_drive) robot.drive(static_cast<std::size_t>(f.joint)).set_encoder_noise(0);
      what = "the encoder counts cleanly again";
      break;
    case SimFaultKind::kTorqueSaturation:
      if (on_drive) robot.drive(static_cast<std::size_t>(f.joint)).set_torque_saturation(0);
      what = "the drive applies its full torque again";
      break;
  }
  e.state = State::kFree;

  Event ev;
  ev.t_s = t_s;
  ev.kind = EventKind::kOperatorAction;
  ev.actor = Actor::kSystem;
  ev.detail = f.node;
  ev.set_name("sim_fault_end");
  char text[160];
  std::snprintf(text, sizeof text, "simulation: %s %s on %s (reset_fault to go on)",
                sim::to_string(f.kind).data(), what, f.where.data());
  ev.set_text(text);
  events.emit(ev);
}

}  // namespace krhr::rt
