#pragma once

#include <cstdint>

#include "server/store/session_writer.hpp"
#include "server/store/store_maintenance.hpp"

namespace krhr::store {

// The session store as the station reports it (/api/status `store`, /metrics, the UI banner):
// the writer's figures, logging stopped or not (and why), the room left, retention.
struct StoreHealth {
  std::int64_t session_id = 0;
  WriterStats writer;
  MaintenanceStats maintenance;
  std::uint64_t min_free_bytes = 0;  // the watermark
};

}  // namespace krhr::store
