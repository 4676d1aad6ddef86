#pragma once

#include <nlohmann/json.hpp>

#include "server/store/store_health.hpp"

namespace krhr::server {

// `store` of GET /api/status: {session, logging, stop_reason, stopped_at, rows_written,
// rows_lost, samples_written, samples_lost, events_lost, failed_batches, last_error,
// room_bytes, min_free_bytes, retention: {runs, sessions_deleted, last_error}}.
[[nodiscard]] nlohmann::json store_health_json(const store::StoreHealth& health);

}  // namespace krhr::server
