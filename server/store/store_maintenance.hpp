#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "server/store/retention_policy.hpp"

namespace krhr::store {

struct MaintenanceStats {
  std::uint64_t runs = 0;
  std::uint64_t sessions_deleted = 0;
  std::uint64_t used_bytes = 0;  // database pages in use after the last run
  std::uint64_t room_bytes = 0;  // what the store could grow into after the last run
  std::string last_error;        // of the last failed run; empty if none
};

// Retention and the free-space watermark, every `period` while the station runs (and not only
// at start: a station that runs for days would fill its disk), on a thread and connection of
// their own. Only ended sessions are ever deleted (never the running one), oldest first, each
// in short transactions (retention_policy.hpp, SessionStore::apply_retention()).
class StoreMaintenance {
 public:
  using DeletedFn = std::function<void(const RetentionResult&)>;
  StoreMaintenance(std::filesystem::path file, RetentionPolicy policy,
                   std::chrono::milliseconds period, DeletedFn on_deleted = {});
  ~StoreMaintenance();  // stop()
  StoreMaintenance(const StoreMaintenance&) = delete;
  StoreMaintenance& operator=(const StoreMaintenance&) = delete;

  void start();
  void stop();
  // One run on the calling thread (what the thread does every period).
  RetentionResult run_once();
  [[nodiscard]] MaintenanceStats stats() const;

 private:
  void run();

  const std::filesystem::path file_;
  const RetentionPolicy policy_;
  const std::chrono::milliseconds period_;
  const DeletedFn on_deleted_;
  mutable std::mutex stats_mutex_;
  MaintenanceStats stats_;
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace krhr::store
