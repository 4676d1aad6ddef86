// `krhr [serve]`: the station. Loads the configuration, sets up the control side (simulated
// robot unless --can is given), runs it on a real-time thread until --duration has passed or
// SIGINT/SIGTERM arrives, then stops motion, disables the drives and exits 0.
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

#include "control/config/controller_config.hpp"
#include "control/config/drives_config.hpp"
#include "control/config/robot_config.hpp"
#include "control/config/sim_config.hpp"
#include "control/rt/station.hpp"
#include "server/api/session_routes.hpp"
#include "server/app/commands.hpp"
#include "server/app/config_location.hpp"
#include "server/app/session_logger.hpp"
#include "server/app/station_options.hpp"
#include "server/net/origin_policy.hpp"
#include "server/net/station_server.hpp"
#include "server/store/database_path.hpp"
#include "server/teach/store_program_repository.hpp"

namespace krhr::app {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

server::ServerConfig server_config_from(const StationOptions& o) {
  server::ServerConfig c;
  c.bind_address = o.bind;
  c.port = static_cast<unsigned short>(o.port);
  c.token = o.token;
  c.web_root = o.web_dir.empty() ? locate_data_path("web") : std::filesystem::path(o.web_dir);
  c.telemetry_hz = o.telemetry_hz;
  c.allowed_hosts = o.allowed_hosts;
  c.allowed_origins = o.allowed_origins;
  return c;
}

rt::StationSettings settings_from(const StationOptions& o, const std::string& config_path) {
  const config::RobotConfig robot = config::load_robot_config(config_path);
  rt::StationSettings s;
  s.geometry = robot.geometry;
  s.drives = config::parse_drives_config(robot.raw, config_path);
  s.physics = config::sim_params_from_document(robot.raw, config_path);
  s.controller = config::controller_config_from_document(robot.raw, config_path);
  s.can_interfaces = o.can_buses;
  s.can_trace_path = o.can_trace_path;
  s.realtime.priority = o.rt_priority;
  s.realtime.cpu = o.cpu;
  s.allow_non_rt = o.allow_non_rt;
  if (!o.start_mode.empty()) {
    s.start_mode = o.start_mode == "hold" ? controller::Mode::kHold : controller::Mode::kDisabled;
  }
  return s;
}

void apply_retention(SessionLogger& logger, const StationOptions& o) {
  store::RetentionPolicy policy;
  policy.max_total_bytes = static_cast<std::uint64_t>(std::llround(o.retention_max_mb * 1048576.0));
  policy.max_age_days = o.retention_days;
  const store::RetentionResult r = logger.apply_retention(policy);
  if (r.deleted_sessions.empty()) return;
  std::cout << "krhr: retention removed " << r.deleted_sessions.size() << " old session"
            << (r.deleted_sessions.size() == 1 ? "" : "s") << " (" << r.bytes_before / 1048576
            << " -> " << r.bytes_after / 1048576 << " MiB in use)\n";
}

server::SessionApiOptions session_api_options(const rt::Station& station,
                                              const server::StationServer& web,
                                              SessionLogger& logger,
                                              const std::filesystem::path& db_path) {
  server::SessionApiOptions o;
  o.db_path = db_path;
  o.operator_token = web.token();
  o.running_session = logger.session_id();
  o.grip_min_m = station.geometry().grip_min;
  o.grip_max_m = station.geometry().grip_max;
  o.on_operator_action = [&logger](std::string_view name, std::string_view text) {
    logger.record_action(name, text, store::Role::kOperator);
  };
  return o;
}

// What the feedback PDOs did over the run, summed over the drives (figures for the log).
void print_feedback(rt::Station& station) {
  std::uint64_t fresh = 0;
  std::uint64_t stale = 0;
  std::uint64_t late = 0;
  for (const canopen::DriveFeedback& d : station.drives().feedback()) {
    fresh += d.fresh_cycles;
    stale += d.stale_cycles;
    late += d.late_frames;
  }
  std::cout << "krhr: feedback PDOs of " << station.drives().size() << " drives: " << fresh
            << " in time, " << stale << " missing at the deadline, " << late << " arrived late\n";
}

void print_state(const rt::StateSnapshot& s) {
  char mode[24];
  std::snprintf(mode, sizeof mode, s.mode == controller::Mode::kFault ? "%s(%u)" : "%s",
                controller::to_string(s.mode).data(), static_cast<unsigned>(s.fault_code));
  std::printf(
      "t=%8.3f s  mode=%-8s p=[%+.4f %+.4f %+.4f] m  q=[%+.4f %+.4f %+.4f %+.4f]  "
      "gripper=%.4f m  margin=%.3f\n",
      s.t_s, mode, s.p[0], s.p[1], s.p[2], s.quat_wxyz[0], s.quat_wxyz[1], s.quat_wxyz[2],
      s.quat_wxyz[3], s.gripper_opening_m, s.worst_margin);
  std::fflush(stdout);
}

}  // namespace

