#include "server/net/foxglove_hub.hpp"

#include <nlohmann/json.hpp>

#include "server/export/channels.hpp"
#include "server/net/foxglove_session.hpp"

namespace krhr::server {

namespace {

using nlohmann::ordered_json;

std::string encode_server_info(std::int64_t start_ns) {
  const ordered_json info = {
      {"op", "serverInfo"},
      {"name", "krhr " KRHR_VERSION},
      {"capabilities", ordered_json::array()},  // it streams; nothing to publish, set or call
      {"metadata",
       {{"role", "viewer"},
        {"clock", "timestamps: ns since the Unix epoch = session start + session time t"},
        {"session_start_ns", std::to_string(start_ns)}}},
      {"sessionId", std::to_string(start_ns)}};
  return info.dump();
}

std::string encode_advertisement(const exporting::ChannelSet& set) {
  ordered_json channels = ordered_json::array();
  std::uint32_t id = 1;
  for (const exporting::PublishedChannel& c : set.channels()) {
    channels.push_back({{"id", id++},
                        {"topic", c.def->topic},
                        {"encoding", exporting::kMessageEncoding},
                        {"schemaName", c.def->schema_name},
                        {"schema", c.schema},
                        {"schemaEncoding", exporting::kSchemaEncoding}});
  }
  return ordered_json{{"op", "advertise"}, {"channels", std::move(channels)}}.dump();
}

}  // namespace

FoxgloveHub::FoxgloveHub(std::int64_t session_start_unix_ns)
    : start_ns_(session_start_unix_ns),
      server_info_(encode_server_info(session_start_unix_ns)),
      advertisement_(encode_advertisement(channels_)) {}

void FoxgloveHub::add(const std::shared_ptr<FoxgloveSession>& session) {
  const std::lock_guard lock(mutex_);
  sessions_[session.get()] = session;
}

void FoxgloveHub::remove(const FoxgloveSession& session) {
  const std::lock_guard lock(mutex_);
  if (sessions_.erase(&session) == 0) return;
  closed_messages_sent_ += session.messages_sent();
  closed_frames_dropped_ += session.frames_dropped();
}

std::vector<std::shared_ptr<FoxgloveSession>> FoxgloveHub::subscribers() const {
  std::vector<std::shared_ptr<FoxgloveSession>> out;
  const std::lock_guard lock(mutex_);
  for (const auto& [key, weak] : sessions_) {
    if (auto s = weak.lock(); s && s->subscribed()) out.push_back(std::move(s));
  }
  return out;
}

std::shared_ptr<FoxgloveBatch> FoxgloveHub::batch(std::uint64_t time_ns) {
  auto b = std::make_shared<FoxgloveBatch>();
  b->time_ns = time_ns;
  return b;
}

void FoxgloveHub::publish_state(const rt::StateSnapshot& state) {
  // A tick that finds the same cycle as the previous one (the loop stalled) publishes nothing:
  // a message is a sample, never a repeated one.
  if (published_any_ && state.seq == last_seq_) return;
  const auto clients = subscribers();
  if (clients.empty()) return;  // nothing encoded for nobody
  published_any_ = true;
  last_seq_ = state.seq;
  const std::uint64_t time_ns = exporting::session_time_ns(start_ns_, state.t_s);
  auto frame = batch(time_ns);
  channels_.sample_messages(
      rt::sample_of(state), time_ns, [&](std::size_t c, std::string_view json) {
        frame->messages.push_back({static_cast<std::uint32_t>(c + 1), std::string(json)});
      });
  const std::shared_ptr<const FoxgloveBatch> shared = std::move(frame);
  for (const auto& s : clients)
    s->send_frame(shared);
}

void FoxgloveHub::publish_event(const rt::Event& event) {
  const auto clients = subscribers();
  if (clients.empty()) return;
  const std::uint64_t time_ns = exporting::session_time_ns(start_ns_, event.t_s);
  auto messages = batch(time_ns);
  const auto add = [&](std::size_t c, std::string_view json) {
    messages->messages.push_back({static_cast<std::uint32_t>(c + 1), std::string(json)});
  };
  channels_.event_messages(exporting::event_record(event), time_ns, add);
  if (event.kind == rt::EventKind::kParamChange)
    channels_.param_messages(exporting::param_change_record(event), add);
  const std::shared_ptr<const FoxgloveBatch> shared = std::move(messages);
  for (const auto& s : clients)
    s->send_batch(shared);
}

void FoxgloveHub::close_all() {
  std::vector<std::shared_ptr<FoxgloveSession>> all;
  {
    const std::lock_guard lock(mutex_);
    for (const auto& [key, weak] : sessions_) {
      if (auto s = weak.lock()) all.push_back(std::move(s));
    }
  }
  for (const auto& s : all)
    s->close(websocket::close_code::going_away, "server stopping");
}

std::size_t FoxgloveHub::clients() const {
  const std::lock_guard lock(mutex_);
  return sessions_.size();
}

template <typename Count>
std::uint64_t FoxgloveHub::total(std::uint64_t closed, Count count) const {
  std::uint64_t n = closed;
  for (const auto& [key, weak] : sessions_) {
    if (const auto s = weak.lock()) n += (s.get()->*count)();
  }
  return n;
}

std::uint64_t FoxgloveHub::messages_sent() const {
  const std::lock_guard lock(mutex_);
  return total(closed_messages_sent_, &FoxgloveSession::messages_sent);
}

std::uint64_t FoxgloveHub::frames_dropped() const {
  const std::lock_guard lock(mutex_);
  return total(closed_frames_dropped_, &FoxgloveSession::frames_dropped);
}

}  // namespace krhr::server
