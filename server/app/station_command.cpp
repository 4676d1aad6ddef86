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
#include "control/config/support_check.hpp"
#include "control/rt/station.hpp"
#include "control/sim/sim_fault.hpp"
#include "server/api/param_restore.hpp"
#include "server/api/param_set_routes.hpp"
#include "server/api/session_routes.hpp"
#include "server/app/commands.hpp"
#include "server/app/config_location.hpp"
#include "server/app/session_logger.hpp"
#include "server/app/station_options.hpp"
#include "server/net/connection_limits.hpp"
#include "server/net/origin_policy.hpp"
#include "server/net/station_server.hpp"
#include "server/net/tls_context.hpp"
#include "server/store/database_path.hpp"
#include "server/store/param_store.hpp"
#include "server/store/store_lock.hpp"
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
  c.connection_caps.total = static_cast<std::size_t>(o.max_connections);
  c.connection_caps.per_address = static_cast<std::size_t>(o.max_connections_per_address);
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
  s.sim_timing = config::sim_timing_from_document(robot.raw, config_path);
  s.controller = config::controller_config_from_document(robot.raw, config_path);
  config::check_start_support(s.geometry, s.drives.parking_pose_rad, s.controller, config_path);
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

std::uint64_t mebibytes(double mb) {
  return static_cast<std::uint64_t>(std::llround(mb * 1048576.0));
}

LoggerOptions logger_options(const StationOptions& o) {
  LoggerOptions l;
  l.log_hz = o.log_hz;
  l.retention.max_total_bytes = mebibytes(o.retention_max_mb);
  l.retention.max_age_days = o.retention_days;
  l.retention_period = std::chrono::milliseconds(std::llround(o.retention_interval_s * 1000.0));
  l.min_free_bytes = mebibytes(o.store_min_free_mb);
  l.max_db_bytes = mebibytes(o.db_max_mb);
  l.notice = [](const std::string& line) { std::cerr << "krhr: " << line << "\n"; };
  return l;
}

