// krhr_csv_export_bench: the CSV export of a 10-minute session at 250 Hz (every column), against
// the sqlite3 command-line shell's `-csv` output of the same rows and columns in the same
// order, on the same file: the store's export (in this process) and the same export over HTTP
// from a running station (`krhr --sim` on the file, GET /api/sessions/{id}/export.csv on
// loopback, the body decoded and counted, never kept), and the MCAP export over HTTP. Prints
// MB/s of each (wall clock and CPU time, since this machine is shared), their ratio to
// sqlite3 (the goal is at least 30 %), and what the control loop did meanwhile.
//   build/release/bench/krhr_csv_export_bench [--minutes 10] [--rate 250] [--http 0]
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "bench/loopback_http.hpp"
#include "bench/synthetic_session.hpp"
#include "server/store/field_groups.hpp"
#include "tests/app/krhr_child.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double cpu_s(int who) {
  rusage u{};
  getrusage(who, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Run {
  double bytes = 0;
  std::size_t lines = 0;
  double wall_s = 0;
  double cpu_s = 0;
};

// What GET .../export.csv does: the header, then 256 KiB pieces in short queries.
Run run_export(const std::filesystem::path& file, std::int64_t id) {
  krhr::store::SessionStore store(file);
  krhr::store::CsvExportCursor cursor;
  const double inf = std::numeric_limits<double>::infinity();
  Run r;
  const double cpu0 = cpu_s(RUSAGE_SELF);
  const auto t0 = Clock::now();
  std::string piece;
  bool more = true;
  while (more) {
    piece.clear();
    more = store.export_csv_chunk(id, -inf, inf, {}, cursor, piece, 256 * 1024);
    r.bytes += static_cast<double>(piece.size());
    for (const char c : piece)
      r.lines += c == '\n' ? 1 : 0;
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.cpu_s = cpu_s(RUSAGE_SELF) - cpu0;
  return r;
}

Run run_sqlite3(const std::filesystem::path& file, std::int64_t id) {
  std::string columns = "t";
  for (const krhr::store::FieldColumn* c : krhr::store::resolve_columns({}))
    columns += ", " + std::string(c->name);
  const std::string sql = "SELECT " + columns +
                          " FROM samples WHERE session_id = " + std::to_string(id) +
                          " AND t >= -1e300 AND t <= 1e300 ORDER BY t, rowid";
  const std::string command = "sqlite3 -csv '" + file.string() + "' '" + sql + "'";
  Run r;
  const double cpu0 = cpu_s(RUSAGE_CHILDREN);
  const auto t0 = Clock::now();
  FILE* out = popen(command.c_str(), "r");
  if (out == nullptr) throw std::runtime_error("cannot run sqlite3");
  std::vector<char> buffer(1 << 16);
  for (std::size_t n; (n = std::fread(buffer.data(), 1, buffer.size(), out)) > 0;) {
    r.bytes += static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i)
      r.lines += buffer[i] == '\n' ? 1 : 0;
  }
  if (pclose(out) != 0)
    throw std::runtime_error("sqlite3 failed (is the sqlite3 package installed?)");
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.cpu_s = cpu_s(RUSAGE_CHILDREN) - cpu0;
  return r;
}

// CPU seconds (user + system) process `pid` used so far.
double process_cpu_s(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');  // after the command name, which may hold spaces
  if (close == std::string::npos) return 0;
  std::istringstream fields(text.substr(close + 2));
  std::string skip;
  for (int i = 3; i < 14; ++i)
    fields >> skip;  // fields 3..13
  double utime = 0, stime = 0;
  fields >> utime >> stime;
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// GET `target` from the station; `cpu_s` is the station's CPU time meanwhile (all its threads:
// the control loop's share included).
Run run_http(unsigned short port, pid_t station, const std::string& target) {
  Run r;
  const double cpu0 = process_cpu_s(station);
  const auto t0 = Clock::now();
  const krhr::bench::Download d = krhr::bench::http_get(port, target);
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.cpu_s = process_cpu_s(station) - cpu0;
  if (d.status != 200) throw std::runtime_error(target + ": HTTP " + std::to_string(d.status));
  r.bytes = d.bytes;
  r.lines = d.lines;
  return r;
}

// A counter or gauge of the station's /metrics.
double metric(unsigned short port, const std::string& name) {
  const std::string text = [&] {
    // /metrics is small: kept whole.
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    std::string all;
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) {
      const std::string req = "GET /metrics HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                              "\r\nConnection: close\r\n\r\n";
      (void)::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
      char buffer[8192];
      for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;)
        all.append(buffer, static_cast<std::size_t>(n));
    }
    ::close(fd);
    return all;
  }();
  const std::size_t at = text.find("\n" + name + " ");
  return at == std::string::npos ? std::nan("") : std::atof(text.c_str() + at + name.size() + 2);
}

