#pragma once

#include <chrono>
#include <cstdint>

#include "control/canopen/drive_set.hpp"
#include "control/controller/controller.hpp"
#include "control/rt/control_loop.hpp"
#include "control/rt/sim_fault_schedule.hpp"
#include "control/rt/station_channels.hpp"
#include "control/sim/simulated_robot.hpp"

namespace krhr::rt {

// One control period of the station, on the control thread:
//   (simulation: advance the simulated robot to this cycle's instant)
//   SYNC -> feedback (until the bus plan's deadline at most) -> commands -> controller ->
//   torques -> publish.
// Allocation-free; talks to other threads only through StationChannels.
class StationTask final : public CycleTask {
 public:
  // `sim` is null with real drives. `reference_at_parking` makes the task reference the joint
  // encoders at the parking pose as soon as every drive has reported a position.
  // `plan` (optional) gives the worst cycle per bus to publish.
  StationTask(controller::Controller& controller, canopen::DriveSet& drives,
              sim::SimulatedRobot* sim, StationChannels& channels, bool reference_at_parking,
              const canopen::BusPlan* plan = nullptr);

  void cycle(const CycleInfo& info) noexcept override;

  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycles_; }
  // Before the loop starts (simulation only): a fault to inject at its time (--sim-fault).
  bool schedule_sim_fault(const sim::SimFault& fault) noexcept {
    return sim_ != nullptr && sim_faults_.add(fault, Actor::kSystem);
  }

 private:
  class Sink;
  void collect(const CycleInfo& info, controller::RobotFeedback& fb) noexcept;
  void forward_drive_events(double t_s) noexcept;
  void apply_commands(double t_s) noexcept;
  void apply_drive_request(controller::DriveRequest request) noexcept;
  void apply_sim_fault(const controller::Command& c, controller::CommandResult& r) noexcept;
  void publish(const CycleInfo& info, double t_s) noexcept;
  void emit(const Event& e) noexcept;

  controller::Controller& controller_;
  canopen::DriveSet& drives_;
  sim::SimulatedRobot* sim_;
  StationChannels& channels_;
  bool reference_at_parking_;
  controller::RobotFeedback feedback_;
  SimFaultSchedule sim_faults_;
  sim::SimFault staged_fault_;
  controller::ControllerOutput output_;
  controller::DriveRequest last_request_ = controller::DriveRequest::kDisable;
  bool enable_accepted_ = false;
  std::chrono::nanoseconds sim_origin_{0};
  std::chrono::nanoseconds origin_{0};
  std::array<double, 4> bus_load_{};
  std::array<double, 4> worst_cycle_us_{};
  std::array<double, 4> window_feedback_us_{};  // latest arrival in the current window
  std::array<double, 4> last_window_feedback_us_{};
  std::uint64_t cycles_ = 0;
};

}  // namespace krhr::rt
