#pragma once

#include <memory>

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

}  // namespace krhr::test
