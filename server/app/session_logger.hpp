#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "control/rt/station_channels.hpp"
#include "server/store/end_reason.hpp"
#include "server/store/retention_policy.hpp"
#include "server/store/role.hpp"
#include "server/store/session_store.hpp"
#include "server/store/session_writer.hpp"
#include "server/store/store_health.hpp"
#include "server/store/store_maintenance.hpp"
#include "server/store/store_reserve.hpp"

namespace krhr::app {

struct LoggerOptions {
  double log_hz = 250;  // samples per second to disk (0 = every cycle)
  // Retention (age, size) at start and every `retention_period`; its watermark is set from
  // min_free_bytes.
  store::RetentionPolicy retention;
  std::chrono::milliseconds retention_period{60'000};
  std::uint64_t min_free_bytes = 64ULL << 20;  // below: old sessions go, then logging stops
  std::uint64_t max_db_bytes = 0;              // the database's size cap (0 = none)
  // Where logging stopped/resumed is told, one line each (the station: standard error).
  std::function<void(const std::string&)> notice = {};
};

// The session of one run of the station: opened (the file checked first; a crashed
// predecessor closed) before the loop starts, fed by the logger thread from the control
// thread's rings, kept within its retention and free-space limits while it runs, closed with
// its end reason (and what went wrong with the logging, if anything). The caller holds the
// store's StoreLock for the logger's whole life.
class SessionLogger {
 public:
  // `sample_rate_hz`: the control rate (every cycle is a sample).
  SessionLogger(const std::filesystem::path& db_path, rt::StationChannels& channels,
                const std::string& config_json, double sample_rate_hz, LoggerOptions options);
  ~SessionLogger();
  SessionLogger(const SessionLogger&) = delete;
  SessionLogger& operator=(const SessionLogger&) = delete;

  // Retention and the watermark once, on the caller's thread, before start(); never touches
  // the running session.
  store::RetentionResult apply_retention();

  // The writer thread and the periodic retention.
  void start();
  // Drains what the control thread produced and closes the session. Never throws: a session
  // that cannot be closed (the disk is still full) is reported in the result ("" when closed)
  // and will be closed as crashed at the next start.
  std::string finish(store::EndReason reason) noexcept;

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
  // When the session started (its `started_at`), in ns since the Unix epoch: the clock of the
  // session's MCAP export and of the live Foxglove stream.
  [[nodiscard]] std::int64_t started_unix_ns() const noexcept { return started_unix_ns_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] store::SessionWriter& writer() noexcept { return *writer_; }
  [[nodiscard]] store::StoreHealth health() const;

 private:
  [[nodiscard]] std::string end_detail() const;

  std::filesystem::path path_;
  rt::StationChannels& channels_;
  LoggerOptions options_;
  store::SessionStore store_;
  store::StoreReserve reserve_;  // room to close the session in when the disk is full
  std::int64_t id_ = 0;
  std::int64_t started_unix_ns_ = 0;
  std::unique_ptr<store::SessionWriter> writer_;
  std::unique_ptr<store::StoreMaintenance> maintenance_;
  bool finished_ = false;
};

}  // namespace krhr::app
