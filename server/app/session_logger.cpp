#include "server/app/session_logger.hpp"

#include <cstdio>
#include <exception>

#include "control/rt/event.hpp"
#include "server/store/store_error.hpp"
#include "server/store/utc_time.hpp"

namespace krhr::app {
namespace {

static_assert(store::kStoreReserveBytes < store::kResumeMarginBytes,
              "releasing the reserve must not restart the logging of samples into it");

store::RetentionPolicy with_watermark(store::RetentionPolicy policy, const LoggerOptions& o) {
  // Deleting old sessions aims a little above the writer's resume level, so that a writer
  // stopped by the watermark starts again after the deletion.
  if (o.min_free_bytes > 0) policy.min_room_bytes = o.min_free_bytes + store::kResumeMarginBytes;
  policy.max_db_bytes = o.max_db_bytes;
  return policy;
}

}  // namespace

SessionLogger::SessionLogger(const std::filesystem::path& db_path, rt::StationChannels& channels,
                             const std::string& config_json, double sample_rate_hz,
                             LoggerOptions options)
    : path_(db_path),
      channels_(channels),
      options_(options),
      store_(db_path, store::SessionStore::Open::kQuickCheck),
      reserve_(db_path, store::kStoreReserveBytes) {
  options_.retention = with_watermark(options_.retention, options_);
  id_ = store_.begin_session(KRHR_VERSION, config_json, sample_rate_hz);
  started_unix_ns_ = store::unix_ns_of_utc_iso8601(store_.session(id_).started_at).value_or(0);
  store::WriterOptions writer;
  writer.log_hz = options_.log_hz;
  writer.min_free_bytes = options_.min_free_bytes;
  writer.max_db_bytes = options_.max_db_bytes;
  if (options_.notice) {
    writer.notice = [notice = options_.notice, id = id_](const std::string& line) {
      notice("session " + std::to_string(id) + ": " + line);
    };
  }
  writer_ = std::make_unique<store::SessionWriter>(path_, id_, channels.samples,
                                                   channels.events_for_store, writer);
  maintenance_ = std::make_unique<store::StoreMaintenance>(
      path_, options_.retention, options_.retention_period,
      [this](const store::RetentionResult& r) {
        record_action("retention",
                      "retention deleted " + std::to_string(r.deleted_sessions.size()) +
                          " old session(s); " + std::to_string(r.room_after >> 20) +
                          " MiB of room for the store",
                      store::Role::kSystem);
      });
}

SessionLogger::~SessionLogger() {
  (void)finish(store::EndReason::kStopped);
}

store::RetentionResult SessionLogger::apply_retention() {
  return store_.apply_retention(options_.retention);
}

void SessionLogger::start() {
  writer_->start();
  maintenance_->start();
}

std::string SessionLogger::end_detail() const {
  const store::WriterStats s = writer_->stats();
  char text[400];
  if (s.stops > 0) {
    std::snprintf(text, sizeof text,
                  "logging stopped %llu time(s), first at t = %.3f s: %s; %llu samples not stored",
                  static_cast<unsigned long long>(s.stops), s.stopped_at_t, s.stop_reason.c_str(),
                  static_cast<unsigned long long>(s.samples_lost));
    return text;
  }
  if (s.samples_lost > 0) {
    std::snprintf(text, sizeof text, "%llu samples not stored (full ring or failed commits)",
                  static_cast<unsigned long long>(s.samples_lost));
    return text;
  }
  return {};
}

std::string SessionLogger::finish(store::EndReason reason) noexcept {
  if (finished_) return {};
  finished_ = true;
  try {
    maintenance_->stop();
    // A store that is full gets the reserve's room for the events kept back and the close.
    if (!writer_->stats().logging) (void)reserve_.release();
    writer_->stop();
    const store::WriterStats stats = writer_->stats();
    try {
      store_.end_session(id_, reason, end_detail(), stats.samples_lost);
    } catch (const store::StoreFullError&) {
      if (!reserve_.release()) throw;
      store_.end_session(id_, reason, end_detail(), stats.samples_lost);
    }
    return {};
  } catch (const std::exception& e) {
    return std::string("session ") + std::to_string(id_) + " could not be closed (" + e.what() +
           "); the next start closes it as crashed";
  }
}

store::StoreHealth SessionLogger::health() const {
  store::StoreHealth h;
  h.session_id = id_;
  h.writer = writer_->stats();
  h.maintenance = maintenance_->stats();
  h.min_free_bytes = options_.min_free_bytes;
  return h;
}

void SessionLogger::record_action(std::string_view name, std::string_view text, store::Role role) {
  rt::Event e;
  e.t_s = channels_.state.load().t_s;
  e.kind = rt::EventKind::kOperatorAction;
  e.set_name(name);
  e.set_text(text);
  writer_->submit(e, role);
}

void SessionLogger::record_server_line(std::string_view line) {
  if (line.starts_with("operator lease")) {
    record_action("lease", line, store::Role::kOperator);
  } else if (line.starts_with("operator client") && line.find("disconnected") != line.npos) {
    record_action("lease_released", line, store::Role::kSystem);
  } else if (line.starts_with("wrong operator token")) {
    record_action("auth_failed", line, store::Role::kViewer);
  } else {
    record_action("server", line, store::Role::kSystem);
  }
}

}  // namespace krhr::app
