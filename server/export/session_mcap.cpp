#include "server/export/session_mcap.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <ostream>

#include "server/store/store_error.hpp"
#include "server/store/utc_time.hpp"

namespace krhr::exporting {

namespace {

constexpr std::size_t kSamplesPerQuery = 512;

std::string number_text(double v) {
  char text[32];
  const auto r = std::to_chars(text, text + sizeof text, v);
  return std::string(text, r.ptr);
}

std::string joined(const std::vector<std::string>& names) {
  if (names.empty()) return "all";
  std::string list;
  for (const std::string& n : names)
    list.append(list.empty() ? "" : ",").append(n);
  return list;
}

template <typename Record>
std::vector<Record> in_range(std::vector<Record> records, double from_t, double to_t) {
  std::erase_if(records, [&](const Record& r) { return !(r.t_s >= from_t && r.t_s <= to_t); });
  return records;
}

}  // namespace

mcap::WriterOptions default_mcap_options() {
  mcap::WriterOptions o;
  o.library = "krhr " KRHR_VERSION;
  o.chunk_bytes = 1024 * 1024;
  o.zstd_level = 1;  // measured on recorded sessions: faster than 3 and 9, and no larger (bench)
  return o;
}

SessionMcapExport::SessionMcapExport(store::SessionStore& store, McapExportRequest request,
                                     const mcap::WriterOptions& options)
    : request_(std::move(request)), channels_(request_.fields), writer_(options) {
  const store::SessionDetails session = store.session(request_.session_id);
  const auto start = store::unix_ns_of_utc_iso8601(session.started_at);
  if (!start) {
    throw store::StoreError("session " + std::to_string(session.id) + " has a start time '" +
                            session.started_at + "' that is not ISO-8601 UTC");
  }
  start_ns_ = *start;
  // A running session: up to its last sample now, so that samples and events agree.
  if (!session.end_reason) request_.to_t = std::min(request_.to_t, session.duration_s);
  // The first page also checks the range (BadRequestError) before anything is written.
  (void)store.read_samples(request_.session_id, request_.from_t, request_.to_t, cursor_,
                           kSamplesPerQuery, page_);
  samples_done_ = page_.size() < kSamplesPerQuery;
  events_ = in_range(store.events(request_.session_id), request_.from_t, request_.to_t);
  params_ = in_range(store.param_changes(request_.session_id), request_.from_t, request_.to_t);
  write_start(session);
}

SessionMcapExport::~SessionMcapExport() = default;

const mcap::Statistics& SessionMcapExport::statistics() const noexcept {
  return writer_.statistics();
}

void SessionMcapExport::write_start(const store::SessionDetails& s) {
  std::vector<std::pair<std::string_view, std::uint16_t>> schemas;  // by name: once each
  for (const PublishedChannel& c : channels_.channels()) {
    const auto known = std::find_if(schemas.begin(), schemas.end(),
                                    [&](const auto& e) { return e.first == c.def->schema_name; });
    std::uint16_t schema_id = 0;
    if (known != schemas.end()) {
      schema_id = known->second;
    } else {
      schema_id = writer_.add_schema(c.def->schema_name, kSchemaEncoding, c.schema);
      schemas.emplace_back(c.def->schema_name, schema_id);
    }
    channel_ids_.push_back(writer_.add_channel(schema_id, c.def->topic, kMessageEncoding));
  }
  writer_.add_metadata(
      "session",
      {{"id", std::to_string(s.id)},
       {"started_at", s.started_at},
       {"ended_at", s.ended_at.value_or("")},
       {"end_reason", s.end_reason ? std::string(store::to_string(*s.end_reason)) : "running"},
       {"duration_s", number_text(s.duration_s)},
       {"software_version", s.software_version},
       {"host", s.host},
       {"sample_rate_hz", number_text(s.sample_rate_hz)},
       {"log_hz", s.log_hz ? number_text(*s.log_hz) : ""},
       {"sample_count", std::to_string(s.sample_count)},
       {"event_count", std::to_string(s.event_count)},
       {"fault_count", std::to_string(s.fault_count)},
       {"export_from_s", number_text(request_.from_t)},
       {"export_to_s", number_text(request_.to_t)},
       {"export_fields", joined(request_.fields)},
       {"time", "log and publish times: ns since the Unix epoch = started_at + t"}});
  writer_.add_metadata("robot_configuration", {{"json", s.config_json}});
  writer_.add_metadata("notes", {{"text", s.notes}});
}

void SessionMcapExport::write_sample(const rt::Sample& s) {
  const std::uint64_t time_ns = session_time_ns(start_ns_, s.t_s);
  const auto sequence = static_cast<std::uint32_t>(s.seq);
  channels_.sample_messages(s, time_ns, [&](std::size_t c, std::string_view json) {
    writer_.add_message(channel_ids_[c], sequence, time_ns, time_ns, json);
  });
  ++samples_;
}

void SessionMcapExport::write_records_until(double t) {
  // Events and parameter changes interleaved by time; at equal times the event first.
  while (true) {
    const bool event_due = next_event_ < events_.size() && events_[next_event_].t_s <= t;
    const bool param_due = next_param_ < params_.size() && params_[next_param_].t_s <= t;
    if (!event_due && !param_due) return;
    if (event_due && (!param_due || events_[next_event_].t_s <= params_[next_param_].t_s)) {
      const store::EventRecord& e = events_[next_event_++];
      const std::uint64_t time_ns = session_time_ns(start_ns_, e.t_s);
      channels_.event_messages(e, time_ns, [&](std::size_t c, std::string_view json) {
        writer_.add_message(channel_ids_[c], static_cast<std::uint32_t>(e.id), time_ns, time_ns,
                            json);
      });
    } else {
      const store::ParamChangeRecord& p = params_[next_param_++];
      const std::uint64_t time_ns = session_time_ns(start_ns_, p.t_s);
      channels_.param_messages(p, [&](std::size_t c, std::string_view json) {
        writer_.add_message(channel_ids_[c], static_cast<std::uint32_t>(p.id), time_ns, time_ns,
                            json);
      });
    }
  }
}

bool SessionMcapExport::next(store::SessionStore& store, std::string& out, std::size_t max_bytes) {
  const std::size_t start = out.size();
  const auto flush = [&] {
    const std::string piece = writer_.take_output();
    out.append(piece);
  };
  flush();
  while (!writer_.finished() && out.size() - start < max_bytes) {
    if (page_.empty() && !samples_done_) {
      samples_done_ = store.read_samples(request_.session_id, request_.from_t, request_.to_t,
                                         cursor_, kSamplesPerQuery, page_) < kSamplesPerQuery;
    }
    if (page_.empty()) {
      write_records_until(std::numeric_limits<double>::infinity());
      writer_.finish();
    } else {
      for (const rt::Sample& s : page_) {
        write_records_until(s.t_s);
        write_sample(s);
      }
      page_.clear();
    }
    flush();
  }
  return !writer_.finished() || writer_.pending_bytes() > 0;
}

void write_session_mcap(store::SessionStore& store, const McapExportRequest& request,
                        std::ostream& out) {
  SessionMcapExport exporter(store, request);
  std::string piece;
  bool more = true;
  while (more) {
    piece.clear();
    more = exporter.next(store, piece, 1024 * 1024);
    out.write(piece.data(), static_cast<std::streamsize>(piece.size()));
    if (!out) {
      throw store::StoreError("MCAP export of session " + std::to_string(request.session_id) +
                              ": write failed");
    }
  }
}

}  // namespace krhr::exporting
