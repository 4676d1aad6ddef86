#include "server/app/session_logger.hpp"

namespace krhr::app {

SessionLogger::SessionLogger(const std::filesystem::path& db_path, rt::StationChannels& channels,
                             const std::string& config_json, double log_hz)
    : path_(db_path), store_(db_path) {
  id_ = store_.begin_session(KRHR_VERSION, config_json, log_hz);
  store::WriterOptions options;
  options.log_hz = log_hz;
  writer_ = std::make_unique<store::SessionWriter>(path_, id_, channels.samples,
                                                   channels.events_for_store, options);
}

SessionLogger::~SessionLogger() {
  if (!finished_) finish(store::EndReason::kStopped);
}

void SessionLogger::finish(store::EndReason reason) {
  if (finished_) return;
  finished_ = true;
  writer_->stop();
  store_.end_session(id_, reason);
}

}  // namespace krhr::app
