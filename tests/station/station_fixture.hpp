#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "control/kinematics/geometry.hpp"
#include "control/rt/station.hpp"

namespace krhr::test {

// Default robot, simulated drives and physics, stepped clock: the station of `krhr --sim`
// run faster than real time.
inline rt::StationSettings default_sim_settings() {
  rt::StationSettings s;
  s.geometry = kin::default_geometry();
  return s;
}

// Posts a command and runs one cycle so that it is applied; returns the controller's answer.
inline controller::CommandResult apply(rt::Station& station, controller::Command c) {
  static std::uint64_t next_id = 1;
  c.id = next_id++;
  station.post(c);
  station.run_cycles(1);
  controller::CommandResult r;
  controller::CommandResult last;
  last.id = 0;
  while (station.channels().results.pop(r))
    last = r;
  return last;
}

inline controller::Command set_mode(controller::Mode m) {
  controller::Command c;
  c.kind = controller::CommandKind::kSetMode;
  c.mode = m;
  return c;
}

inline controller::Command param_command(controller::ParamId id, double value) {
  controller::Command c;
  c.kind = controller::CommandKind::kSetParam;
  c.param = id;
  c.value = value;
  return c;
}

// A simulated station that has run its start-up (hold), with the hand of the simulation.
class SimStationTest : public ::testing::Test {
 protected:
  SimStationTest() : station_(default_sim_settings()) { station_.run_for(0.3); }
  rt::StateSnapshot state() { return station_.channels().state.load(); }
  sim::SimulatedRobot& sim() { return *station_.sim(); }
  controller::CommandStatus set_param(controller::ParamId id, double v) {
    return apply(station_, param_command(id, v)).status;
  }
  void push(const kin::Vector3d& force, const kin::Vector3d& torque = kin::Vector3d::Zero()) {
    sim::HandInput h;
    h.kind = sim::HandInput::Kind::kWrench;
    h.wrench.force_N = force;
    h.wrench.torque_Nm = torque;
    sim().set_hand(h);
  }
  void release() { sim().set_hand(sim::HandInput{}); }
  // Every event the control thread reported since the last call.
  std::vector<rt::Event> drain_events() {
    std::vector<rt::Event> out;
    rt::Event e;
    while (station_.channels().events_for_server.pop(e))
      out.push_back(e);
    return out;
  }

  rt::Station station_;
};

}  // namespace krhr::test
