#pragma once

#include <optional>
#include <string>

#include "control/rt/state_snapshot.hpp"
#include "server/api/api_backend.hpp"
#include "server/store/store_health.hpp"

namespace krhr::server {

// GET /metrics: Prometheus text exposition format 0.0.4.
// `store`: the session store's health, when the station records one.
[[nodiscard]] std::string prometheus_text(const rt::StateSnapshot& state,
                                          const ServerCounters& counters,
                                          const std::optional<store::StoreHealth>& store = {});

}  // namespace krhr::server
