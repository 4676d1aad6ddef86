// krhr_csv_export_bench: the CSV export of a 10-minute session at 250 Hz (every column), against
// the sqlite3 command-line shell's `-csv` output of the same rows and columns in the same
// order, on the same file. Prints MB/s of both (wall clock and CPU time, since this machine is
// shared) and their ratio; the goal is at least 30 % of sqlite3.
//   build/release/bench/krhr_csv_export_bench [--minutes 10] [--rate 250]
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "bench/synthetic_session.hpp"
#include "server/store/field_groups.hpp"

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

void print(const char* what, const Run& r) {
  std::printf("%-34s %7.1f MB %8zu lines  wall %6.2f s = %6.1f MB/s  CPU %6.2f s = %6.1f MB/s\n",
              what, r.bytes / 1e6, r.lines, r.wall_s, r.bytes / 1e6 / r.wall_s, r.cpu_s,
              r.bytes / 1e6 / r.cpu_s);
}

}  // namespace

int main(int argc, char** argv) {
  double minutes = 10, rate = 250;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--minutes") == 0) minutes = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--rate") == 0) rate = std::atof(argv[i + 1]);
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
    print("krhr export (256 KiB pieces)", ours);
    print("sqlite3 -csv (same rows, columns)", theirs);
    std::printf(
        "krhr / sqlite3: %.0f %% by wall clock (MB/s), %.0f %% by CPU time; rows/s %.0f vs %.0f"
        " (goal >= 30 %%)\n",
        100 * (ours.bytes / ours.wall_s) / (theirs.bytes / theirs.wall_s),
        100 * (ours.bytes / ours.cpu_s) / (theirs.bytes / theirs.cpu_s),
        static_cast<double>(ours.lines) / ours.wall_s,
        static_cast<double>(theirs.lines) / theirs.wall_s);
    std::filesystem::remove_all(folder);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "krhr_csv_export_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
