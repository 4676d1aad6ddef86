#pragma once

#include <array>
#include <cstddef>

#include "control/controller/event_sink.hpp"
#include "control/rt/event.hpp"
#include "control/sim/sim_fault.hpp"
#include "control/sim/simulated_robot.hpp"

namespace krhr::rt {

// The faults to rehearse on the simulated robot, on the control thread: each begins at its
// time (switching its condition on in the simulated drives or bus) and its cause ends after
// its duration. Fixed capacity, allocation-free. Every beginning and end is an event
// (`operator_action` "sim_fault", the text starting "simulation:"), so a session's log always
// tells a rehearsed fault from a real one.
class SimFaultSchedule {
 public:
  static constexpr std::size_t kCapacity = 16;

  // False when kCapacity faults are pending or active already.
  bool add(const sim::SimFault& fault, Actor actor) noexcept;
  // Begins what is due at `t_s` and ends what has lasted its duration.
  void advance(double t_s, sim::SimulatedRobot& robot, controller::EventSink& events) noexcept;
  [[nodiscard]] std::size_t pending_or_active() const noexcept;

 private:
  enum class State : std::uint8_t { kFree, kPending, kActive };
  struct Entry {
    sim::SimFault fault;
    Actor actor = Actor::kSystem;
    State state = State::kFree;
    double end_s = 0;
  };
  void begin(Entry& e, double t_s, sim::SimulatedRobot& robot,
             controller::EventSink& events) noexcept;
  void end(Entry& e, double t_s, sim::SimulatedRobot& robot,
           controller::EventSink& events) noexcept;
  std::array<Entry, kCapacity> entries_{};
};

}  // namespace krhr::rt