void apply_retention(SessionLogger& logger) {
  const store::RetentionResult r = logger.apply_retention();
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

// Raises the descriptor limit and fits the connection caps below it, saying so when it must
// lower them.
void fit_connection_caps(server::ServerConfig& c) {
  const server::DescriptorBudget b = server::fit_descriptor_budget(c.connection_caps);
  if (b.lowered) {
    std::cerr << "krhr: warning: " << c.connection_caps.total
              << " connections do not fit in the file descriptor limit of " << b.limit
              << " (two each, and " << server::kDescriptorsBesideConnections
              << " for the rest): at most " << b.caps.total
              << " (raise LimitNOFILE / ulimit -n for more)\n";
  }
  c.connection_caps = b.caps;
  std::cout << "krhr: at most " << c.connection_caps.total << " connections, "
            << c.connection_caps.per_address << " per address (file descriptor limit " << b.limit
            << ")\n";
}

// The address to open. A token generated for this launch is printed in it: nobody could
// learn it otherwise. A configured one never is (the output of a service is a log).
std::string printed_url(const server::StationServer& web, const StationOptions& o) {
  if (o.token.empty()) return web.url();
  return web.base_url() + " (operator: add ?token= with the configured token)";
}

// The live parameters of the previous runs (the database's live_params) over the configured
// ones; prints what it restored.
server::RestoredParams restore_live_params(const std::filesystem::path& db_path,
                                           const controller::ParamSet& configured) {
  store::SessionStore store(db_path);
  store::ParamStore params(store.database());
  server::RestoredParams r = server::restore_params(configured, params.live_values());
  if (!r.lines.empty()) {
    std::cout << "krhr: live parameters from " << db_path.string() << " (" << r.restored
              << " restored; Tune > Reset all returns to the configured values):\n";
    for (const auto& line : r.lines)
      std::cout << "  " << line << "\n";
  }
  return r;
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
  if (const auto problem = station_security_problem(options)) {
    std::cerr << "krhr: " << *problem << "\n";
    return 2;
  }
  std::shared_ptr<boost::asio::ssl::context> tls;
  if (!options.tls_cert.empty()) {
    try {
      tls = server::make_tls_context(options.tls_cert, options.tls_key);
    } catch (const std::exception& e) {
      std::cerr << "krhr: " << e.what() << "\n";
      return 2;
    }
  }
  const std::string config_path = options.config_path.empty()
                                      ? locate_data_path("config/robot.json").string()
                                      : options.config_path;
  rt::StationSettings settings = settings_from(options, config_path);
  try {
    for (const std::string& spec : options.sim_faults)
      settings.sim_faults.push_back(sim::parse_sim_fault(spec, settings.drives));
  } catch (const std::invalid_argument& e) {
    std::cerr << "krhr: --sim-fault: " << e.what() << "\n\n" << station_usage();
    return 2;
  }
  const std::filesystem::path db_path = options.db_path.empty()
                                            ? store::default_database_path()
                                            : std::filesystem::path(options.db_path);
  // One station per database, before anything else touches it (or the drives): a second
  // station is refused here, naming the owner. Held until every connection is closed.
  const store::StoreLock store_lock(db_path);
  const controller::ParamSet configured_params = settings.controller.params;
  const server::RestoredParams restored = restore_live_params(db_path, configured_params);
  settings.controller.params = restored.values;
  rt::Station station(std::move(settings));
  std::cout << "krhr " << KRHR_VERSION << ": " << (station.simulated() ? "simulated" : "real")
            << " robot, " << station.settings().drives.rate_hz << " Hz, config " << config_path
            << "\n"
            << canopen::format_bus_plan(station.bus_plan());
  for (const auto& line : station.bring_up_report().lines)
    std::cout << "  " << line << "\n";
  for (const sim::SimFault& f : station.settings().sim_faults) {
    std::cout << "krhr: simulation: will inject " << sim::describe(f)
              << (f.at_s < 0 ? " at once" : "") << "\n";
  }

  // Opening the session checks the file and closes a crashed predecessor; retention follows, so
  // it never sees an open session but the new one (which it never deletes).
  SessionLogger logger(db_path, station.channels(),
                       config::load_robot_config(config_path).raw.dump(),
                       station.settings().drives.rate_hz, logger_options(options));
  apply_retention(logger);
  logger.start();
  std::cout << "krhr: session " << logger.session_id() << " recorded in " << db_path.string()
            << "\n";
  if (restored.restored > 0) {
    std::string text = std::to_string(restored.restored) + " live parameters restored:";
    for (const auto& line : restored.lines)
      text += " " + line + ";";
    logger.record_action("params_restored", text, store::Role::kSystem);
  }

  // Built before the loop starts (it reads the initial parameters), started after. Lease
  // changes and operator actions go to the session's events as well as to standard error.
  server::ServerConfig server_config = server_config_from(options);
  server_config.tls = tls;
  fit_connection_caps(server_config);
  if (tls) {
    std::cout << "krhr: TLS with " << options.tls_cert << ", SHA-256 fingerprint "
              << server::certificate_sha256_fingerprint(options.tls_cert) << "\n";
  }
  server::StoreProgramRepository programs(db_path);
  server_config.programs = &programs;
  server_config.session_start_unix_ns = logger.started_unix_ns();
  server_config.param_defaults = configured_params;
  server_config.log = [&logger](std::string_view line) {
    std::cerr << "krhr: " << line << "\n";
    logger.record_server_line(line);
  };
  server_config.store_health = [&logger] { return logger.health(); };
  server::StationServer web(station, std::move(server_config));
  server::SessionApi session_api(session_api_options(station, web, logger, db_path));
  session_api.add_routes(web.router_for_setup());
  server::ParamSetApiOptions param_sets;
  param_sets.backend = &web.backend();
  param_sets.run_on_store = session_api.store_runner();
  param_sets.on_operator_action = [&logger](std::string_view name, std::string_view text) {
    logger.record_action(name, text, store::Role::kOperator);
  };
  server::add_param_set_routes(web.router_for_setup(), std::move(param_sets));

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
  std::cout << "krhr: operator station at " << printed_url(web, options) << "\n" << std::flush;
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
  if (const std::string problem =
          logger.finish(ended_in_fault ? store::EndReason::kFaultExit : store::EndReason::kStopped);
      !problem.empty()) {
    std::cerr << "krhr: warning: " << problem << "\n";
  }
  const rt::StateSnapshot last = station.channels().state.load();
  print_state(last);
  print_feedback(station);
  std::cout << "krhr: stopped after " << last.timing.cycles << " cycles, " << last.timing.overruns
            << " overruns, wake-up latency p99 " << last.timing.latency_p99_us << " us, max "
            << last.timing.latency_max_us << " us\n";
  return 0;
}

}  // namespace krhr::app
