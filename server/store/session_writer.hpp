#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "control/rt/event.hpp"
#include "control/rt/sample.hpp"
#include "control/rt/spsc_ring.hpp"
#include "server/store/batch_writer.hpp"
#include "server/store/black_box_window.hpp"
#include "server/store/log_rate_filter.hpp"
#include "server/store/writer_items.hpp"

namespace krhr::store {

struct WriterOptions {
  double log_hz = 250;                    // samples per second to disk; 0 = every cycle
  std::chrono::milliseconds period{100};  // one batch (one transaction) per period
  // A PASSIVE checkpoint follows a batch once the WAL holds this much or this long has passed
  // since the last one (0 = after every batch). Each checkpoint costs two fsyncs, which is
  // most of a batch's time at high rates.
  std::uint64_t checkpoint_wal_bytes = 4 << 20;
  std::chrono::milliseconds checkpoint_period{1000};
  std::size_t max_pending_samples = 200'000;  // kept for retry while commits fail
  // Logging stops (the loop runs on) when the room the store can still grow into falls below
  // this, and restarts once there is kResumeMarginBytes more; a full disk stops it too.
  std::uint64_t min_free_bytes = 64ULL << 20;
  std::uint64_t max_db_bytes = 0;  // the database's size cap (0 = none); reaching it = full
  // Told (on the writer thread) when logging stops and when it resumes, one line each.
  std::function<void(const std::string&)> notice = {};
};

// How far above the watermark the room must be before logging restarts.
inline constexpr std::uint64_t kResumeMarginBytes = 2ULL << 20;

struct WriterStats {
  std::uint64_t samples_received = 0;  // popped from the ring
  std::uint64_t samples_written = 0;   // committed (after decimation)
  std::uint64_t events_written = 0;
  std::uint64_t param_changes_written = 0;
  std::uint64_t black_boxes_written = 0;
  std::uint64_t samples_lost = 0;  // ring overflow + given up after failed commits
  std::uint64_t events_lost = 0;
  std::uint64_t batches = 0;
  std::uint64_t failed_batches = 0;
  double max_batch_s = 0;  // longest commit
  std::string last_error;  // of the last failed batch or checkpoint; empty if none
  // Whether samples go to disk now; when not, why (full disk, watermark) and since when.
  bool logging = true;
  std::string stop_reason;
  double stopped_at_t = 0;
  std::uint64_t stops = 0;       // times logging stopped
  std::uint64_t room_bytes = 0;  // what the store can still grow into (last batch)

  [[nodiscard]] std::uint64_t rows_written() const noexcept {
    return samples_written + events_written + param_changes_written;
  }
  [[nodiscard]] std::uint64_t rows_lost() const noexcept { return samples_lost + events_lost; }
};

// The logger thread of one session. Every `period` it drains the sample and event rings (their
// consumer side: the control thread is the producer and is never waited for) and the queue of
// submitted parameter changes and black boxes, writes them in one transaction, then
// checkpoints the WAL when it has grown or aged enough (TRUNCATE when idle). Samples go to disk at
// log_hz. Ring overflow (dropped() grew) becomes a `data_gap` event with the count in `detail`.
//
// A failed commit (locked too long) keeps the batch for the next period, up to
// max_pending_samples, and is reported in stats(); the thread never dies of it. A full disk
// (or database size cap), or less room than min_free_bytes, stops the logging of samples: a
// `data_gap` event `logging_stopped` says why, every sample from then on is counted lost, the
// events are still written while they fit, and logging restarts (`logging_resumed`, with the
// count) once there is room again. Nothing of this ever blocks the control thread.
//
//   SessionStore store(file);
//   const std::int64_t id = store.begin_session(KRHR_VERSION, config_json, rate_hz);
//   SessionWriter writer(file, id, sample_ring, event_ring, {.log_hz = 250});
//   writer.start();
//   ...                                   // the control thread pushes into the rings
//   writer.stop();                        // everything pushed before is on disk
//   store.end_session(id, EndReason::kStopped);
class SessionWriter {
 public:
  // Opens its own connection to `file`. The session must exist and be running.
  SessionWriter(const std::filesystem::path& file, std::int64_t session_id,
                rt::SpscRing<rt::Sample>& samples, rt::SpscRing<rt::Event>& events,
                WriterOptions options = {});
  ~SessionWriter();  // stop()
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  void start();
  // Drains everything in the rings and queue, commits, and joins the thread.
  void stop();

  // From any non-real-time thread.
  void submit(ParamChange change);
  void submit(BlackBox box);
  // An event from a non-real-time thread (operator actions seen by the server).
  void submit(const rt::Event& event, Role role);

  // One batch on the calling thread: what the thread does every period. Only while the
  // thread is not running (tests, benchmarks). Returns the samples committed.
  std::size_t write_batch();

  [[nodiscard]] WriterStats stats() const;

 private:
  void run();
  void collect();
  void note_drops();
  // Stops or restarts the logging of samples from the room left (and a full disk).
  void watch_room(bool disk_full, std::string_view why);
  void stop_logging(std::string reason);
  void drop_samples_while_stopped();

  rt::SpscRing<rt::Sample>& sample_ring_;
  rt::SpscRing<rt::Event>& event_ring_;
  WriterOptions options_;
  BatchWriter out_;
  LogRateFilter filter_;
  BlackBoxWindow black_box_window_;  // last seconds at full rate, for fault black boxes
  OverviewBuilder overview_;         // buckets of the stored samples

  Batch batch_;        // writer thread only
  double last_t_ = 0;  // time of the newest sample seen
  std::uint64_t samples_dropped_seen_;
  std::uint64_t events_dropped_seen_;
  bool wal_dirty_ = false;
  bool logging_ = true;                                  // writer thread only; mirrored in stats_
  std::chrono::steady_clock::time_point retry_after_{};  // a stopped writer's next commit
  std::uint64_t lost_since_stop_ = 0;                    // samples lost while logging is stopped
  std::chrono::steady_clock::time_point last_checkpoint_;

  std::mutex queue_mutex_;
  Batch queue_;  // submitted, not yet collected

  mutable std::mutex stats_mutex_;
  WriterStats stats_;

  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace krhr::store
