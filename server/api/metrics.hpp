#pragma once

#include <string>

#include "control/rt/state_snapshot.hpp"
#include "server/api/api_backend.hpp"

namespace krhr::server {

// GET /metrics: Prometheus text exposition format 0.0.4.
[[nodiscard]] std::string prometheus_text(const rt::StateSnapshot& state,
                                          const ServerCounters& counters);

}  // namespace krhr::server
