#include "control/rt/station.hpp"

#include <chrono>
#include <stdexcept>
#include <thread>

#include "control/can/can_endpoint.hpp"
#include "control/can/trace_recorder.hpp"
#include "control/can/tracing_bus.hpp"
#include "control/canopen/shut_down.hpp"

namespace krhr::rt {
namespace {

std::vector<std::string> bus_names(const config::DrivesConfig& drives) {
  std::vector<std::string> names;
  for (const auto& b : drives.buses)
    names.push_back(b.name);
  return names;
}

}  // namespace

Station::Station(StationSettings settings) : settings_(std::move(settings)) {
  config::validate_drives_config(settings_.drives, "drives");
  if (!settings_.can_interfaces.empty() && !settings_.sim_faults.empty()) {
    throw std::invalid_argument(
        "--sim-fault exists only in simulation: with real drives (--can) no fault is injected; "
        "leave out --can to rehearse on the simulated robot");
  }
  canopen::PlanAssumptions assumptions = canopen::plan_assumptions(settings_.drives);
  if (settings_.can_interfaces.empty())
    assumptions.drive_latency = settings_.sim_timing.drive_sync_latency;
  plan_ = canopen::compute_bus_plan(settings_.drives, assumptions);
  canopen::check_bus_plan(plan_);

  if (settings_.can_interfaces.empty()) {
    sim_ = std::make_unique<sim::SimulatedRobot>(settings_.geometry, settings_.physics,
                                                 settings_.drives, settings_.sim_timing);
    for (can::CanBus* b : sim_->host_buses())
      buses_.push_back(b);
    clock_ = &sim_->clock();
  } else {
    if (settings_.can_interfaces.size() != settings_.drives.buses.size()) {
      throw std::invalid_argument("--can names " + std::to_string(settings_.can_interfaces.size()) +
                                  " interfaces but the drive plan has " +
                                  std::to_string(settings_.drives.buses.size()) +
                                  " buses (one interface per bus, in plan order)");
    }
    for (std::size_t i = 0; i < settings_.can_interfaces.size(); ++i) {
      const can::CanEndpoint endpoint = can::parse_can_endpoint(settings_.can_interfaces[i]);
      std::string& name = settings_.drives.buses[i].name;
      name = can::bus_name_for(endpoint, name);
      real_buses_.push_back(can::open_can_bus(endpoint, name));
      buses_.push_back(real_buses_.back().get());
    }
    real_clock_ = std::make_unique<canopen::SteadyClock>();
    clock_ = real_clock_.get();
  }

  if (!settings_.can_trace_path.empty()) {
    trace_ =
        std::make_unique<can::TraceRecorder>(settings_.can_trace_path, bus_names(settings_.drives));
    if (sim_ != nullptr) {
      // The simulated wire, as candump on a real bus records it: every frame of every node at
      // the simulated instant its transmission ended, anchored at the wall clock of the start.
      const auto origin = can::wall_clock_now();
      const auto virtual_buses = sim_->virtual_buses();
      for (std::size_t i = 0; i < virtual_buses.size(); ++i) {
        can::TraceRecorder* recorder = trace_.get();
        const std::size_t index = recorder->add_bus(settings_.drives.buses[i].name);
        virtual_buses[i]->set_monitor([recorder, index, origin](const can::CanFrame& f,
                                                                std::chrono::nanoseconds end,
                                                                bool from_port) {
          (void)recorder->record(index,
                                 from_port ? can::TraceDirection::kTx : can::TraceDirection::kRx, f,
                                 origin + end);
        });
      }
    } else {
      for (std::size_t i = 0; i < buses_.size(); ++i) {
        traced_.push_back(
            std::make_unique<can::TracingBus>(*buses_[i], *trace_, settings_.drives.buses[i].name));
        buses_[i] = traced_.back().get();
      }
    }
  }

  report_ = canopen::bring_up(buses_, settings_.drives, *clock_);
  drives_ = std::make_unique<canopen::DriveSet>(buses_, settings_.drives, *clock_,
                                                canopen::cycle_schedule(plan_));
  if (sim_ != nullptr) {
    // A stalled host pauses the simulated robot with it (lockstep): missed periods are counted
    // and shown, but they endanger nothing, so they do not fault.
    settings_.controller.overrun_budget_per_s = -1;
  }
  controller_ = std::make_unique<controller::Controller>(settings_.geometry, settings_.controller);
  channels_ = std::make_unique<StationChannels>(settings_.sample_ring_capacity);
  task_ = std::make_unique<StationTask>(
      *controller_, *drives_, sim_.get(), *channels_,
      settings_.drives.position_reference == config::PositionReference::kParkingPose, &plan_);
  for (const sim::SimFault& f : settings_.sim_faults) {
    if (!task_->schedule_sim_fault(f)) {
      throw std::invalid_argument("--sim-fault: at most " +
                                  std::to_string(SimFaultSchedule::kCapacity) +
                                  " faults can be scheduled at once");
    }
  }
  const controller::Mode start =
      settings_.start_mode.value_or(sim_ ? controller::Mode::kHold : controller::Mode::kDisabled);
  if (start != controller::Mode::kDisabled) {
    controller::Command c;
    c.kind = controller::CommandKind::kSetMode;
    c.mode = start;
    post(c);
  }
}

Station::~Station() {
  if (threaded_) shutdown();
  if (trace_) trace_->flush();
}

void Station::run_cycles(std::uint64_t cycles) noexcept {
  if (!loop_)
    loop_ = std::make_unique<ControlLoop>(settings_.drives.rate_hz, stepped_clock_, *task_);
  loop_->run_cycles(cycles);
}

void Station::run_for(double seconds) noexcept {
  run_cycles(static_cast<std::uint64_t>(seconds * settings_.drives.rate_hz + 0.5));
}

ControlLoop::StartResult Station::start() {
  if (loop_) throw std::logic_error("the station loop was already used");
  loop_ = std::make_unique<ControlLoop>(settings_.drives.rate_hz, monotonic_clock_, *task_);
  const bool require_rt = sim_ == nullptr && !settings_.allow_non_rt;
  auto result = loop_->start(settings_.realtime, require_rt);
  threaded_ = result.started;
  if (!result.started) loop_->join();
  return result;
}

bool Station::post(const controller::Command& command) noexcept {
  return channels_->commands.push(command);
}

bool Station::post_sim_fault(sim::SimFault fault, controller::Command command) noexcept {
  fault.id = next_sim_fault_id_++;
  command.kind = controller::CommandKind::kSimFault;
  command.sim_fault_id = fault.id;
  if (!channels_->sim_faults.push(fault)) return false;
  return channels_->commands.push(command);
}

namespace {

// Every drive reports (by its statusword) that its power stage is off, or is in fault.
bool drives_disabled(const StateSnapshot& s, std::size_t count) {
  using canopen::Cia402State;
  for (std::size_t j = 0; j < count && j < s.drives.size(); ++j) {
    const auto state = static_cast<Cia402State>(s.drives[j].state);
    if (state == Cia402State::kOperationEnabled || state == Cia402State::kQuickStopActive) {
      return false;
    }
  }
  return true;
}

}  // namespace

void Station::shutdown() {
  if (!threaded_) return;
  using namespace std::chrono_literals;
  controller::Command stop;
  stop.kind = controller::CommandKind::kShutdown;
  post(stop);
  // The controller ramps the torque down and brings motion to rest, then disables the drives;
  // the loop runs until their statuswords confirm it (at most 2 s), then stops.
  const auto give_up = std::chrono::steady_clock::now() + 2s;
  while (std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(2ms);
    const StateSnapshot s = channels_->state.load();
    if ((s.mode == controller::Mode::kDisabled || s.mode == controller::Mode::kFault) &&
        drives_disabled(s, drives_->size())) {
      break;
    }
  }
  std::this_thread::sleep_for(5ms);  // a few more cycles of disabling controlwords
  loop_->request_stop();
  loop_->join();
  threaded_ = false;
  // The control thread is gone: the buses are this thread's now.
  for (const std::string& line : canopen::shut_down_drives(buses_, settings_.drives, *clock_))
    shutdown_report_.push_back(line);
}

}  // namespace krhr::rt
