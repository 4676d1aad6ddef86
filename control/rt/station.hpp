#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/canopen/bring_up.hpp"
#include "control/canopen/bus_plan.hpp"
#include "control/canopen/drive_set.hpp"
#include "control/config/drives_config.hpp"
#include "control/config/robot_config.hpp"
#include "control/controller/controller.hpp"
#include "control/rt/control_loop.hpp"
#include "control/rt/station_channels.hpp"
#include "control/rt/station_task.hpp"
#include "control/sim/robot_dynamics_params.hpp"
#include "control/sim/sim_fault.hpp"
#include "control/sim/simulated_robot.hpp"

namespace krhr::can {
class TraceRecorder;
class TracingBus;
}  // namespace krhr::can

namespace krhr::rt {

// Everything the control side needs to start.
struct StationSettings {
  kin::Geometry geometry;
  config::DrivesConfig drives;
  sim::RobotDynamicsParams physics;
  sim::SimBusTiming sim_timing;  // the simulated drives' SYNC latency (`sim` section)
  controller::ControllerConfig controller;
  // One --can entry per bus of the plan (can::parse_can_endpoint: a SocketCAN interface or
  // udp://HOST:PORT?local=LPORT); empty: simulation.
  std::vector<std::string> can_interfaces;
  std::string can_trace_path;  // empty: no trace
  RealtimeRequest realtime;
  bool allow_non_rt = false;
  // Mode entered when the loop starts: hold (drives enabled, the robot held where it rests) or
  // disabled. Unset: hold in simulation, disabled with real drives (enable explicitly).
  std::optional<controller::Mode> start_mode;
  std::size_t sample_ring_capacity = 8192;
  // Faults to rehearse (--sim-fault), each at its session time; simulation only: with real
  // drives the station refuses to start (std::invalid_argument).
  std::vector<sim::SimFault> sim_faults;
};

// The control side of krhr, set up and owned in one place: buses (SocketCAN or the simulated
// robot's), the optional CAN trace, CANopen bring-up, the drive set, the controller, the
// hand-off channels and the loop. Either stepped from the caller (tests, faster than real
// time, deterministic) or run on its own real-time thread.
class Station {
 public:
  // Builds and brings up the drives. Throws (naming what failed) when the bus plan is refused
  // (canopen::BusPlanRefused: its worst cycle is above 90 % of the period), an interface
  // cannot be opened or a drive does not come up. With simulated drives the plan takes their
  // SYNC latency (sim_timing) as the drive latency.
  explicit Station(StationSettings settings);
  ~Station();
  Station(const Station&) = delete;
  Station& operator=(const Station&) = delete;

  // Stepped operation in the calling thread (simulated time).
  void run_cycles(std::uint64_t cycles) noexcept;
  void run_for(double seconds) noexcept;

  // Real-time operation on the control thread. With real drives and no real-time scheduling,
  // refuses to start (started = false) unless allow_non_rt.
  ControlLoop::StartResult start();
  // Stops motion (hold, torque ramped down, drives disabled and confirmed), ends the control
  // thread, then hands the drives back (canopen::shut_down_drives): pre-operational, host
  // heartbeat watch cleared, so the next start needs no power cycle.
  void shutdown();
  // What shutdown() did with the drives, for the log.
  [[nodiscard]] const std::vector<std::string>& shutdown_report() const noexcept {
    return shutdown_report_;
  }

  // Posts a command as the server would (single producer: callers serialise).
  bool post(const controller::Command& command) noexcept;
  // Stages `fault` and posts the kSimFault command naming it (command.sim_fault_id =
  // fault.id): what the server does for `sim_fault`. Callers serialise, as for post().
  bool post_sim_fault(sim::SimFault fault, controller::Command command) noexcept;

  [[nodiscard]] StationChannels& channels() noexcept { return *channels_; }
  [[nodiscard]] const kin::Geometry& geometry() const noexcept { return settings_.geometry; }
  [[nodiscard]] const StationSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] bool simulated() const noexcept { return sim_ != nullptr; }
  // Only while stepped (or after shutdown): the control thread owns these while it runs.
  [[nodiscard]] sim::SimulatedRobot* sim() noexcept { return sim_.get(); }
  [[nodiscard]] const controller::Controller& controller() const noexcept { return *controller_; }
  [[nodiscard]] canopen::DriveSet& drives() noexcept { return *drives_; }
  [[nodiscard]] const ControlLoop& loop() const noexcept { return *loop_; }
  [[nodiscard]] const canopen::BusPlan& bus_plan() const noexcept { return plan_; }
  [[nodiscard]] const canopen::BringUpReport& bring_up_report() const noexcept { return report_; }
  [[nodiscard]] double period_s() const noexcept { return settings_.drives.period_s(); }

 private:
  StationSettings settings_;
  canopen::BusPlan plan_;
  std::unique_ptr<sim::SimulatedRobot> sim_;
  std::vector<std::unique_ptr<can::CanBus>> real_buses_;
  std::unique_ptr<can::TraceRecorder> trace_;
  std::vector<std::unique_ptr<can::TracingBus>> traced_;
  std::vector<can::CanBus*> buses_;
  std::unique_ptr<canopen::Clock> real_clock_;
  canopen::Clock* clock_ = nullptr;
  canopen::BringUpReport report_;
  std::vector<std::string> shutdown_report_;
  std::unique_ptr<canopen::DriveSet> drives_;
  std::unique_ptr<controller::Controller> controller_;
  std::unique_ptr<StationChannels> channels_;
  std::unique_ptr<StationTask> task_;
  SteppedClock stepped_clock_;
  MonotonicClock monotonic_clock_;
  std::unique_ptr<ControlLoop> loop_;
  std::unique_ptr<ControlLoop> stepped_loop_;
  bool threaded_ = false;
  std::uint64_t next_sim_fault_id_ = 1;
};

}  // namespace krhr::rt
