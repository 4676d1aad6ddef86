#pragma once

#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace krhr::app {

// Options of `krhr [serve]`. The option names are an interface (README, systemd unit, checks).
struct StationOptions {
  std::string config_path;               // --config FILE (default: config/robot.json found near
                                         // the binary or the installed one)
  bool sim = true;                       // --sim (default when no --can is given)
  std::vector<std::string> can_buses;    // --can can0,can1,can2 or udp://HOST:PORT?local=LPORT,...
  std::string can_trace_path;            // --can-trace FILE
  std::optional<double> duration_s;      // --duration SECONDS
  std::string bind = "127.0.0.1";        // --bind ADDRESS
  int port = 8080;                       // --port N (0: pick a free port)
  std::string token;                     // --token TOKEN (or KRHR_TOKEN)
  std::string tls_cert;                  // --tls-cert FILE (PEM)
  std::string tls_key;                   // --tls-key FILE (PEM)
  bool allow_plain_http = false;         // --allow-plain-http: beyond loopback without TLS
  int max_connections = 256;             // --max-connections N
  int max_connections_per_address = 32;  // --max-connections-per-address N
  std::string web_dir;                   // --web DIR
  double telemetry_hz = 100;             // --telemetry-hz HZ (1..500)
  std::string db_path;                   // --db FILE
  double log_hz = 250;                   // --log-hz HZ (0 = every cycle)
  double retention_max_mb = 2048;        // --retention-max-mb N (MiB in use; 0 = no limit)
  double retention_days = 0;             // --retention-days N (by end time; 0 = no limit)
  double retention_interval_s = 60;      // --retention-interval-s N: retention and watermark
  double store_min_free_mb = 64;         // --store-min-free-mb N: the free-space watermark
  double db_max_mb = 0;                  // --db-max-mb N: the database's size cap (0 = none)
  bool allow_non_rt = false;             // --allow-non-rt
  int rt_priority = 80;                  // --rt-priority 1..99
  int cpu = -1;                          // --cpu N
  std::string start_mode;                // --start-mode hold|disabled (default: hold in sim)
  double print_hz = 1;                   // --print-hz HZ: print the pose on stdout (headless)
  // --allow-host NAME and --allow-origin ORIGIN, each repeatable (server::OriginPolicy)
  std::vector<std::string> allowed_hosts;
  std::vector<std::string> allowed_origins;
  // --sim-fault SPEC, repeatable: faults to rehearse (sim::parse_sim_fault, checked against
  // the drive plan once the configuration is read); simulation only
  std::vector<std::string> sim_faults;
  bool help = false;
};

// Thrown for an unknown or malformed option; main prints the message and the usage, exit 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[nodiscard]] StationOptions parse_station_options(std::span<const std::string_view> args);
// A --can list: comma-separated entries, each an interface name or udp://HOST:PORT?local=LPORT
// (can::parse_can_endpoint). Throws UsageError naming a bad entry and the allowed forms.
[[nodiscard]] std::vector<std::string> parse_can_list(std::string_view text);
// Why these options may not run a station (token, TLS and bind), or nothing when they may.
[[nodiscard]] std::optional<std::string> station_security_problem(const StationOptions& o);
[[nodiscard]] std::string_view station_usage();

}  // namespace krhr::app
