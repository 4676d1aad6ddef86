#include "server/net/foxglove_session.hpp"

#include <boost/asio/post.hpp>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "server/api/command_parser.hpp"
#include "server/api/json_depth.hpp"

namespace krhr::server {

namespace {

namespace net = boost::asio;
using nlohmann::json;

constexpr std::uint8_t kMessageDataOpcode = 0x01;
enum StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

// A whole number 0..2^32-1 in a JSON value, or nothing.
std::optional<std::uint32_t> uint32_of(const json& v) {
  if (v.is_number_unsigned() && v.get<std::uint64_t>() <= std::numeric_limits<std::uint32_t>::max())
    return static_cast<std::uint32_t>(v.get<std::uint64_t>());
  if (v.is_number_integer() && v.get<std::int64_t>() >= 0 &&
      v.get<std::int64_t>() <= std::numeric_limits<std::uint32_t>::max())
    return static_cast<std::uint32_t>(v.get<std::int64_t>());
  return std::nullopt;
}

}  // namespace

bool FoxgloveSession::offers_subprotocol(std::string_view header) noexcept {
  while (!header.empty()) {
    const std::size_t comma = header.find(',');
    if (trim(header.substr(0, comma)) == kSubprotocol) return true;
    if (comma == std::string_view::npos) break;
    header.remove_prefix(comma + 1);
  }
  return false;
}

FoxgloveSession::FoxgloveSession(WsStream&& stream, FoxgloveHub& hub, std::string remote)
    : ws_(std::move(stream)), hub_(hub), remote_(std::move(remote)) {}

void FoxgloveSession::run(HttpRequest req) {
  ws_.tcp().expires_never();
  auto self = shared_from_this();
  auto request = std::make_shared<HttpRequest>(std::move(req));
  ws_.visit([&](auto& ws) {
    ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(beast::http::field::server, "krhr/" KRHR_VERSION);
      res.set(beast::http::field::sec_websocket_protocol, std::string(kSubprotocol));
    }));
    ws.read_message_max(kMaxMessageBytes);
    ws.auto_fragment(false);
    ws.control_callback([this](websocket::frame_type kind, beast::string_view payload) {
      if (kind != websocket::frame_type::pong) return;
      if (flow_.on_pong(std::string_view(payload.data(), payload.size())) && frame_slot_) {
        net::post(ws_.get_executor(), [self = shared_from_this()] { self->do_write(); });
      }
    });
    ws.async_accept(*request, [self, request](beast::error_code ec) { self->on_accept(ec); });
  });
}

void FoxgloveSession::on_accept(beast::error_code ec) {
  if (ec) return fail(ec);
  open_ = true;
  hub_.add(shared_from_this());
  texts_.push_back(std::make_shared<const std::string>(hub_.server_info()));
  texts_.push_back(std::make_shared<const std::string>(hub_.advertisement()));
  do_write();
  do_read();
}

void FoxgloveSession::do_read() {
  ws_.visit([&](auto& ws) {
    ws.async_read(read_buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      self->on_read(ec, n);
    });
  });
}

void FoxgloveSession::on_read(beast::error_code ec, std::size_t) {
  if (ec) return fail(ec);
  if (ws_.visit([](auto& ws) { return ws.got_binary(); })) {
    malformed("binary messages (client publishing) are not supported: this server only streams");
  } else {
    const auto data = read_buffer_.cdata();
    handle_text(std::string_view(static_cast<const char*>(data.data()), data.size()));
  }
  read_buffer_.clear();
  if (!closing_) do_read();
}

void FoxgloveSession::handle_text(std::string_view text) {
  if (json_nesting_depth(text, kMaxJsonDepth + 1) > kMaxJsonDepth) {
    return malformed("message nested too deeply");
  }
  const json message = json::parse(text, nullptr, false);
  if (message.is_discarded() || !message.is_object() || !message.contains("op") ||
      !message["op"].is_string()) {
    return malformed("not a JSON object with an \"op\"");
  }
  const std::string op = message["op"].get<std::string>();
  if (op == "subscribe") return subscribe(message);
  if (op == "unsubscribe") return unsubscribe(message);
  status(kWarning,
         "op \"" + op + "\" is not supported: this server streams only (subscribe, unsubscribe)");
}

