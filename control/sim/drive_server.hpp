#pragma once

#include <poll.h>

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
// outside bus per bus of the drive plan, joined by a BusBridge. Each turn of the loop waits up
// to `poll_step` for a frame, lets the drives' timers and the buses catch up with the wall
// clock, then moves the frames that arrived onto the simulated buses; the drives' answers go
// out at once.
//
// The mechanics advance one control period per SYNC the master sends (the first bus to see
// SYNC k steps them; the others see the same instant), so the robot lives through exactly the
// master's cycles: when the master stalls, the robot waits with it instead of falling under
// the torque it last commanded, and after a stall of this process the SYNCs queued meanwhile
// replay the periods in order. Without SYNC (bring-up) the robot rests on its parking support
// anyway.
//
// A stall of this process is not replayed on the timers either: they catch up by at most
// `max_catch_up` per turn, so no drive sees the host's heartbeats late because of a stall of its
// own simulator. From outside such a stall looks like drives that were silent for that long,
// which is what it is.
class DriveServer {
 public:
  struct Options {
    std::chrono::nanoseconds poll_step = std::chrono::microseconds(100);
    std::chrono::nanoseconds max_catch_up = std::chrono::milliseconds(20);
    // File descriptors of the outside buses (UdpCanBus::fd(), SocketCanBus::fd()): the loop then
    // wakes for a frame on any bus; without them it waits on the first bus only.
    std::vector<int> wait_fds;
  };
  struct Stats {
    std::uint64_t turns = 0;
    std::uint64_t stalls = 0;  // turns whose wall-clock gap exceeded max_catch_up
    std::chrono::nanoseconds longest_gap{0};
    std::chrono::nanoseconds longest_gap_ended{0};  // `served` when the longest gap ended
    std::chrono::nanoseconds paused{0};  // wall-clock time not simulated because of stalls
    std::chrono::nanoseconds served{0};  // wall-clock time served
    std::uint64_t mechanics_steps = 0;   // control periods of mechanics (one per SYNC)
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

  void on_sync(std::size_t bus) noexcept;
  void wait_for_frames() noexcept;

  SimulatedRobot& robot_;
  Options options_;
  std::vector<std::unique_ptr<BusBridge>> bridges_;
  std::vector<std::uint64_t> syncs_;  // per bus
  std::vector<pollfd> poll_fds_;
  Stats stats_;
};

}  // namespace krhr::sim
