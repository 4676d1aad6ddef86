// `krhr sim-drives`: the simulated robot's drives (physics and bus included) served on real or
// tunnelled CAN buses in wall-clock time, for any outside CANopen master (control/sim/
// drive_server.hpp). SIGTERM or SIGINT ends it; so does --duration.
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/can/can_endpoint.hpp"
#include "control/can/socketcan_bus.hpp"
#include "control/can/udp_can_bus.hpp"
#include "control/canopen/cia402_state.hpp"
#include "control/canopen/nmt.hpp"
#include "control/config/drives_config.hpp"
#include "control/config/robot_config.hpp"
#include "control/config/sim_config.hpp"
#include "control/rt/realtime_setup.hpp"
#include "control/sim/drive_server.hpp"
#include "control/sim/simulated_robot.hpp"
#include "server/app/bus_tool_options.hpp"
#include "server/app/commands.hpp"

namespace krhr::app {
namespace {

constexpr const char* kUsage =
    "usage: krhr sim-drives --can LIST [--config FILE] [--duration SECONDS] [--rt-priority N]\n"
    "\n"
    "Serves the simulated robot's drives (CiA 402 drives with the robot's physics) on the given\n"
    "buses in wall-clock time, so that any CANopen master can bring them up and drive them\n"
    "(another krhr with --can, a cannelloni tunnel, node-canopen, ...). Runs until SIGTERM or\n"
    "SIGINT, or --duration, then prints what it moved and exits 0.\n"
    "\n"
    "options:\n"
    "  --can LIST          one entry per bus of the plan, comma separated: a SocketCAN\n"
    "                      interface (vcan0) or udp://HOST:PORT?local=LPORT (cannelloni UDP:\n"
    "                      frames to HOST:PORT, received on LPORT)\n"
    "  --config FILE       robot configuration: geometry, drive plan, physics\n"
    "                      (default: config/robot.json)\n"
    "  --duration SECONDS  stop after this long\n"
    "  --rt-priority N     SCHED_FIFO priority of the serving thread, 1..99 (default 70, below\n"
    "                      the station's 80); 0: ordinary scheduling. Drives answer in real\n"
    "                      time: starved of the CPU they fall silent. Refused: a warning\n"
    "  --help              this text\n";

// Where each drive was left (the outside master's shutdown shows here), decoded as krhr's master
// decodes a heartbeat and a statusword.
void print_drive_states(const sim::SimulatedRobot& robot) {
  for (const can::VirtualBus* bus : robot.virtual_buses()) {
    std::string line = "  " + bus->name() + " drives:";
    for (std::size_t j = 0; j < robot.drive_count(); ++j) {
      const sim::SimDrive& d = robot.drive(j);
      if (d.bus() != bus) continue;
      const sim::ObjectDictionary& od = d.dictionary();
      const bool watching = od.value(od.find(sim::obj::kConsumerHeartbeat, 1)) != 0;
      const auto nmt = canopen::nmt_state_from_byte(static_cast<std::uint8_t>(d.nmt_state()));
      line += " node " + std::to_string(d.node_id()) + " " + std::string(canopen::to_string(nmt)) +
              ", " + std::string(canopen::to_string(canopen::decode_statusword(d.statusword()))) +
              (watching ? ", watching the host" : "") + ";";
    }
    std::cout << line << "\n";
  }
}

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

}  // namespace

int run_sim_drives(std::span<const std::string_view> args) {
  BusToolOptions options;
  std::optional<double> duration_s;
  int rt_priority = 70;
  try {
    ArgReader reader(args);
    while (reader.more()) {
      const std::string_view a = reader.option();
      if (a == "--help" || a == "-h") {
        std::cout << kUsage;
        return 0;
      }
      if (options.take(a, reader)) continue;
      if (a == "--duration") {
        duration_s = parse_seconds(a, reader.value());
      } else if (a == "--rt-priority") {
        rt_priority = static_cast<int>(parse_count(a, reader.value(), 0, 99));
      } else {
        throw UsageError("unknown option '" + std::string(a) + "'");
      }
    }
    options.finish();
  } catch (const UsageError& e) {
    std::cerr << "krhr sim-drives: " << e.what() << "\n\n" << kUsage;
    return 2;
  }
  const std::string& config_path = options.config_path;
  const config::RobotConfig robot_config = config::load_robot_config(config_path);
  const config::DrivesConfig drives = config::parse_drives_config(robot_config.raw, config_path);
  const auto physics = config::sim_params_from_document(robot_config.raw, config_path);
  try {
    options.check_bus_count(drives);
  } catch (const UsageError& e) {
    std::cerr << "krhr sim-drives: " << e.what() << "\n";
    return 2;
  }

  // The simulated buses keep the plan's names; the outside ones are named as they are opened.
  sim::SimulatedRobot robot(robot_config.geometry, physics, drives);
  config::DrivesConfig outside_names = drives;
  OpenBuses outside = open_plan_buses(options.can, outside_names);
  const std::vector<can::CanBus*>& outside_ptrs = outside.ptrs;
  const std::vector<std::string>& entries = options.can;
  sim::DriveServer::Options server_options;
  for (can::CanBus* bus : outside_ptrs) {
    if (const auto* udp = dynamic_cast<can::UdpCanBus*>(bus)) {
      server_options.wait_fds.push_back(udp->fd());
    } else if (const auto* socketcan = dynamic_cast<can::SocketCanBus*>(bus)) {
      server_options.wait_fds.push_back(socketcan->fd());
    }
  }
  if (server_options.wait_fds.size() != outside_ptrs.size()) server_options.wait_fds.clear();
  sim::DriveServer server(robot, outside_ptrs, server_options);
  std::cout << "krhr sim-drives " << KRHR_VERSION << ": " << robot.drive_count()
            << " simulated drives, config " << config_path << "\n";
  for (std::size_t b = 0; b < entries.size(); ++b) {
    std::string nodes;
    for (const std::uint8_t n : drives.buses[b].nodes)
      nodes += (nodes.empty() ? "" : ",") + std::to_string(n);
    std::cout << "  " << drives.buses[b].name << ": nodes " << nodes << " on " << entries[b]
              << "\n";
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (rt_priority > 0) {
    rt::RealtimeRequest request;
    request.priority = rt_priority;
    const rt::RealtimeOutcome rt = rt::make_thread_realtime(request);
    if (!rt.message.empty()) {
      std::cerr << "krhr sim-drives: warning: real-time set-up incomplete: " << rt.message << "\n";
    }
  }
  std::cout << "krhr sim-drives: serving\n" << std::flush;
  std::optional<std::chrono::nanoseconds> duration;
  if (duration_s) {
    duration = std::chrono::nanoseconds(static_cast<std::int64_t>(*duration_s * 1e9));
  }
  server.run(g_stop, duration);
  for (const std::string& line : server.summary())
    std::cout << "  " << line << "\n";
  print_drive_states(robot);
  std::cout << "krhr sim-drives: stopped\n";
  return 0;
}

}  // namespace krhr::app
