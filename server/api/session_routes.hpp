#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "server/api/router.hpp"

namespace krhr::store {
class SessionStore;
}

namespace krhr::server {

struct SessionApiOptions {
  std::filesystem::path db_path;  // the session store (opened, and migrated if needed)
  std::string operator_token;     // `Authorization: Bearer` of the writes
  // The session this process records: DELETE refuses it (409), the list marks it running.
  std::optional<std::int64_t> running_session;
  // Gripper openings a waypoint may ask for (geometry grip_min..grip_max).
  double grip_min_m = -std::numeric_limits<double>::infinity();
  double grip_max_m = std::numeric_limits<double>::infinity();
  // A change made through the API (notes, a deleted session, a program saved or deleted), for
  // the session log: called on the API's worker thread.
  std::function<void(std::string_view name, std::string_view text)> on_operator_action;
  std::size_t max_queued = 64;               // requests waiting for the store; more get 503
  std::size_t csv_piece_bytes = 256 * 1024;  // one piece of a streamed CSV export
  // The socket send buffer a heavy response streams through (StreamedResponse; at most its
  // body's size), counted twice in the budget: the kernel holds up to that much.
  std::size_t stream_send_buffer_bytes = 256 * 1024;
  // Heavy reads (samples, events, CSV and MCAP exports; ResponseBudget): at most this many at
  // once, queued, being built or waiting for a client to read them, holding at most this much.
  std::size_t max_heavy_requests = 8;
  std::size_t max_heavy_bytes = 32 << 20;
  // One samples response holds at most this many numbers (t and every column, per row).
  std::size_t max_sample_values = 400'000;
  std::size_t max_events_per_page = 5000;  // also the default `limit`
};

// The REST endpoints of the session store (issue 7) and of the programs (issue 6):
//
//   GET    /api/sessions?page=&per_page=            newest first
//   GET    /api/sessions/{id}
//   GET    /api/sessions/{id}/bodies?t=                                links of a recorded instant
//   GET    /api/sessions/{id}/events?limit=&after=                     paged, time order
//   GET    /api/sessions/{id}/samples?from=&to=&fields=&max_points=   min/max decimated
//   GET    /api/sessions/{id}/export.csv?from=&to=&fields=            streamed (chunked)
//   GET    /api/sessions/{id}/export.mcap?from=&to=&fields=           streamed (mcap_export_route)
//   PATCH  /api/sessions/{id}        {"notes": text}                   operator
//   DELETE /api/sessions/{id}                                          operator; 409 if running
//   GET    /api/programs, GET /api/programs/{id}
//   POST   /api/programs, PUT /api/programs/{id}, DELETE /api/programs/{id}   operator
//
// The store is a connection of its own (WAL lets it read while the session writer writes),
// used by one worker thread only: requests are checked on the io thread, queued (bounded),
// answered from the worker, so no query ever blocks an io thread or the telemetry. A CSV
// export is a series of short queries, one per piece, interleaved with other requests. The
// heavy reads share a ResponseBudget, so clients that never read cost bounded memory.
//
// Errors are {"error": code, "field": field, "message": text}: 400 invalid (the field named, and
// what is allowed), 401/403 without or with a wrong bearer token, 404 not_found, 409 conflict,
// 503 busy when the queue is full, 500 store.
class SessionApi {
 public:
  explicit SessionApi(SessionApiOptions options);
  // Stops the worker; requests still queued are dropped (their connections close).
  ~SessionApi();
  SessionApi(const SessionApi&) = delete;
  SessionApi& operator=(const SessionApi&) = delete;

  // Adds the routes above. The handlers share ownership of the API's state, so they stay safe
  // to call after the SessionApi is gone (they answer 503).
  void add_routes(Router& router);

  // Runs `job` on the API's worker, with its store connection, after what is queued before it.
  // False when the queue is full or the API stopped. For the routes of other modules.
  using StoreJob = std::function<void(store::SessionStore&)>;
  [[nodiscard]] std::function<bool(StoreJob)> store_runner() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace krhr::server
