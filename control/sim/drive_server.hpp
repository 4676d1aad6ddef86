#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "control/can/can_bus.hpp"
#include "control/sim/bus_bridge.hpp"
#include "control/sim/simulated_robot.hpp"

namespace krhr::sim {

// Serves the simulated robot's drives to an outside CANopen master (`krhr sim-drives`): one
// outside bus per bus of the drive plan, joined by a BusBridge, and simulated time driven by
// the wall clock. Each turn of the loop waits up to `poll_step` for a frame, lets simulated
// time catch up with the wall clock (drives' timers, buses, and the mechanics in whole control
// periods), then moves the frames that arrived onto the simulated buses; the drives' answers
// go out at once.
//
// A stall of this process (the host was busy) is not replayed: simulated time catches up by at
// most `max_catch_up` per turn, so the world pauses instead of jumping. From outside that looks
// like drives that were silent for the stall, which is what it is; inside, no drive sees the
// host's heartbeats late because of a stall of its own simulator.
class DriveServer {
 public:
  struct Options {
    std::chrono::nanoseconds poll_step = std::chrono::microseconds(100);
    std::chrono::nanoseconds max_catch_up = std::chrono::milliseconds(20);
  };
  struct Stats {
    std::uint64_t turns = 0;
    std::uint64_t stalls = 0;  // turns whose wall-clock gap exceeded max_catch_up
    std::chrono::nanoseconds longest_gap{0};
    std::chrono::nanoseconds paused{0};  // wall-clock time not simulated because of stalls
    std::chrono::nanoseconds served{0};  // wall-clock time served
  };

  // `outside[i]` serves robot.virtual_buses()[i]. Throws std::invalid_argument when the counts
  // differ.
  DriveServer(SimulatedRobot& robot, std::span<can::CanBus* const> outside)
      : DriveServer(robot, outside, Options{}) {}
  DriveServer(SimulatedRobot& robot, std::span<can::CanBus* const> outside, Options options);

  // Serves until `stop` becomes true or `duration` (wall clock) has passed.
  void run(const std::atomic<bool>& stop, std::optional<std::chrono::nanoseconds> duration);

  [[nodiscard]] const Stats& stats() const noexcept { return stats_; }
  [[nodiscard]] const BusBridge& bridge(std::size_t bus) const { return *bridges_.at(bus); }
  [[nodiscard]] std::size_t bus_count() const noexcept { return bridges_.size(); }
  // One line per bus and one for the loop, for the log.
  [[nodiscard]] std::vector<std::string> summary() const;

 private:
  void turn(std::chrono::steady_clock::time_point& last) noexcept;

  SimulatedRobot& robot_;
  Options options_;
  std::vector<std::unique_ptr<BusBridge>> bridges_;
  Stats stats_;
};

}  // namespace krhr::sim
