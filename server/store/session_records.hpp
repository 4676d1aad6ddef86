#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "server/store/end_reason.hpp"

namespace krhr::store {

// One line of the session list.
struct SessionSummary {
  std::int64_t id = 0;
  std::string started_at;               // ISO-8601 UTC
  std::optional<std::string> ended_at;  // empty while running
  std::optional<EndReason> end_reason;  // empty while running
  double duration_s = 0;                // ended: end - start; running: time of the last sample
  std::int64_t sample_count = 0;        // rows on disk (after decimation to log_hz)
  std::int64_t fault_count = 0;
};

struct SessionDetails : SessionSummary {
  std::string software_version;
  std::string config_json;
  std::string notes;
  double sample_rate_hz = 0;
  std::optional<double> log_hz;  // set by the writer; 0 = every cycle
  std::string host;
  std::int64_t event_count = 0;
  std::int64_t black_box_count = 0;
  std::int64_t samples_lost = 0;  // never stored (full disk, full ring, failed commits)
  std::string end_detail;         // e.g. why logging stopped before the end; "" if nothing
};

// One page of list_sessions(), newest first.
struct SessionPage {
  std::vector<SessionSummary> sessions;
  std::int64_t total = 0;  // sessions in the database
  int page = 1;
  int per_page = 0;
};

struct EventRecord {
  std::int64_t id = 0;
  double t_s = 0;
  std::string kind;  // rt::to_string(EventKind)
  std::int64_t code = 0;
  std::int64_t detail = 0;
  std::string name;
  std::string text;
  std::string role;  // operator, viewer, system
  std::optional<double> old_value;
  std::optional<double> new_value;
};

// One page of events_page(): in time order; `next` is the `after` of the following page
// (empty on the last one).
struct EventPage {
  std::vector<EventRecord> events;
  std::optional<std::int64_t> next;
};

struct ParamChangeRecord {
  std::int64_t id = 0;
  double t_s = 0;
  std::string name;
  std::optional<double> old_value;
  std::optional<double> new_value;
  std::string unit;
  std::string role;
};

struct BlackBoxRecord {
  std::int64_t id = 0;
  std::int64_t session_id = 0;
  double t_fault_s = 0;
  std::int64_t fault_code = 0;
  std::string fault_text;
  std::int64_t sample_count = 0;
};

}  // namespace krhr::store