void print(const char* what, const Run& r) {
  std::printf("%-34s %7.1f MB %8zu lines  wall %6.2f s = %6.1f MB/s  CPU %6.2f s = %6.1f MB/s\n",
              what, r.bytes / 1e6, r.lines, r.wall_s, r.bytes / 1e6 / r.wall_s, r.cpu_s,
              r.bytes / 1e6 / r.cpu_s);
}

// The station (`krhr --sim`) on the session file: the CSV export over HTTP, best of three, its
// ratio to sqlite3, the MCAP export, and the control loop's overruns meanwhile.
void run_station(const std::filesystem::path& folder, const std::filesystem::path& file,
                 std::int64_t id, const std::function<void(const char*, const Run&)>& ratio) {
  krhr::app::test::KrhrChild station(
      {"--sim", "--port", "0", "--db", file.string(), "--print-hz", "0", "--duration", "3600",
       "--config", std::string(KRHR_SOURCE_DIR) + "/config/robot.json"},
      folder, "station");
  const auto port = station.port(std::chrono::seconds(120));
  if (!port) throw std::runtime_error("the station did not start: " + station.err());
  const std::string csv = "/api/sessions/" + std::to_string(id) + "/export.csv";
  const std::string mcap = "/api/sessions/" + std::to_string(id) + "/export.mcap";
  (void)run_http(*port, station.pid(), csv);  // warm up
  const double cycles0 = metric(*port, "krhr_loop_cycles_total");
  const double overruns0 = metric(*port, "krhr_loop_overruns_total");
  Run best{};
  for (int k = 0; k < 3; ++k) {
    const Run r = run_http(*port, station.pid(), csv);
    if (k == 0 || r.wall_s < best.wall_s) best = r;
  }
  const Run m = run_http(*port, station.pid(), mcap);
  const double cycles = metric(*port, "krhr_loop_cycles_total") - cycles0;
  const double overruns = metric(*port, "krhr_loop_overruns_total") - overruns0;
  print("krhr HTTP export.csv (station CPU)", best);
  ratio("HTTP export", best);
  std::printf("%-34s %7.1f MB %8.0f samples  wall %6.2f s = %6.1f MB/s  CPU %6.2f s = %6.1f MB/s\n",
              "krhr HTTP export.mcap (station CPU)", m.bytes / 1e6,
              static_cast<double>(best.lines > 0 ? best.lines - 1 : 0), m.wall_s,
              m.bytes / 1e6 / m.wall_s, m.cpu_s, m.bytes / 1e6 / m.cpu_s);
  std::printf(
      "control loop during the HTTP exports: %.0f cycles, %.0f overruns, wake-up latency max "
      "%.0f us (the loaded machine's stalls included)\n",
      cycles, overruns, metric(*port, "krhr_loop_latency_max_us"));
  station.signal(SIGTERM);
  (void)station.wait(std::chrono::seconds(30));
}

}  // namespace

int main(int argc, char** argv) {
  double minutes = 10, rate = 250;
  bool http = true;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--minutes") == 0) minutes = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--rate") == 0) rate = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--http") == 0) http = std::atoi(argv[i + 1]) != 0;
  }
  try {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "krhr_csv_export_bench_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    const std::filesystem::path folder = pattern;
    const auto file = folder / "export.db";
    const auto session = krhr::bench::write_synthetic_session(file, minutes * 60, rate);
    std::printf("session: %zu samples (%.0f min at %.0f Hz), %zu columns each\n", session.rows,
                minutes, rate, 1 + krhr::store::resolve_columns({}).size());
    (void)run_export(file, session.id);  // warm the page cache for both
    Run ours{}, theirs{};
    double best_ours = 0, best_theirs = 0;
    for (int k = 0; k < 3; ++k) {  // the best of three: the machine is shared
      const Run a = run_export(file, session.id);
      const Run b = run_sqlite3(file, session.id);
      if (best_ours == 0 || a.wall_s < ours.wall_s) ours = a, best_ours = a.wall_s;
      if (best_theirs == 0 || b.wall_s < theirs.wall_s) theirs = b, best_theirs = b.wall_s;
    }
    print("krhr store export (256 KiB pieces)", ours);
    print("sqlite3 -csv (same rows, columns)", theirs);
    const auto ratio = [&](const char* what, const Run& r) {
      std::printf(
          "%s / sqlite3: %.0f %% by wall clock (MB/s), %.0f %% by CPU time; rows/s %.0f vs %.0f"
          " (goal >= 30 %%)\n",
          what, 100 * (r.bytes / r.wall_s) / (theirs.bytes / theirs.wall_s),
          100 * (r.bytes / r.cpu_s) / (theirs.bytes / theirs.cpu_s),
          static_cast<double>(r.lines) / r.wall_s,
          static_cast<double>(theirs.lines) / theirs.wall_s);
    };
    ratio("store export", ours);
    if (http) run_station(folder, file, session.id, ratio);
    std::filesystem::remove_all(folder);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "krhr_csv_export_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
