#include "server/app/session_logger.hpp"

#include "control/rt/event.hpp"

namespace krhr::app {

SessionLogger::SessionLogger(const std::filesystem::path& db_path, rt::StationChannels& channels,
                             const std::string& config_json, double sample_rate_hz, double log_hz)
    : path_(db_path), channels_(channels), store_(db_path) {
  id_ = store_.begin_session(KRHR_VERSION, config_json, sample_rate_hz);
  store::WriterOptions options;
  options.log_hz = log_hz;
  writer_ = std::make_unique<store::SessionWriter>(path_, id_, channels.samples,
                                                   channels.events_for_store, options);
}

SessionLogger::~SessionLogger() {
  if (!finished_) finish(store::EndReason::kStopped);
}

store::RetentionResult SessionLogger::apply_retention(const store::RetentionPolicy& policy) {
  return store_.apply_retention(policy);
}

void SessionLogger::finish(store::EndReason reason) {
  if (finished_) return;
  finished_ = true;
  writer_->stop();
  store_.end_session(id_, reason);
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
