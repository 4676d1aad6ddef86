// Session store: the SessionWriter's throughput (batches as the logger thread writes them, real
// schema, one transaction and a WAL checkpoint per batch) beside a plain SQLite bulk insert of
// the same rows (one prepared INSERT, one transaction), in the same run, and bytes per sample.
#include <benchmark/benchmark.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/rt/spsc_ring.hpp"
#include "server/store/sample_columns.hpp"
#include "server/store/session_store.hpp"
#include "server/store/session_writer.hpp"

namespace {

using namespace krhr;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kRows = 60'000;      // one minute at 1 kHz
constexpr std::size_t kBatchRows = 2'000;  // one 100 ms batch at 20 kHz (the goal)
constexpr double kControlRate_hz = 1000;

std::vector<rt::Sample> make_rows() {
  std::vector<rt::Sample> rows(kRows);
  for (std::size_t k = 0; k < kRows; ++k) {
    rt::Sample& s = rows[k];
    s.t_s = static_cast<double>(k) / kControlRate_hz;
    s.seq = k;
    s.mode = controller::Mode::kGuide;
    store::SampleValues v{};
    for (std::size_t c = 0; c < v.size(); ++c) {
      v[c] = std::sin(0.001 * static_cast<double>(k) + static_cast<double>(c));
    }
    store::set_sample_values(s, v);
  }
  return rows;
}

class TempFolder {
 public:
  TempFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "krhr_bench_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempFolder() { std::filesystem::remove_all(path_); }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  [[nodiscard]] std::filesystem::path file(const char* name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct WriterRun {
  double seconds = 0;
  double bytes_per_sample = 0;
};

WriterRun run_writer(const std::vector<rt::Sample>& rows) {
  TempFolder folder;
  store::SessionStore sessions(folder.file("writer.db"));
  const std::int64_t id = sessions.begin_session("bench", "{}", kControlRate_hz);
  rt::SpscRing<rt::Sample> sample_ring(kBatchRows);
  rt::SpscRing<rt::Event> event_ring(64);
  store::SessionWriter writer(sessions.path(), id, sample_ring, event_ring, {.log_hz = 0});
  double seconds = 0;
  for (std::size_t first = 0; first < rows.size(); first += kBatchRows) {
    for (std::size_t k = first; k < std::min(rows.size(), first + kBatchRows); ++k) {
      if (!sample_ring.push(rows[k])) throw std::runtime_error("ring full");
    }
    const auto start = Clock::now();
    benchmark::DoNotOptimize(writer.write_batch());
    seconds += std::chrono::duration<double>(Clock::now() - start).count();
  }
  writer.stop();
  if (sessions.session(id).sample_count != static_cast<std::int64_t>(rows.size())) {
    throw std::runtime_error("the writer lost rows");
  }
  return {seconds, static_cast<double>(sessions.used_bytes()) / static_cast<double>(rows.size())};
}

void check(int rc, sqlite3* db, const char* what) {
  if (rc != SQLITE_OK && rc != SQLITE_DONE) {
    throw std::runtime_error(std::string(what) + ": " + sqlite3_errmsg(db));
  }
}

// The same rows into the same table with the SQLite C API only.
double run_plain_insert(const std::vector<rt::Sample>& rows) {
  TempFolder folder;
  const auto file = folder.file("plain.db");
  std::int64_t id = 0;
  {
    store::SessionStore sessions(file);  // the same schema and pragmas
    id = sessions.begin_session("bench", "{}", kControlRate_hz);
  }
  sqlite3* db = nullptr;
  check(sqlite3_open(file.c_str(), &db), db, "open");
  check(sqlite3_exec(db, "PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON", nullptr, nullptr,
                     nullptr),
        db, "pragmas");
  const std::string sql = store::sample_insert_sql("samples", "session_id");
  sqlite3_stmt* insert = nullptr;
  check(sqlite3_prepare_v2(db, sql.c_str(), -1, &insert, nullptr), db, "prepare");

  const auto start = Clock::now();
  check(sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr), db, "begin");
  for (const rt::Sample& s : rows) {
    int p = 1;
    sqlite3_bind_int64(insert, p++, id);
    sqlite3_bind_double(insert, p++, s.t_s);
    sqlite3_bind_int64(insert, p++, static_cast<sqlite3_int64>(s.seq));
    sqlite3_bind_text(insert, p++, "guide", -1, SQLITE_STATIC);
    for (double v : store::sample_values(s))
      sqlite3_bind_double(insert, p++, v);
    check(sqlite3_step(insert), db, "insert");
    sqlite3_reset(insert);
  }
  check(sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr), db, "commit");
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();

  sqlite3_finalize(insert);
  sqlite3_close(db);
  return seconds;
}

void BM_StoreWriterVsPlainInsert(benchmark::State& state) {
  const std::vector<rt::Sample> rows = make_rows();
  double writer_s = 0, plain_s = 0, bytes_per_sample = 0;
  for (auto _ : state) {
    const WriterRun writer = run_writer(rows);
    const double plain = run_plain_insert(rows);
    state.SetIterationTime(writer.seconds);
    writer_s += writer.seconds;
    plain_s += plain;
    bytes_per_sample = writer.bytes_per_sample;
  }
  const double n = static_cast<double>(state.iterations()) * static_cast<double>(rows.size());
  const double writer_rate = n / writer_s, plain_rate = n / plain_s;
  state.counters["writer_rows_per_s"] = writer_rate;
  state.counters["plain_rows_per_s"] = plain_rate;
  state.counters["writer_over_plain"] = writer_rate / plain_rate;   // goal >= 0.5
  state.counters["writer_x_1kHz"] = writer_rate / kControlRate_hz;  // goal >= 20
  state.counters["bytes_per_sample"] = bytes_per_sample;
  state.counters["batch_rows"] = static_cast<double>(kBatchRows);
}
BENCHMARK(BM_StoreWriterVsPlainInsert)
    ->UseManualTime()
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond);

}  // namespace
