#pragma once

#include "control/controller/command.hpp"
#include "control/controller/trajectory/planned_path.hpp"
#include "control/rt/event.hpp"
#include "control/rt/sample.hpp"
#include "control/rt/seqlock.hpp"
#include "control/rt/spsc_ring.hpp"
#include "control/rt/state_snapshot.hpp"
#include "control/sim/sim_fault.hpp"

namespace krhr::rt {

// Every hand-off between the control thread and the rest of the process. All bounded, all
// lock-free on the control thread's side; every overflow is counted by the ring itself.
struct StationChannels {
  explicit StationChannels(std::size_t sample_capacity = 8192) : samples(sample_capacity) {}

  SpscRing<controller::Command> commands{256};  // server -> control
  // server -> control: checked paths, pushed before the kPlay / kMoveToStart naming them.
  SpscRing<trajectory::PlannedPath> paths{4};
  // server -> control: parameter updates, pushed before the kSetParams naming them.
  SpscRing<controller::ParamUpdate> param_updates{4};
  // server -> control: faults to inject in simulation, pushed before the kSimFault naming them.
  SpscRing<sim::SimFault> sim_faults{8};
  SpscRing<controller::CommandResult> results{256};  // control -> server
  SpscRing<Event> events_for_store{1024};            // control -> logger
  SpscRing<Event> events_for_server{1024};           // control -> server
  SpscRing<Sample> samples;                          // control -> logger (every cycle)
  SeqLock<StateSnapshot> state;                      // control -> anyone (latest)
};

}  // namespace krhr::rt
