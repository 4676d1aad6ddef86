#include "server/api/store_status.hpp"

namespace krhr::server {

nlohmann::json store_health_json(const store::StoreHealth& h) {
  const store::WriterStats& w = h.writer;
  const auto text_or_null = [](const std::string& s) {
    return s.empty() ? nlohmann::json(nullptr) : nlohmann::json(s);
  };
  return {{"session", h.session_id},
          {"logging", w.logging},
          {"stop_reason", text_or_null(w.stop_reason)},
          {"stopped_at", w.stops > 0 ? nlohmann::json(w.stopped_at_t) : nlohmann::json(nullptr)},
          {"rows_written", w.rows_written()},
          {"rows_lost", w.rows_lost()},
          {"samples_written", w.samples_written},
          {"samples_lost", w.samples_lost},
          {"events_lost", w.events_lost},
          {"failed_batches", w.failed_batches},
          {"last_error", text_or_null(w.last_error)},
          {"room_bytes", w.room_bytes},
          {"min_free_bytes", h.min_free_bytes},
          {"retention",
           {{"runs", h.maintenance.runs},
            {"sessions_deleted", h.maintenance.sessions_deleted},
            {"last_error", text_or_null(h.maintenance.last_error)}}}};
}

}  // namespace krhr::server
