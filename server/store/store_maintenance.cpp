#include "server/store/store_maintenance.hpp"

#include <exception>
#include <utility>

#include "server/store/session_store.hpp"

namespace krhr::store {

StoreMaintenance::StoreMaintenance(std::filesystem::path file, RetentionPolicy policy,
                                   std::chrono::milliseconds period, DeletedFn on_deleted)
    : file_(std::move(file)),
      policy_(policy),
      period_(period),
      on_deleted_(std::move(on_deleted)) {}

StoreMaintenance::~StoreMaintenance() {
  stop();
}

void StoreMaintenance::start() {
  if (thread_.joinable()) return;
  {
    const std::lock_guard lock(wake_mutex_);
    stopping_ = false;
  }
  thread_ = std::thread([this] { run(); });
}

void StoreMaintenance::stop() {
  {
    const std::lock_guard lock(wake_mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

RetentionResult StoreMaintenance::run_once() {
  RetentionResult result;
  try {
    // A connection per run: nothing stays open (or locked) between runs.
    SessionStore store(file_);
    result = store.apply_retention(policy_);
    const std::lock_guard lock(stats_mutex_);
    ++stats_.runs;
    stats_.sessions_deleted += result.deleted_sessions.size();
    stats_.used_bytes = result.bytes_after;
    stats_.room_bytes = result.room_after;
    stats_.last_error.clear();
  } catch (const std::exception& e) {
    const std::lock_guard lock(stats_mutex_);
    ++stats_.runs;
    stats_.last_error = e.what();
  }
  if (!result.deleted_sessions.empty() && on_deleted_) on_deleted_(result);
  return result;
}

void StoreMaintenance::run() {
  std::unique_lock lock(wake_mutex_);
  while (!wake_.wait_for(lock, period_, [this] { return stopping_; })) {
    lock.unlock();
    (void)run_once();
    lock.lock();
  }
}

MaintenanceStats StoreMaintenance::stats() const {
  const std::lock_guard lock(stats_mutex_);
  return stats_;
}

}  // namespace krhr::store
