#include "control/sim/simulated_robot.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace krhr::sim {
namespace {

constexpr double kHardStopStiffness_Nm_rad = 60.0;
constexpr double kHardStopDamping_Nms_rad = 0.6;

double hard_stop(double angle, double rate, const kin::Range& range) noexcept {
  if (angle > range.max)
    return -kHardStopStiffness_Nm_rad * (angle - range.max) -
           kHardStopDamping_Nms_rad * std::max(0.0, rate);
  if (angle < range.min)
    return kHardStopStiffness_Nm_rad * (range.min - angle) -
           kHardStopDamping_Nms_rad * std::min(0.0, rate);
  return 0.0;
}

}  // namespace

// A host port whose waiting lets simulated time pass.
class SimulatedRobot::HostPort final : public can::CanBus {
 public:
  HostPort(SimulatedRobot& robot, can::CanBus& inner) : robot_(robot), inner_(inner) {}
  std::string_view name() const noexcept override { return inner_.name(); }
  can::SendResult send(const can::CanFrame& frame) noexcept override { return inner_.send(frame); }
  bool receive(can::CanFrame& frame) noexcept override { return inner_.receive(frame); }
  bool wait_readable(std::chrono::nanoseconds timeout) noexcept override {
    if (inner_.wait_readable(std::chrono::nanoseconds(0))) return true;
    // Let time pass in steps so that frames produced meanwhile end the wait early.
    const auto end = robot_.now() + timeout;
    while (robot_.now() < end) {
      robot_.advance_to(std::min(end, robot_.now() + std::chrono::nanoseconds(100'000)));
      if (inner_.wait_readable(std::chrono::nanoseconds(0))) return true;
    }
    return false;
  }
  bool poll_event(can::BusEvent& event) noexcept override { return inner_.poll_event(event); }
  void set_filters(std::span<const can::CanFilter> filters) override {
    inner_.set_filters(filters);
  }

 private:
  SimulatedRobot& robot_;
  can::CanBus& inner_;
};

class SimulatedRobot::SimClock final : public canopen::Clock {
 public:
  explicit SimClock(const SimulatedRobot& robot) : robot_(robot) {}
  std::chrono::nanoseconds now() const noexcept override { return robot_.now(); }

 private:
  const SimulatedRobot& robot_;
};

SimulatedRobot::SimulatedRobot(const kin::Geometry& geometry, const RobotDynamicsParams& physics,
                               const config::DrivesConfig& drives)
    : geometry_(geometry), dynamics_(geometry, physics), clock_(std::make_unique<SimClock>(*this)) {
  if (drives.drive_count() != 9) {
    throw std::invalid_argument("the simulated robot has 9 joints, the drive plan lists " +
                                std::to_string(drives.drive_count()) + " drives");
  }
  if (drives.parking_pose_rad.size() != 9) {
    throw std::invalid_argument("drives.parking_pose_rad must hold 9 angles");
  }
  for (std::size_t j = 0; j < 9; ++j)
    parking_[static_cast<int>(j)] = drives.parking_pose_rad[j];
  if (dynamics_.reset(parking_) != DynamicsStatus::kOk) {
    throw std::invalid_argument(
        "drives.parking_pose_rad is not a configuration the kinematics can solve");
  }
  std::size_t joint = 0;
  std::uint64_t seed = 1;
  for (const auto& bus_config : drives.buses) {
    can::VirtualBus::Options options;
    options.name = bus_config.name;
    options.bitrate_bit_s = bus_config.bitrate_bit_s;
    buses_.push_back(std::make_unique<can::VirtualBus>(options));
    can::VirtualBus& bus = *buses_.back();
    host_ports_.push_back(std::make_unique<HostPort>(*this, bus.open_port()));
    for (const std::uint8_t node : bus_config.nodes) {
      SimDriveConfig dc;
      dc.node_id = node;
      dc.serial_number = static_cast<std::uint32_t>(joint + 1);
      dc.rated_torque_mNm = drives.rated_torque_mNm;
      dc.rated_torque_in_uNm = drives.rated_torque_unit == config::TorqueUnit::kMicroNm;
      dc.counts_per_turn = drives.counts_per_turn;
      dc.power_up_position_rad = parking_[static_cast<int>(joint)];
      dc.noise_seed = seed++;
      drives_.push_back(std::make_unique<SimDrive>(dc));
      drives_.back()->connect(bus);
      drives_.back()->set_motor_state(parking_[static_cast<int>(joint)], 0.0);
      ++joint;
    }
  }
  for (auto& b : buses_)
    bus_ptrs_.push_back(b.get());
  for (auto& p : host_ports_)
    host_ptrs_.push_back(p.get());
  max_step_ = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / drives.rate_hz));
}

SimulatedRobot::~SimulatedRobot() {
  for (auto& d : drives_)
    d->disconnect();
}

canopen::Clock& SimulatedRobot::clock() noexcept {
  return *clock_;
}

void SimulatedRobot::step_physics(double dt_s) noexcept {
  kin::Theta torque = kin::Theta::Zero();
  bool all_enabled = true;
  for (std::size_t j = 0; j < drives_.size(); ++j) {
    torque[static_cast<int>(j)] = drives_[j]->applied_torque_Nm();
    all_enabled = all_enabled && drives_[j]->cia402_state() == Cia402State::kOperationEnabled;
  }
  if (!live_ && all_enabled) live_ = true;
  if (!live_ || status_ != DynamicsStatus::kOk) return;

  const kin::Theta& th = dynamics_.theta();
  const kin::Theta& thd = dynamics_.theta_dot();
  const kin::Range* limits[3] = {&geometry_.lim_th1, &geometry_.lim_th2, &geometry_.lim_th3};
  for (int j = 0; j < 9; ++j)
    torque[j] += hard_stop(th[j], thd[j], *limits[j % 3]);

  switch (hand_.kind) {
    case HandInput::Kind::kNone:
      last_hand_ = HandWrench{};
      break;
    case HandInput::Kind::kWrench:
      last_hand_ = hand_.wrench;
      break;
    case HandInput::Kind::kSpring:
      last_hand_ =
          spring_wrench(dynamics_.pose(), dynamics_.twist(), hand_.spring_target, hand_.k_lin_N_m,
                        hand_.d_lin_Ns_m, hand_.k_rot_Nm_rad, hand_.d_rot_Nms_rad);
      break;
  }
  status_ = dynamics_.step(dt_s, torque, last_hand_);
}

void SimulatedRobot::step_mechanics() noexcept {
  step_physics(static_cast<double>(max_step_.count()) * 1e-9);
  const kin::Theta& th = dynamics_.theta();
  const kin::Theta& thd = dynamics_.theta_dot();
  for (std::size_t j = 0; j < drives_.size(); ++j)
    drives_[j]->set_motor_state(th[static_cast<int>(j)], live_ ? thd[static_cast<int>(j)] : 0.0);
}

void SimulatedRobot::advance_timers_to(std::chrono::nanoseconds t) noexcept {
  if (t <= now_) return;
  const auto dt = t - now_;
  now_ = t;
  for (auto& d : drives_)
    d->advance_time(dt);
  for (auto& bus : buses_)
    bus->advance_time(dt);
}

void SimulatedRobot::advance_to(std::chrono::nanoseconds t) noexcept {
  while (now_ < t) {
    // The mechanics integrate in whole steps (one control period); the drives' timers and the
    // buses follow every nanosecond, so a host that waits in small slices costs no extra
    // physics and sees the same robot.
    const auto next_physics = physics_time_ + max_step_;
    const auto until = std::min(t, next_physics);
    if (until == next_physics) {
      step_mechanics();
      physics_time_ = next_physics;
    }
    advance_timers_to(until);
  }
}

}  // namespace krhr::sim
