#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "control/rt/event.hpp"
#include "control/rt/state_snapshot.hpp"
#include "server/export/channels.hpp"

namespace krhr::server {

class FoxgloveSession;

// Messages of one instant for Foxglove clients: encoded once, shared by every client (each adds
// only its own 13-byte Message Data header). Channel ids are 1 + the index in the hub's
// ChannelSet.
struct FoxgloveMessage {
  std::uint32_t channel_id = 0;
  std::string payload;  // JSON
};
struct FoxgloveBatch {
  std::uint64_t time_ns = 0;  // the session clock (exporting::session_time_ns)
  std::vector<FoxgloveMessage> messages;
};

// The live Foxglove WebSocket stream (/foxglove, foxglove.websocket.v1) of the station: the
// channels of the MCAP export (exporting::ChannelSet, every field), advertised to every client;
// the telemetry tick's state as one batch per tick to every client with a subscription
// (latest-only, flow-controlled), every event as a batch of its own (queued).
//
// publish_*() run on one strand (the server's hub); the registry is thread-safe.
class FoxgloveHub {
 public:
  // `session_start_unix_ns`: the start of the recorded session, so that live timestamps equal
  // the export's.
  explicit FoxgloveHub(std::int64_t session_start_unix_ns);

  // The Server Info and Advertise messages every client gets first.
  [[nodiscard]] const std::string& server_info() const noexcept { return server_info_; }
  [[nodiscard]] const std::string& advertisement() const noexcept { return advertisement_; }
  [[nodiscard]] bool has_channel(std::uint64_t id) const noexcept {
    return id >= 1 && id <= channels_.channels().size();
  }

  void add(const std::shared_ptr<FoxgloveSession>& session);
  void remove(const FoxgloveSession& session);

  void publish_state(const rt::StateSnapshot& state);
  void publish_event(const rt::Event& event);
  // Closes every connection (the server is stopping).
  void close_all();

  [[nodiscard]] std::size_t clients() const;
  [[nodiscard]] std::uint64_t messages_sent() const;
  [[nodiscard]] std::uint64_t frames_dropped() const;

 private:
  [[nodiscard]] std::vector<std::shared_ptr<FoxgloveSession>> subscribers() const;
  [[nodiscard]] std::shared_ptr<FoxgloveBatch> batch(std::uint64_t time_ns);
  // `closed` plus `count` of every open session (mutex_ held).
  template <typename Count>
  [[nodiscard]] std::uint64_t total(std::uint64_t closed, Count count) const;

  const std::int64_t start_ns_;
  exporting::ChannelSet channels_;
  bool published_any_ = false;
  std::uint64_t last_seq_ = 0;  // the control cycle of the latest state published
  std::string server_info_;
  std::string advertisement_;

  mutable std::mutex mutex_;  // the registry and the totals of closed sessions
  std::map<const FoxgloveSession*, std::weak_ptr<FoxgloveSession>> sessions_;
  std::uint64_t closed_messages_sent_ = 0;
  std::uint64_t closed_frames_dropped_ = 0;
};

}  // namespace krhr::server
