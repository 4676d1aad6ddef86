#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "control/rt/station_channels.hpp"
#include "server/store/end_reason.hpp"
#include "server/store/retention_policy.hpp"
#include "server/store/role.hpp"
#include "server/store/session_store.hpp"
#include "server/store/session_writer.hpp"

namespace krhr::app {

// The session of one run of the station: opened (closing a crashed predecessor) before the loop
// starts, fed by the logger thread from the control thread's rings, closed with its end reason.
class SessionLogger {
 public:
  // `sample_rate_hz`: the control rate (every cycle is a sample); `log_hz`: samples per second
  // to disk (0 = every cycle).
  SessionLogger(const std::filesystem::path& db_path, rt::StationChannels& channels,
                const std::string& config_json, double sample_rate_hz, double log_hz);
  ~SessionLogger();
  SessionLogger(const SessionLogger&) = delete;
  SessionLogger& operator=(const SessionLogger&) = delete;

  // Deletes the oldest ended sessions beyond the policy; never the running one. Call before
  // start() (it runs on the caller's thread and connection).
  store::RetentionResult apply_retention(const store::RetentionPolicy& policy);

  void start() { writer_->start(); }
  // Drains what the control thread produced and closes the session.
  void finish(store::EndReason reason);

  // An operator action or lease change seen outside the control thread, as an
  // `operator_action` event of the session at the current session time. Thread-safe (the
  // writer's submission queue, never the control thread's rings).
  void record_action(std::string_view name, std::string_view text, store::Role role);
  // A line of the server's log (ServerConfig::log): lease given or taken (name `lease`, role
  // operator: a client with the token took it), the operator disconnecting (`lease_released`,
  // role system: the server released it), a wrong operator token (`auth_failed`, role viewer:
  // the text names the client's address and how it came, never the token), anything else
  // (`server`, role system).
  void record_server_line(std::string_view line);

  [[nodiscard]] std::int64_t session_id() const noexcept { return id_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] store::SessionWriter& writer() noexcept { return *writer_; }

 private:
  std::filesystem::path path_;
  rt::StationChannels& channels_;
  store::SessionStore store_;
  std::int64_t id_ = 0;
  std::unique_ptr<store::SessionWriter> writer_;
  bool finished_ = false;
};

}  // namespace krhr::app