void FoxgloveSession::subscribe(const json& message) {
  const auto list = message.find("subscriptions");
  if (list == message.end() || !list->is_array()) {
    return malformed("subscribe needs \"subscriptions\": [{\"id\", \"channelId\"}]");
  }
  for (const json& s : *list) {
    const auto id = s.is_object() && s.contains("id") ? uint32_of(s["id"]) : std::nullopt;
    const auto channel =
        s.is_object() && s.contains("channelId") ? uint32_of(s["channelId"]) : std::nullopt;
    if (!id || !channel) {
      malformed("a subscription is {\"id\": uint32, \"channelId\": uint32}, not " +
                s.dump(-1, ' ', false, json::error_handler_t::replace).substr(0, 100));
      continue;
    }
    if (!hub_.has_channel(*channel)) {
      status(kError, "subscription " + std::to_string(*id) + ": no channel " +
                         std::to_string(*channel) + " was advertised");
    } else if (subscriptions_.count(*id) != 0) {
      status(kError, "subscription id " + std::to_string(*id) + " is in use");
    } else if (by_channel_.count(*channel) != 0) {
      status(kError, "channel " + std::to_string(*channel) + " is already subscribed (id " +
                         std::to_string(by_channel_[*channel]) + ")");
    } else {
      subscriptions_[*id] = *channel;
      by_channel_[*channel] = *id;
    }
  }
  subscription_count_.store(static_cast<int>(subscriptions_.size()));
}

void FoxgloveSession::unsubscribe(const json& message) {
  const auto list = message.find("subscriptionIds");
  if (list == message.end() || !list->is_array()) {
    return malformed("unsubscribe needs \"subscriptionIds\": [uint32]");
  }
  for (const json& v : *list) {
    const auto id = uint32_of(v);
    const auto it = id ? subscriptions_.find(*id) : subscriptions_.end();
    if (it == subscriptions_.end()) {
      status(kWarning, "no subscription " +
                           v.dump(-1, ' ', false, json::error_handler_t::replace).substr(0, 40));
      continue;
    }
    by_channel_.erase(it->second);
    subscriptions_.erase(it);
  }
  subscription_count_.store(static_cast<int>(subscriptions_.size()));
  if (frame_slot_ && !wants(*frame_slot_)) frame_slot_.reset();
}

void FoxgloveSession::status(int level, std::string message) {
  const json s = {{"op", "status"}, {"level", level}, {"message", std::move(message)}};
  enqueue_text(s.dump(-1, ' ', false, json::error_handler_t::replace));
}

void FoxgloveSession::malformed(std::string message) {
  status(kError, std::move(message));
  if (abuse_.note() && !closing_) {
    closing_ = true;
    ws_.visit([&](auto& ws) {
      ws.async_close(websocket::close_reason(websocket::close_code::policy_error,
                                             "too many malformed messages"),
                     [self = shared_from_this()](beast::error_code ec) { self->fail(ec); });
    });
  }
}

void FoxgloveSession::enqueue_text(std::string text) {
  if (closed_ || texts_.size() >= kMaxQueuedTexts) return;
  texts_.push_back(std::make_shared<const std::string>(std::move(text)));
  do_write();
}

void FoxgloveSession::send_frame(std::shared_ptr<const FoxgloveBatch> frame) {
  net::post(ws_.get_executor(), [self = shared_from_this(), f = std::move(frame)]() mutable {
    if (!self->open_ || self->closed_ || !self->wants(*f)) return;
    if (self->frame_slot_) self->frames_dropped_.fetch_add(1);
    self->frame_slot_ = std::move(f);
    self->do_write();
  });
}

void FoxgloveSession::send_batch(std::shared_ptr<const FoxgloveBatch> batch) {
  net::post(ws_.get_executor(), [self = shared_from_this(), b = std::move(batch)]() mutable {
    if (!self->open_ || self->closed_ || !self->wants(*b)) return;
    if (self->batches_.size() >= kMaxQueuedBatches) return;
    self->batches_.push_back(std::move(b));
    self->do_write();
  });
}

void FoxgloveSession::close(websocket::close_code code, std::string reason) {
  net::post(ws_.get_executor(), [self = shared_from_this(), code, r = std::move(reason)] {
    if (!self->open_ || self->closing_ || self->closed_) return;
    self->closing_ = true;
    self->ws_.visit([&](auto& ws) {
      ws.async_close(websocket::close_reason(code, r),
                     [self](beast::error_code ec) { self->fail(ec); });
    });
  });
}

bool FoxgloveSession::wants(const FoxgloveBatch& batch) const {
  for (const FoxgloveMessage& m : batch.messages) {
    if (by_channel_.count(m.channel_id) != 0) return true;
  }
  return false;
}

const FoxgloveMessage* FoxgloveSession::next_message(std::uint32_t& subscription) {
  while (writing_batch_ && writing_index_ < writing_batch_->messages.size()) {
    const FoxgloveMessage& m = writing_batch_->messages[writing_index_++];
    if (const auto it = by_channel_.find(m.channel_id); it != by_channel_.end()) {
      subscription = it->second;
      return &m;
    }
  }
  writing_batch_.reset();
  return nullptr;
}

void FoxgloveSession::do_write() {
  if (!open_ || writing_ || closing_ || closed_) return;
  auto self = shared_from_this();
  if (!texts_.empty()) {
    writing_text_ = std::move(texts_.front());
    texts_.pop_front();
    writing_ = true;
    ws_.visit([&](auto& ws) {
      ws.text(true);
      ws.async_write(net::buffer(*writing_text_),
                     [self](beast::error_code ec, std::size_t) { self->on_write(ec); });
    });
    return;
  }
  // The batch being written first, then queued events, then a ping, then the newest tick.
  while (true) {
    std::uint32_t subscription = 0;
    if (const FoxgloveMessage* m = next_message(subscription)) {
      header_[0] = static_cast<char>(kMessageDataOpcode);
      for (int i = 0; i < 4; ++i)
        header_[1 + i] = static_cast<char>((subscription >> (8 * i)) & 0xFF);
      for (int i = 0; i < 8; ++i)
        header_[5 + i] = static_cast<char>((writing_batch_->time_ns >> (8 * i)) & 0xFF);
      writing_ = true;
      const std::array<net::const_buffer, 2> buffers{net::buffer(header_), net::buffer(m->payload)};
      messages_sent_.fetch_add(1);
      ws_.visit([&](auto& ws) {
        ws.binary(true);
        ws.async_write(buffers, [self](beast::error_code ec, std::size_t) { self->on_write(ec); });
      });
      return;
    }
    if (!batches_.empty()) {
      writing_batch_ = std::move(batches_.front());
      batches_.pop_front();
      writing_index_ = 0;
      continue;
    }
    if (flow_.ping_due()) {
      writing_ = true;
      ws_.visit([&](auto& ws) {
        ws.async_ping(flow_.next_ping(), [self](beast::error_code ec) { self->on_write(ec); });
      });
      return;
    }
    if (frame_slot_ && flow_.may_write()) {
      writing_batch_ = std::move(frame_slot_);
      frame_slot_.reset();
      writing_index_ = 0;
      flow_.wrote();
      continue;
    }
    return;
  }
}

void FoxgloveSession::on_write(beast::error_code ec) {
  writing_ = false;
  writing_text_.reset();
  if (closed_) writing_batch_.reset();
  if (ec) return fail(ec);
  do_write();
}

void FoxgloveSession::fail(beast::error_code) {
  if (closed_) return;
  closed_ = true;
  texts_.clear();
  batches_.clear();
  frame_slot_.reset();
  if (!writing_) writing_batch_.reset();  // else a write still reads its payload
  subscription_count_.store(0);
  if (open_) hub_.remove(*this);
  beast::error_code ignored;
  ws_.tcp().socket().shutdown(net::ip::tcp::socket::shutdown_both, ignored);
}

}  // namespace krhr::server
