#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "control/can/virtual_bus.hpp"
#include "control/canopen/clock.hpp"
#include "control/config/drives_config.hpp"
#include "control/kinematics/geometry.hpp"
#include "control/sim/robot_dynamics.hpp"
#include "control/sim/sim_drive.hpp"
#include "control/sim/virtual_hand.hpp"

namespace krhr::sim {

// What the operator's (virtual) hand does to the platform.
struct HandInput {
  enum class Kind : std::uint8_t { kNone, kWrench, kSpring };
  Kind kind = Kind::kNone;
  HandWrench wrench;        // kWrench: force and torque at the platform origin (base frame)
  kin::Pose spring_target;  // kSpring: a spring-damper pulls the platform to this pose
  double k_lin_N_m = 300, d_lin_Ns_m = 8, k_rot_Nm_rad = 3, d_rot_Nms_rad = 0.08;
};

// The whole simulated robot as the host sees it: one VirtualBus per bus of the drive plan, a
// simulated CiA 402 drive per joint on it, and the rigid-body dynamics they drive. Simulated time
// belongs to this object: advance_to() integrates the physics and runs the drives' timers; the
// host ports advance it while the host waits on them (an SDO answer, a heartbeat, a feedback
// deadline), exactly as time passes on a real bus.
//
// Until the drives are first enabled the robot rests on its parking support (physics frozen at
// the parking pose); afterwards gravity acts whenever the drives let go, and mechanical hard
// stops at the joint limits catch it.
class SimulatedRobot {
 public:
  SimulatedRobot(const kin::Geometry& geometry, const RobotDynamicsParams& physics,
                 const config::DrivesConfig& drives);
  ~SimulatedRobot();
  SimulatedRobot(const SimulatedRobot&) = delete;
  SimulatedRobot& operator=(const SimulatedRobot&) = delete;

  // Host-side buses (in the order of the drive plan).
  [[nodiscard]] std::span<can::CanBus* const> host_buses() noexcept { return host_ptrs_; }
  [[nodiscard]] std::span<can::VirtualBus* const> virtual_buses() noexcept { return bus_ptrs_; }
  [[nodiscard]] std::span<const can::VirtualBus* const> virtual_buses() const noexcept {
    return {bus_ptrs_.data(), bus_ptrs_.size()};
  }
  // Simulated time, for the host's CANopen layer.
  [[nodiscard]] canopen::Clock& clock() noexcept;
  [[nodiscard]] std::chrono::nanoseconds now() const noexcept { return now_; }

  // Runs the drives' timers and the buses up to `t` and integrates the mechanics in whole
  // steps of one control period up to it (no-op when t is not in the future). Allocation-free.
  void advance_to(std::chrono::nanoseconds t) noexcept;
  // The two halves of advance_to(), for a server paced by an outside master (DriveServer):
  // the drives' timers and the buses up to `t` without mechanics, and one control period of
  // mechanics.
  void advance_timers_to(std::chrono::nanoseconds t) noexcept;
  void step_mechanics() noexcept;

  void set_hand(const HandInput& hand) noexcept { hand_ = hand; }
  [[nodiscard]] const HandInput& hand() const noexcept { return hand_; }
  // The wrench the hand applied in the last physics step (for tests: the interaction force).
  [[nodiscard]] const HandWrench& last_hand_wrench() const noexcept { return last_hand_; }

  [[nodiscard]] const RobotDynamics& dynamics() const noexcept { return dynamics_; }
  [[nodiscard]] SimDrive& drive(std::size_t joint) noexcept { return *drives_[joint]; }
  [[nodiscard]] const SimDrive& drive(std::size_t joint) const noexcept { return *drives_[joint]; }
  [[nodiscard]] std::size_t drive_count() const noexcept { return drives_.size(); }
  [[nodiscard]] bool physics_live() const noexcept { return live_; }
  [[nodiscard]] DynamicsStatus physics_status() const noexcept { return status_; }

 private:
  class HostPort;
  class SimClock;
  void step_physics(double dt_s) noexcept;

  const kin::Geometry geometry_;
  RobotDynamics dynamics_;
  std::vector<std::unique_ptr<can::VirtualBus>> buses_;
  std::vector<can::VirtualBus*> bus_ptrs_;
  std::vector<std::unique_ptr<HostPort>> host_ports_;
  std::vector<can::CanBus*> host_ptrs_;
  std::vector<std::unique_ptr<SimDrive>> drives_;
  std::unique_ptr<SimClock> clock_;
  std::chrono::nanoseconds now_{0};
  std::chrono::nanoseconds physics_time_{0};  // the mechanics are integrated up to here
  std::chrono::nanoseconds max_step_{std::chrono::milliseconds(1)};
  HandInput hand_;
  HandWrench last_hand_;
  bool live_ = false;
  DynamicsStatus status_ = DynamicsStatus::kOk;
  kin::Theta parking_ = kin::Theta::Zero();
};

}  // namespace krhr::sim
