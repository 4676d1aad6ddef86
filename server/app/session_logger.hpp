#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "control/rt/station_channels.hpp"
#include "server/store/end_reason.hpp"
#include "server/store/session_store.hpp"
#include "server/store/session_writer.hpp"

namespace krhr::app {

// The session of one run of the station: opened (closing a crashed predecessor) before the loop
// starts, fed by the logger thread from the control thread's rings, closed with its end reason.
class SessionLogger {
 public:
  SessionLogger(const std::filesystem::path& db_path, rt::StationChannels& channels,
                const std::string& config_json, double log_hz);
  ~SessionLogger();
  SessionLogger(const SessionLogger&) = delete;
  SessionLogger& operator=(const SessionLogger&) = delete;

  void start() { writer_->start(); }
  // Drains what the control thread produced and closes the session.
  void finish(store::EndReason reason);

  [[nodiscard]] std::int64_t session_id() const noexcept { return id_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] store::SessionWriter& writer() noexcept { return *writer_; }

 private:
  std::filesystem::path path_;
  store::SessionStore store_;
  std::int64_t id_ = 0;
  std::unique_ptr<store::SessionWriter> writer_;
  bool finished_ = false;
};

}  // namespace krhr::app
