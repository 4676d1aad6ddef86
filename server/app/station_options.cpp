#include "server/app/station_options.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "control/can/can_endpoint.hpp"

#include "server/api/token.hpp"
#include "server/net/origin_policy.hpp"

namespace krhr::app {
namespace {

double parse_number(std::string_view option, std::string_view text, double min, double max) {
  double value = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) {
    throw UsageError(std::string(option) + " needs a number, got '" + std::string(text) + "'");
  }
  if (value < min || value > max) {
    throw UsageError(std::string(option) + " " + std::string(text) + " is outside " +
                     std::to_string(min) + ".." + std::to_string(max));
  }
  return value;
}

int parse_int(std::string_view option, std::string_view text, int min, int max) {
  const double v = parse_number(option, text, min, max);
  if (v != std::floor(v)) {
    throw UsageError(std::string(option) + " needs a whole number, got '" + std::string(text) +
                     "'");
  }
  return static_cast<int>(v);
}

std::vector<std::string> split_commas(std::string_view option, std::string_view text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string_view item = text.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (item.empty()) throw UsageError(std::string(option) + " has an empty entry");
    out.emplace_back(item);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace

std::vector<std::string> parse_can_list(std::string_view text) {
  std::vector<std::string> entries = split_commas("--can", text);
  for (const std::string& entry : entries) {
    try {
      (void)can::parse_can_endpoint(entry);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
  return entries;
}

namespace {

// --allow-host: a host name or IP address as the Host header carries it, without the port.
std::string parse_allowed_host(std::string_view text) {
  const auto bad = [&](const char* why) {
    return UsageError("--allow-host '" + std::string(text) + "': " + why);
  };
  if (text.empty()) throw bad("needs a host name");
  if (text.find_first_of("/ \t@?#[]") != std::string_view::npos) {
    throw bad("give only a host name or IP address, e.g. robot.lab");
  }
  if (std::count(text.begin(), text.end(), ':') == 1) throw bad("give the name without the port");
  return std::string(text);
}

// --allow-origin: scheme://host[:port], exactly as a browser sends it in the Origin header.
std::string parse_allowed_origin(std::string_view text) {
  const auto bad = [&](const char* why) {
    return UsageError("--allow-origin '" + std::string(text) + "': " + why);
  };
  std::string_view origin = text;
  if (origin.ends_with('/')) origin.remove_suffix(1);  // "http://robot.lab/" means the origin
  const std::size_t sep = origin.find("://");
  if (sep == std::string_view::npos || sep == 0) {
    throw bad("give scheme://host[:port], e.g. http://robot.lab:8080");
  }
  const std::string_view scheme = origin.substr(0, sep);
  if (scheme != "http" && scheme != "https") throw bad("the scheme must be http or https");
  const std::string_view rest = origin.substr(sep + 3);
  if (rest.empty()) throw bad("needs a host after the scheme");
  if (rest.find_first_of("/ \t@?#") != std::string_view::npos) {
    throw bad("an origin has no path, query or user: scheme://host[:port]");
  }
  return std::string(origin);
}

}  // namespace

std::string_view station_usage() {
  return R"(usage: krhr [serve] [options]

Runs the station: the control loop (simulated robot unless --can is given) and the operator
station server.

options:
  --config FILE        robot configuration (default: config/robot.json)
  --sim                simulated drives and robot (the default when no --can is given)
  --can LIST           real drives, one entry per bus of the plan, comma separated; an entry
                       is a SocketCAN interface (can0) or udp://HOST:PORT?local=LPORT
                       (cannelloni UDP: frames to HOST:PORT, received on LPORT), e.g.
                       can0,can1,can2
  --can-trace FILE     record every CAN frame of every bus in candump log format
  --duration SECONDS   run this long, then stop the robot, disable the drives, exit 0
  --bind ADDRESS       address of the HTTP/WebSocket server (default 127.0.0.1)
  --port N             port of the server (default 8080; 0 picks a free port)
  --token TOKEN        operator token (default: $KRHR_TOKEN, else random per launch and
                       printed in the URL); at least 128 bits: 32 hex digits, e.g. from
                       `krhr token` or `openssl rand -hex 16`; required beyond loopback
  --tls-cert FILE      serve HTTPS and WSS on the port with this PEM certificate (chain);
                       plain HTTP requests are redirected to https
  --tls-key FILE       the PEM private key of --tls-cert (`krhr tls-selfsigned DIR` makes
                       both for a lab)
  --allow-plain-http   allow a --bind beyond loopback without TLS (the token and every
                       command then travel in clear text)
  --max-connections N  connections held at once (1..65536, default 256); more are answered
                       503 and closed; lowered to fit the file descriptor limit
  --max-connections-per-address N
                       connections from one address (an IPv6 /64) at once (1..65536, default
                       32)
  --allow-host NAME    also serve requests whose Host header names NAME (without the port),
                       e.g. robot.lab; others get 421 (repeatable; the bind address, and
                       localhost when bound to loopback, are always accepted)
  --allow-origin ORIGIN
                       also accept WebSocket connections from pages of ORIGIN, e.g.
                       http://robot.lab:8080; others get 403 (repeatable; the page's own origin
                       is always accepted)
  --web DIR            folder of the browser UI (default: the installed or source web/)
  --telemetry-hz HZ    state messages per second to each browser (1..500, default 100)
  --db FILE            session database (default: $XDG_DATA_HOME/krhr/krhr.db)
  --log-hz HZ          samples per second written to the database (default 250, 0 = all)
  --retention-max-mb N keep the session database below N MiB in use: at start and every
                       --retention-interval-s, the oldest ended sessions are deleted whole until
                       it fits (default 2048, 0 = no limit)
  --retention-days N   likewise, delete sessions that ended more than N days ago (default 0 =
                       keep them); the running session is never deleted
  --retention-interval-s N
                       how often retention and the free-space watermark run (default 60)
  --store-min-free-mb N
                       free-space watermark: below N MiB of room for the database the oldest
                       ended sessions are deleted, and if that is not enough logging stops
                       (the robot is unaffected) until there is room again (default 64;
                       0 = only a full disk stops it)
  --db-max-mb N        the database file never grows beyond N MiB (default 0 = no cap);
                       reaching it is handled like a full disk
  --allow-non-rt       run real drives even when real-time scheduling is refused
  --rt-priority N      SCHED_FIFO priority of the control thread (1..99, default 80)
  --cpu N              pin the control thread to CPU N
  --start-mode MODE    hold (enable the drives and hold the robot where it rests) or disabled;
                       default: hold in simulation, disabled with real drives
  --print-hz HZ        print the platform pose on stdout HZ times a second (default 1, 0 = never)
  --sim-fault SPEC     simulation only: a fault to rehearse (repeatable), at t seconds after
                       the start or at once without @t; SPEC is one of
                         drive:<bus>:<node>:emcy[@t]   EMCY 0x2310, the drive faults
                         silent:<bus>:<node>[@t]       the node is silent for 1 s
                         busoff:<bus>[@t]              the bus is off for 1 s
                         encoder_noise[:<bus>:<node>][@t]      spurious counts for 1 s
                         torque_saturation[:<bus>:<node>][@t]  torque capped for 2 s
                       e.g. drive:can1:2:emcy@3.0, busoff:can2@4, encoder_noise
  --help               this text
)";
}

StationOptions parse_station_options(std::span<const std::string_view> args) {
  StationOptions o;
  bool sim_given = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string_view arg = args[i];
    std::string_view value;
    bool has_inline = false;
    if (const auto eq = arg.find('='); arg.starts_with("--") && eq != std::string_view::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_inline = true;
    }
    auto next = [&]() -> std::string_view {
      if (has_inline) return value;
      if (i + 1 >= args.size()) throw UsageError(std::string(arg) + " needs a value");
      return args[++i];
    };
    auto flag = [&] {
      if (has_inline) throw UsageError(std::string(arg) + " takes no value");
    };
    if (arg == "--help" || arg == "-h") {
      flag();
      o.help = true;
    } else if (arg == "--config") {
      o.config_path = next();
    } else if (arg == "--sim") {
      flag();
      sim_given = true;
    } else if (arg == "--can") {
      o.can_buses = parse_can_list(next());
    } else if (arg == "--can-trace") {
      o.can_trace_path = next();
    } else if (arg == "--duration") {
      o.duration_s = parse_number(arg, next(), 0.0, 1e9);
    } else if (arg == "--bind") {
      o.bind = next();
    } else if (arg == "--port") {
      o.port = parse_int(arg, next(), 0, 65535);
    } else if (arg == "--token") {
      o.token = next();
      if (o.token.empty()) throw UsageError("--token must not be empty");
    } else if (arg == "--tls-cert") {
      o.tls_cert = next();
    } else if (arg == "--tls-key") {
      o.tls_key = next();
    } else if (arg == "--allow-plain-http") {
      flag();
      o.allow_plain_http = true;
    } else if (arg == "--max-connections") {
      o.max_connections = parse_int(arg, next(), 1, 65536);
    } else if (arg == "--max-connections-per-address") {
      o.max_connections_per_address = parse_int(arg, next(), 1, 65536);
    } else if (arg == "--allow-host") {
      o.allowed_hosts.push_back(parse_allowed_host(next()));
    } else if (arg == "--allow-origin") {
      o.allowed_origins.push_back(parse_allowed_origin(next()));
    } else if (arg == "--web") {
      o.web_dir = next();
    } else if (arg == "--telemetry-hz") {
      o.telemetry_hz = parse_number(arg, next(), 1.0, 500.0);
    } else if (arg == "--db") {
      o.db_path = next();
    } else if (arg == "--log-hz") {
      o.log_hz = parse_number(arg, next(), 0.0, 4000.0);
    } else if (arg == "--retention-max-mb") {
      o.retention_max_mb = parse_number(arg, next(), 0.0, 1e9);
    } else if (arg == "--retention-days") {
      o.retention_days = parse_number(arg, next(), 0.0, 1e6);
    } else if (arg == "--retention-interval-s") {
      o.retention_interval_s = parse_number(arg, next(), 0.1, 86400.0);
    } else if (arg == "--store-min-free-mb") {
      o.store_min_free_mb = parse_number(arg, next(), 0.0, 1e9);
    } else if (arg == "--db-max-mb") {
      o.db_max_mb = parse_number(arg, next(), 0.0, 1e9);
    } else if (arg == "--allow-non-rt") {
      flag();
      o.allow_non_rt = true;
    } else if (arg == "--rt-priority") {
      o.rt_priority = parse_int(arg, next(), 1, 99);
    } else if (arg == "--cpu") {
      o.cpu = parse_int(arg, next(), 0, 1023);
    } else if (arg == "--start-mode") {
      o.start_mode = next();
      if (o.start_mode != "hold" && o.start_mode != "disabled") {
        throw UsageError("--start-mode must be hold or disabled, not '" + o.start_mode + "'");
      }
    } else if (arg == "--sim-fault") {
      const std::string_view spec = next();
      if (spec.empty()) throw UsageError("--sim-fault needs a fault spec");
      o.sim_faults.emplace_back(spec);
    } else if (arg == "--print-hz") {
      o.print_hz = parse_number(arg, next(), 0.0, 1000.0);
    } else {
      throw UsageError("unknown option '" + std::string(args[i]) + "'");
    }
  }
  if (sim_given && !o.can_buses.empty()) {
    throw UsageError("--sim and --can exclude each other");
  }
  if (!o.sim_faults.empty() && !o.can_buses.empty()) {
    throw UsageError(
        "--sim-fault exists only in simulation: with --can the station runs real drives, and "
        "no fault is injected into them (leave out --can to rehearse on the simulated robot)");
  }
  if (o.tls_cert.empty() != o.tls_key.empty()) {
    throw UsageError("--tls-cert and --tls-key go together (the certificate and its key)");
  }
  o.sim = o.can_buses.empty();
  if (o.token.empty()) {
    if (const char* env = std::getenv("KRHR_TOKEN"); env != nullptr && *env != '\0') o.token = env;
  }
  return o;
}

std::optional<std::string> station_security_problem(const StationOptions& o) {
  const bool loopback = server::is_loopback_address(o.bind);
  if (o.token.empty() && !loopback) {
    return "--bind " + o.bind +
           " is not a loopback address: give an operator token (--token or KRHR_TOKEN; make "
           "one with `krhr token`)";
  }
  if (!o.token.empty()) {
    if (auto problem = server::token_problem(o.token)) {
      return (std::getenv("KRHR_TOKEN") != nullptr && o.token == std::getenv("KRHR_TOKEN")
                  ? "KRHR_TOKEN: "
                  : "--token: ") +
             *problem;
    }
  }
  if (!loopback && o.tls_cert.empty() && !o.allow_plain_http) {
    return "--bind " + o.bind +
           " reaches beyond this machine, and without TLS the operator token and every "
           "command would travel in clear text: give --tls-cert FILE --tls-key FILE (`krhr "
           "tls-selfsigned DIR` makes them for a lab), or --allow-plain-http on a network you "
           "trust";
  }
  return std::nullopt;
}

}  // namespace krhr::app
