// Session export: the MCAP export (every channel, zstd chunks, indexes) beside the CSV export
// of the same session (all fields), at full stored rate, from the same SQLite store: MB/s,
// samples/s and bytes per sample of each, and of the store itself (pages in use / samples).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/rt/spsc_ring.hpp"
#include "server/export/session_mcap.hpp"
#include "server/store/sample_columns.hpp"
#include "server/store/session_store.hpp"
#include "server/store/session_writer.hpp"

namespace {

using namespace krhr;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kRows = 60'000;  // four minutes logged at 250 Hz
constexpr double kLogRate_hz = 250;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Smooth motion, as a hand-guided session logs it: every column a slow sinusoid of its own
// (0.1..1.2 Hz) with a small ripple, so neighbouring samples differ in their last digits only
// as much as real ones do.
rt::Sample smooth_sample(std::size_t k) {
  rt::Sample s;
  s.t_s = static_cast<double>(k) / kLogRate_hz;
  s.seq = 4 * k;
  s.mode = (k / 5000) % 2 == 0 ? controller::Mode::kGuide : controller::Mode::kHold;
  store::SampleValues v{};
  for (std::size_t c = 0; c < v.size(); ++c) {
    const double f = 0.1 + 0.02 * static_cast<double>(c);
    v[c] = std::sin(2 * M_PI * f * s.t_s + static_cast<double>(c)) +
           1e-4 * std::sin(2 * M_PI * 37 * s.t_s + 3.0 * static_cast<double>(c));
  }
  store::set_sample_values(s, v);
  return s;
}

// The session exported: a synthetic one (kRows smooth samples, 200 parameter changes) in a
// temporary store, or a recorded one: KRHR_BENCH_EXPORT_DB=FILE (and KRHR_BENCH_EXPORT_SESSION=ID,
// default 1), e.g. a store the station wrote.
class Session {
 public:
  Session() {
    if (const char* db = std::getenv("KRHR_BENCH_EXPORT_DB")) {
      store_.emplace(db);
      const char* id = std::getenv("KRHR_BENCH_EXPORT_SESSION");
      id_ = id != nullptr ? std::atoll(id) : 1;
      rows_ = static_cast<std::size_t>(store_->session(id_).sample_count);
      return;
    }
    std::string pattern =
        (std::filesystem::temp_directory_path() / "krhr_mcap_export_bench_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    folder_ = pattern;
    store_.emplace(folder_ / "export.db");
    id_ = store_->begin_session("bench", "{}", 1000);
    rt::SpscRing<rt::Sample> samples(kRows + 1);
    rt::SpscRing<rt::Event> events(256);
    for (std::size_t k = 0; k < kRows; ++k)
      (void)samples.push(smooth_sample(k));
    for (int e = 0; e < 200; ++e) {
      rt::Event event;
      event.t_s = e;
      event.kind = rt::EventKind::kParamChange;
      event.set_name("guide_damping_linear");
      event.set_text("N s/m");
      event.new_value = e;
      (void)events.push(event);
    }
    store::SessionWriter writer(store_->path(), id_, samples, events, {.log_hz = 0});
    writer.stop();
    store_->end_session(id_, store::EndReason::kStopped);
    rows_ = kRows;
  }
  ~Session() {
    store_.reset();
    if (!folder_.empty()) std::filesystem::remove_all(folder_);
  }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  store::SessionStore& store() { return *store_; }
  [[nodiscard]] std::int64_t id() const { return id_; }
  [[nodiscard]] std::size_t rows() const { return rows_; }

 private:
  std::filesystem::path folder_;
  std::optional<store::SessionStore> store_;
  std::int64_t id_ = 0;
  std::size_t rows_ = 0;
};

void report(benchmark::State& state, const Session& session, double bytes, double seconds) {
  const auto rows = static_cast<double>(session.rows());
  const double n = static_cast<double>(state.iterations()) * rows;
  state.counters["MB_per_s"] = bytes * static_cast<double>(state.iterations()) / 1e6 / seconds;
  state.counters["samples_per_s"] = n / seconds;
  state.counters["bytes_per_sample"] = bytes / rows;
}

// Argument: the zstd level (1: the export's).
void BM_ExportMcap(benchmark::State& state) {
  Session session;
  mcap::WriterOptions options = exporting::default_mcap_options();
  options.zstd_level = static_cast<int>(state.range(0));
  double bytes = 0, seconds = 0;
  for (auto _ : state) {
    std::string file;
    const auto start = Clock::now();
    exporting::SessionMcapExport exporter(session.store(), {session.id(), -kInf, kInf, {}},
                                          options);
    while (exporter.next(session.store(), file, 1024 * 1024)) {
    }
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    state.SetIterationTime(s);
    seconds += s;
    bytes = static_cast<double>(file.size());
  }
  report(state, session, bytes, seconds);
  state.counters["sqlite_bytes_per_sample"] =
      static_cast<double>(session.store().used_bytes()) / static_cast<double>(session.rows());
}
BENCHMARK(BM_ExportMcap)
    ->Arg(1)
    ->Arg(3)
    ->Arg(9)
    ->UseManualTime()
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond);

// As GET /api/sessions/{id}/export.csv streams it: 256 KiB pieces of short queries.
void BM_ExportCsv(benchmark::State& state) {
  Session session;
  double bytes = 0, seconds = 0;
  for (auto _ : state) {
    store::CsvExportCursor cursor;
    std::string piece;
    std::size_t total = 0;
    const auto start = Clock::now();
    while (session.store().export_csv_chunk(session.id(), -kInf, kInf, {}, cursor, piece,
                                            256 * 1024)) {
      total += piece.size();
      piece.clear();
    }
    total += piece.size();
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    state.SetIterationTime(s);
    seconds += s;
    bytes = static_cast<double>(total);
  }
  report(state, session, bytes, seconds);
}
BENCHMARK(BM_ExportCsv)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace
