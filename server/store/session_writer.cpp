#include "server/store/session_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#include "server/store/store_error.hpp"

namespace krhr::store {

namespace {
constexpr std::size_t kMaxPendingBlackBoxes = 16;
// stop() gives up draining after this many failed commits, or after this many batches if the
// producer has not stopped.
constexpr int kFinalAttempts = 3;
constexpr int kFinalBatches = 64;
// While logging is stopped the events kept for a later commit are bounded too.
constexpr std::size_t kMaxPendingEventsStopped = 2000;
constexpr std::chrono::seconds kRetryWhileStopped{1};

std::string mib(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / 1048576.0);
  return text;
}

const WriterOptions& checked(const WriterOptions& options) {
  if (!(std::isfinite(options.log_hz) && options.log_hz >= 0)) {
    throw BadRequestError("writer log_hz must be >= 0 Hz (0 = every cycle), not " +
                          std::to_string(options.log_hz));
  }
  if (options.period.count() <= 0) {
    throw BadRequestError("writer period must be > 0 ms, not " +
                          std::to_string(options.period.count()));
  }
  return options;
}

PendingEvent data_gap(double t_s, std::string_view ring, std::uint64_t lost) {
  PendingEvent gap;
  gap.event.t_s = t_s;
  gap.event.kind = rt::EventKind::kDataGap;
  gap.event.detail = static_cast<std::uint32_t>(
      std::min<std::uint64_t>(lost, std::numeric_limits<std::uint32_t>::max()));
  gap.event.set_name(ring);
  gap.event.set_text(std::to_string(lost) + " lost: the " + std::string(ring) + " was full");
  return gap;
}

template <typename T>
void append(std::vector<T>& to, std::vector<T>& from) {
  to.insert(to.end(), std::make_move_iterator(from.begin()), std::make_move_iterator(from.end()));
  from.clear();
}

// Drops the oldest items beyond `limit`; returns how many.
template <typename T>
std::size_t trim_oldest(std::vector<T>& items, std::size_t limit) {
  if (items.size() <= limit) return 0;
  const std::size_t excess = items.size() - limit;
  items.erase(items.begin(), items.begin() + static_cast<std::ptrdiff_t>(excess));
  return excess;
}
}  // namespace

SessionWriter::SessionWriter(const std::filesystem::path& file, std::int64_t session_id,
                             rt::SpscRing<rt::Sample>& samples, rt::SpscRing<rt::Event>& events,
                             WriterOptions options)
    : sample_ring_(samples),
      event_ring_(events),
      options_(checked(options)),
      out_(file, session_id),
      filter_(options_.log_hz),
      samples_dropped_seen_(samples.dropped()),
      events_dropped_seen_(events.dropped()),
      last_checkpoint_(std::chrono::steady_clock::now()) {
  out_.limit_size(options_.max_db_bytes);
  out_.record_log_hz(options_.log_hz);
  batch_.samples.reserve(samples.capacity());
}

SessionWriter::~SessionWriter() {
  try {
    stop();
  } catch (...) {  // NOLINT(bugprone-empty-catch): nothing left to report to from a destructor
  }
}

void SessionWriter::start() {
  if (thread_.joinable()) return;
  {
    const std::lock_guard lock(wake_mutex_);
    stopping_ = false;
  }
  thread_ = std::thread([this] { run(); });
}

void SessionWriter::stop() {
  {
    const std::lock_guard lock(wake_mutex_);
    stopping_ = true;
  }
  if (thread_.joinable()) {
    wake_.notify_all();
    thread_.join();
  } else {
    run();  // not started: drain on the calling thread (stopping_ makes run() skip its loop)
  }
}

void SessionWriter::submit(ParamChange change) {
  const std::lock_guard lock(queue_mutex_);
  queue_.param_changes.push_back(std::move(change));
}

void SessionWriter::submit(BlackBox box) {
  const std::lock_guard lock(queue_mutex_);
  queue_.black_boxes.push_back(std::move(box));
}

void SessionWriter::submit(const rt::Event& event, Role role) {
  const std::lock_guard lock(queue_mutex_);
  queue_.events.push_back({event, role});
}

void SessionWriter::note_drops() {
  std::uint64_t samples_lost = 0, events_lost = 0;
  if (const auto dropped = sample_ring_.dropped(); dropped > samples_dropped_seen_) {
    samples_lost = dropped - samples_dropped_seen_;
    samples_dropped_seen_ = dropped;
    batch_.events.push_back(data_gap(last_t_, "sample ring", samples_lost));
  }
  if (const auto dropped = event_ring_.dropped(); dropped > events_dropped_seen_) {
    events_lost = dropped - events_dropped_seen_;
    events_dropped_seen_ = dropped;
    batch_.events.push_back(data_gap(last_t_, "event ring", events_lost));
  }
  if (samples_lost + events_lost > 0) {
    const std::lock_guard lock(stats_mutex_);
    stats_.samples_lost += samples_lost;
    stats_.events_lost += events_lost;
  }
}

void SessionWriter::collect() {
  // At most one ring's worth per batch, so a producer faster than SQLite cannot keep a batch
  // open for ever.
  std::uint64_t received = 0;
  rt::Sample sample;
  for (std::size_t i = 0; i < sample_ring_.capacity() && sample_ring_.pop(sample); ++i) {
    ++received;
    if (std::isfinite(sample.t_s)) last_t_ = sample.t_s;
    if (filter_.keep(sample.t_s)) {
      batch_.samples.push_back(sample);
      overview_.add(sample, batch_.overview);
    }
    black_box_window_.add(sample);
  }
  if (received > 0) batch_.overview_open = overview_.open();
  rt::Event event;
  for (std::size_t i = 0; i < event_ring_.capacity() && event_ring_.pop(event); ++i) {
    batch_.events.push_back({event, role_of(event)});
    // A parameter change is also a row of `param_changes` (name, old, new, unit, who).
    if (event.kind == rt::EventKind::kParamChange) {
      batch_.param_changes.push_back({event.t_s, std::string(event.name_view()), event.old_value,
                                      event.new_value, std::string(event.text_view()),
                                      role_of(event)});
    }
    // Samples are drained before events, so the window already reaches past the fault.
    if (event.kind == rt::EventKind::kFault)
      batch_.black_boxes.push_back(black_box_window_.cut(event));
  }
  note_drops();
  {
    const std::lock_guard lock(queue_mutex_);
    append(batch_.events, queue_.events);
    append(batch_.param_changes, queue_.param_changes);
    append(batch_.black_boxes, queue_.black_boxes);
  }
  const std::lock_guard lock(stats_mutex_);
  stats_.samples_received += received;
}

void SessionWriter::stop_logging(std::string reason) {
  logging_ = false;
  lost_since_stop_ = 0;
  PendingEvent stop;
  stop.event.t_s = last_t_;
  stop.event.kind = rt::EventKind::kDataGap;
  stop.event.set_name("logging_stopped");
  stop.event.set_text(reason);
  batch_.events.push_back(stop);
  if (options_.notice) options_.notice("logging stopped: " + reason);
  const std::lock_guard lock(stats_mutex_);
  stats_.logging = false;
  stats_.stop_reason = std::move(reason);
  stats_.stopped_at_t = last_t_;
  ++stats_.stops;
}

void SessionWriter::watch_room(bool disk_full, std::string_view why) {
  std::uint64_t room = 0;
  try {
    room = out_.room_bytes(options_.max_db_bytes);
  } catch (const std::exception&) {
    room = 0;  // cannot tell: as if there were none
  }
  {
    const std::lock_guard lock(stats_mutex_);
    stats_.room_bytes = room;
  }
  if (logging_) {
    if (disk_full) {
      stop_logging("the store is full (" + std::string(why) +
                   "): samples are not logged until there is room again");
    } else if (room < options_.min_free_bytes) {
      stop_logging("only " + mib(room) + " left for the store, below the " +
                   mib(options_.min_free_bytes) +
                   " watermark: samples are not logged until there is room again");
    }
    return;
  }
  if (disk_full || room < options_.min_free_bytes + kResumeMarginBytes) return;
  logging_ = true;
  PendingEvent resume;
  resume.event.t_s = last_t_;
  resume.event.kind = rt::EventKind::kDataGap;
  resume.event.detail = static_cast<std::uint32_t>(
      std::min<std::uint64_t>(lost_since_stop_, std::numeric_limits<std::uint32_t>::max()));
  resume.event.set_name("logging_resumed");
  resume.event.set_text(std::to_string(lost_since_stop_) + " samples not logged; " + mib(room) +
                        " of room again");
  batch_.events.push_back(resume);
  if (options_.notice) {
    options_.notice("logging resumed: " + std::string(resume.event.text_view()));
  }
  const std::lock_guard lock(stats_mutex_);
  stats_.logging = true;
  stats_.stop_reason.clear();
}

void SessionWriter::drop_samples_while_stopped() {
  if (logging_) return;
  const std::size_t samples = batch_.samples.size();
  batch_.samples.clear();
  lost_since_stop_ += samples;
  const std::size_t events = trim_oldest(batch_.events, kMaxPendingEventsStopped);
  trim_oldest(batch_.black_boxes, 1);
  const std::lock_guard lock(stats_mutex_);
  stats_.samples_lost += samples;
  stats_.events_lost += events;
}

std::size_t SessionWriter::write_batch() {
  collect();
  watch_room(false, {});
  drop_samples_while_stopped();
  if (batch_.empty()) {
    // An idle WAL is truncated, but not while the disk is short: its space is the room the
    // events and the end of the session are written into.
    if (wal_dirty_ && logging_ && out_.checkpoint(BatchWriter::Checkpoint::kTruncate)) {
      wal_dirty_ = false;
    }
    return 0;
  }
  if (!logging_ && std::chrono::steady_clock::now() < retry_after_) return 0;
  const auto started = std::chrono::steady_clock::now();
  try {
    out_.write(batch_);
  } catch (const StoreFullError& e) {
    {
      const std::lock_guard lock(stats_mutex_);
      ++stats_.failed_batches;
      stats_.last_error = e.what();
    }
    watch_room(true, "database or disk is full");
    drop_samples_while_stopped();
    retry_after_ = std::chrono::steady_clock::now() + kRetryWhileStopped;
    return 0;
  } catch (const std::exception& e) {
    const std::size_t samples_lost = trim_oldest(batch_.samples, options_.max_pending_samples);
    const std::size_t events_lost = trim_oldest(batch_.events, options_.max_pending_samples);
    trim_oldest(batch_.black_boxes, kMaxPendingBlackBoxes);
    if (samples_lost > 0) batch_.events.push_back(data_gap(last_t_, "store", samples_lost));
    const std::lock_guard lock(stats_mutex_);
    ++stats_.failed_batches;
    stats_.samples_lost += samples_lost;
    stats_.events_lost += events_lost;
    stats_.last_error = e.what();
    return 0;
  }
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const std::size_t written = batch_.samples.size();
  {
    const std::lock_guard lock(stats_mutex_);
    ++stats_.batches;
    stats_.samples_written += written;
    stats_.events_written += batch_.events.size();
    stats_.param_changes_written += batch_.param_changes.size();
    stats_.black_boxes_written += batch_.black_boxes.size();
    stats_.max_batch_s = std::max(stats_.max_batch_s, elapsed_s);
  }
  batch_.clear();
  wal_dirty_ = true;
  const auto now = std::chrono::steady_clock::now();
  if (out_.wal_bytes() >= options_.checkpoint_wal_bytes ||
      now - last_checkpoint_ >= options_.checkpoint_period) {
    last_checkpoint_ = now;
    try {
      out_.checkpoint(BatchWriter::Checkpoint::kPassive);
    } catch (const StoreFullError& e) {
      // The database file could not grow: what it could not take stays in the WAL.
      const std::lock_guard lock(stats_mutex_);
      stats_.last_error = e.what();
    }
  }
  return written;
}

void SessionWriter::run() {
  const auto guarded_batch = [this] {
    try {
      write_batch();
    } catch (const std::exception& e) {
      const std::lock_guard lock(stats_mutex_);
      stats_.last_error = e.what();
    }
  };
  auto next = std::chrono::steady_clock::now() + options_.period;
  std::unique_lock lock(wake_mutex_);
  while (!stopping_) {
    if (wake_.wait_until(lock, next, [this] { return stopping_; })) break;
    lock.unlock();
    guarded_batch();
    next = std::max(next + options_.period, std::chrono::steady_clock::now());
    lock.lock();
  }
  lock.unlock();
  // Final drain: until the rings, the queue and the pending batch are empty.
  int failures = 0;
  for (int round = 0; round < kFinalBatches && failures < kFinalAttempts; ++round) {
    const std::uint64_t failed_before = stats().failed_batches;
    guarded_batch();
    if (stats().failed_batches != failed_before) {
      ++failures;
      continue;
    }
    bool queued = false;
    {
      const std::lock_guard queue_lock(queue_mutex_);
      queued = !queue_.empty();
    }
    if (batch_.empty() && !queued && sample_ring_.size() == 0 && event_ring_.size() == 0) break;
  }
  guarded_batch();  // an empty batch: truncates the WAL if it can
}

WriterStats SessionWriter::stats() const {
  const std::lock_guard lock(stats_mutex_);
  return stats_;
}

}  // namespace krhr::store