int run_station(std::span<const std::string_view> args) {
  StationOptions options;
  try {
    options = parse_station_options(args);
  } catch (const UsageError& e) {
    std::cerr << "krhr: " << e.what() << "\n\n" << station_usage();
    return 2;
  }
  if (options.help) {
    std::cout << station_usage();
    return 0;
  }
  if (options.token.empty() && !server::is_loopback_address(options.bind)) {
    std::cerr << "krhr: --bind " << options.bind
              << " is not a loopback address: give an operator token (--token or KRHR_TOKEN)\n";
    return 2;
  }
  const std::string config_path = options.config_path.empty()
                                      ? locate_data_path("config/robot.json").string()
                                      : options.config_path;
  rt::StationSettings settings = settings_from(options, config_path);
  rt::Station station(std::move(settings));
  std::cout << "krhr " << KRHR_VERSION << ": " << (station.simulated() ? "simulated" : "real")
            << " robot, " << station.settings().drives.rate_hz << " Hz, config " << config_path
            << "\n"
            << canopen::format_bus_plan(station.bus_plan());
  for (const auto& line : station.bring_up_report().lines)
    std::cout << "  " << line << "\n";

  const std::filesystem::path db_path = options.db_path.empty()
                                            ? store::default_database_path()
                                            : std::filesystem::path(options.db_path);
  // Opening the session closes a crashed predecessor; retention follows, so it never sees an
  // open session but the new one (which it never deletes).
  SessionLogger logger(db_path, station.channels(),
                       config::load_robot_config(config_path).raw.dump(),
                       station.settings().drives.rate_hz, options.log_hz);
  apply_retention(logger, options);
  logger.start();
  std::cout << "krhr: session " << logger.session_id() << " recorded in " << db_path.string()
            << "\n";

  // Built before the loop starts (it reads the initial parameters), started after. Lease
  // changes and operator actions go to the session's events as well as to standard error.
  server::ServerConfig server_config = server_config_from(options);
  server::StoreProgramRepository programs(db_path);
  server_config.programs = &programs;
  server_config.log = [&logger](std::string_view line) {
    std::cerr << "krhr: " << line << "\n";
    logger.record_server_line(line);
  };
  server::StationServer web(station, std::move(server_config));
  server::SessionApi session_api(session_api_options(station, web, logger, db_path));
  session_api.add_routes(web.router_for_setup());

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto started = station.start();
  if (!started.realtime.message.empty()) {
    std::cerr << "krhr: warning: real-time set-up incomplete: " << started.realtime.message
              << (station.simulated() ? " (continuing: simulation)" : "") << "\n";
  }
  if (!started.started) {
    std::cerr << "krhr: refusing to run real drives without real-time scheduling "
                 "(give --allow-non-rt to override)\n";
    return 1;
  }
  try {
    web.start();
  } catch (const std::exception& e) {
    std::cerr << "krhr: " << e.what() << "\n";
    station.shutdown();
    return 1;
  }
  std::cout << "krhr: operator station at " << web.url() << "\n" << std::flush;
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const double print_period = options.print_hz > 0 ? 1.0 / options.print_hz : 0.0;
  double next_print = 0.0;
  while (!g_stop.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const double elapsed = std::chrono::duration<double>(clock::now() - t0).count();
    if (print_period > 0 && elapsed >= next_print) {
      print_state(station.channels().state.load());
      next_print += print_period;
    }
    if (options.duration_s && elapsed >= *options.duration_s) break;
  }
  web.stop();
  const bool ended_in_fault = station.channels().state.load().mode == controller::Mode::kFault;
  station.shutdown();
  for (const auto& line : station.shutdown_report())
    std::cout << "  " << line << "\n";
  logger.finish(ended_in_fault ? store::EndReason::kFaultExit : store::EndReason::kStopped);
  const rt::StateSnapshot last = station.channels().state.load();
  print_state(last);
  print_feedback(station);
  std::cout << "krhr: stopped after " << last.timing.cycles << " cycles, " << last.timing.overruns
            << " overruns, wake-up latency p99 " << last.timing.latency_p99_us << " us, max "
            << last.timing.latency_max_us << " us\n";
  return 0;
}

}  // namespace krhr::app
