#include "server/net/http_session.hpp"

#include <algorithm>
#include <atomic>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/websocket.hpp>

#include "server/api/rest_api.hpp"
#include "server/api/token.hpp"
#include "server/net/foxglove_session.hpp"
#include "server/net/static_files.hpp"
#include "server/net/websocket_session.hpp"

namespace krhr::server {
namespace {

namespace net = boost::asio;

std::atomic<ClientId> g_next_client{1};

HttpResponse plain(const HttpRequest& req, http::status status, std::string text) {
  return text_response(req, status, "text/plain; charset=utf-8", std::move(text) + "\n");
}

std::string_view header(const HttpRequest& req, http::field f) {
  const auto it = req.find(f);
  return it == req.end() ? std::string_view()
                         : std::string_view(it->value().data(), it->value().size());
}

}  // namespace

HttpSession::HttpSession(ByteStream&& stream, SessionHost& host, beast::flat_buffer&& already_read)
    : stream_(std::move(stream)), buffer_(std::move(already_read)), host_(host) {}

void HttpSession::run() {
  net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->do_read(); });
}

void HttpSession::do_read() {
  parser_.emplace();
  parser_->body_limit(kBodyLimit);
  parser_->header_limit(kHeaderLimit);
  stream_.tcp().expires_after(kRequestTimeout);
  stream_.visit([&](auto& s) {
    http::async_read(
        s, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t n) { self->on_read(ec, n); });
  });
}

void HttpSession::on_read(beast::error_code ec, std::size_t) {
  if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
      ec == net::error::operation_aborted || ec == net::ssl::error::stream_truncated) {
    return do_close();
  }
  if (ec) {
    // The request cannot be trusted past the error: answer and close.
    HttpRequest bad{http::verb::get, "/", 11};
    bad.keep_alive(false);
    const bool too_big = ec == http::error::body_limit || ec == http::error::header_limit ||
                         ec == http::error::buffer_overflow;
    HttpResponse res =
        plain(bad, too_big ? http::status::payload_too_large : http::status::bad_request,
              too_big ? "Payload Too Large" : "Bad Request: " + ec.message());
    return write(std::move(res));
  }
  handle(parser_->release());
}

void HttpSession::handle(HttpRequest&& req) {
  host_.count_http_request();
  const std::string_view host_header = header(req, http::field::host);
  if (!host_allowed(host_.origin_policy(), host_header)) {
    HttpResponse res =
        plain(req, http::status::misdirected_request,
              "Misdirected Request: host '" + std::string(host_header) + "' is not served here");
    return write(std::move(res));
  }
  const std::string_view path =
      target_path(std::string_view(req.target().data(), req.target().size()));
  if (host_.tls() && !stream_.tls()) return redirect_to_https(req);
  if (throttled_write(req, path)) return;
  if (boost::beast::websocket::is_upgrade(req)) {
    if (path == "/foxglove") return upgrade_foxglove(std::move(req));
    if (path != "/ws") return write(plain(req, http::status::not_found, "Not Found"));
    return upgrade(std::move(req));
  }
  const Router::Result route = host_.router().find(req.method(), path);
  if (route.match == Router::Match::kFound) {
    Reply reply = [self = shared_from_this()](AnyResponse res) {
      net::post(self->stream_.get_executor(), [self, r = std::move(res)]() mutable {
        if (auto* streamed = std::get_if<StreamedResponse>(&r)) {
          self->write_streamed(std::move(*streamed));
        } else {
          self->write(std::move(std::get<HttpResponse>(r)));
        }
      });
    };
    return (*route.handler)(req, route.params, std::move(reply));
  }
  if (route.match == Router::Match::kWrongMethod) {
    HttpResponse res = plain(req, http::status::method_not_allowed, "Method Not Allowed");
    res.set(http::field::allow, route.allow);
    return write(std::move(res));
  }
  if (path == "/ws" || path == "/foxglove") {
    return write(plain(req, http::status::upgrade_required,
                       "Upgrade Required: " + std::string(path) + " is a WebSocket"));
  }
  if (path.starts_with("/api/")) {
    return write(json_error(req, http::status::not_found, "not_found", "",
                            "no API route " + std::string(path)));
  }
  serve_static(req);
}

// A write presenting a token: verified with the peer's address (the handler then decides with
// check_bearer). True when it was answered 429 because the address must wait.
bool HttpSession::throttled_write(const HttpRequest& req, std::string_view path) {
  if (req.method() == http::verb::get || req.method() == http::verb::head) return false;
  const auto bearer = bearer_token(req);
  if (!bearer) return false;
  // The path is the client's: bounded in the report.
  const std::string via =
      "REST " + std::string(req.method_string()) + " " + std::string(path.substr(0, 120));
  const AuthResult r = host_.auth().verify(*bearer, stream_.peer().address(), via);
  if (r.verdict != AuthVerdict::kThrottled) return false;
  const auto seconds = std::chrono::ceil<std::chrono::seconds>(r.retry_after).count();
  HttpResponse res = json_error(
      req, http::status::too_many_requests, "throttled", "",
      "too many wrong operator tokens from this address: tokens from it are checked again in " +
          std::to_string(seconds) + " s");
  res.set(http::field::retry_after, std::to_string(seconds));
  write(std::move(res));
  return true;
}

void HttpSession::redirect_to_https(const HttpRequest& req) {
  const std::string host(header(req, http::field::host));
  if (boost::beast::websocket::is_upgrade(req)) {
    HttpResponse res =
        plain(req, http::status::upgrade_required,
              "Upgrade Required: this station speaks TLS only; connect to wss://" + host + "/ws");
    res.keep_alive(false);
    return write(std::move(res));
  }
  const std::string location =
      "https://" + host + std::string(req.target().data(), req.target().size());
  HttpResponse res = plain(req, http::status::permanent_redirect,
                           "Permanent Redirect: this station speaks TLS only: " + location);
  res.set(http::field::location, location);
  res.keep_alive(false);
  write(std::move(res));
}

bool HttpSession::origin_ok(const HttpRequest& req) {
  const auto origin = req.find(http::field::origin);
  const std::string_view origin_value = header(req, http::field::origin);
  if (origin_allowed(host_.origin_policy(), origin_value, origin != req.end(),
                     header(req, http::field::host))) {
    return true;
  }
  write(plain(req, http::status::forbidden,
              "Forbidden: origin '" + std::string(origin_value) + "' is not allowed"));
  return false;
}

std::string HttpSession::remote() const {
  const auto& peer = stream_.peer();
  return peer.address().to_string() + ":" + std::to_string(peer.port());
}

void HttpSession::upgrade(HttpRequest&& req) {
  if (!origin_ok(req)) return;
  // A wrong token and no token make the same viewer; so does a token that was not checked
  // because this address has to wait: the client cannot tell them apart.
  const std::string presented = presented_upgrade_token(req);
  const bool has_token =
      !presented.empty() &&
      host_.auth().verify(presented, stream_.peer().address(), "WebSocket /ws").verdict ==
          AuthVerdict::kOperator;
  std::string who = remote();
  std::make_shared<WebSocketSession>(WsStream(std::move(stream_)), host_,
                                     g_next_client.fetch_add(1), has_token, std::move(who))
      ->run(std::move(req));
}

// /foxglove: a viewer whatever the token (it streams, never commands), so none is needed.
void HttpSession::upgrade_foxglove(HttpRequest&& req) {
  if (!origin_ok(req)) return;
  if (!FoxgloveSession::offers_subprotocol(header(req, http::field::sec_websocket_protocol))) {
    return write(plain(req, http::status::bad_request,
                       "Bad Request: /foxglove speaks the WebSocket subprotocol " +
                           std::string(FoxgloveSession::kSubprotocol) +
                           " (Sec-WebSocket-Protocol)"));
  }
  std::string who = remote();
  std::make_shared<FoxgloveSession>(WsStream(std::move(stream_)), host_.foxglove_hub(),
                                    std::move(who))
      ->run(std::move(req));
}

void HttpSession::serve_static(const HttpRequest& req) {
  if (req.method() != http::verb::get && req.method() != http::verb::head) {
    HttpResponse res = plain(req, http::status::method_not_allowed, "Method Not Allowed");
    res.set(http::field::allow, "GET, HEAD");
    return write(std::move(res));
  }
  const std::string_view path =
      target_path(std::string_view(req.target().data(), req.target().size()));
  const std::filesystem::path& root = host_.web_root();
  const auto file = root.empty() ? std::nullopt : resolve_static_file(root, path);
  if (!file) return write(plain(req, http::status::not_found, "Not Found"));
  beast::error_code ec;
  http::file_body::value_type body;
  body.open(file->c_str(), beast::file_mode::scan, ec);
  if (ec) return write(plain(req, http::status::not_found, "Not Found"));
  const std::uint64_t size = body.size();
  const std::string name = file->filename().string();
  auto headers = [&](auto& res) {
    res.set(http::field::server, "krhr/" KRHR_VERSION);
    res.set(http::field::content_type, std::string(mime_type(name)));
    res.set(http::field::cache_control, std::string(cache_control(name)));
    res.set("X-Content-Type-Options", "nosniff");
    res.content_length(size);
    res.keep_alive(req.keep_alive());
  };
  if (req.method() == http::verb::head) {
    http::response<http::empty_body> res{http::status::ok, req.version()};
    headers(res);
    return write(std::move(res));
  }
  http::response<http::file_body> res{std::piecewise_construct, std::make_tuple(std::move(body)),
                                      std::make_tuple(http::status::ok, req.version())};
  headers(res);
  write(std::move(res));
}

template <class Body>
void HttpSession::write(http::response<Body>&& res) {
  auto sp = std::make_shared<http::response<Body>>(std::move(res));
  sp->set("Referrer-Policy", "no-referrer");  // the first page's URL holds the token
  response_ = sp;
  stream_.tcp().expires_after(kRequestTimeout);
  stream_.visit([&](auto& s) {
    http::async_write(s, *sp,
                      [self = shared_from_this(), close = sp->need_eof()](
                          beast::error_code ec, std::size_t n) { self->on_write(close, ec, n); });
  });
}

// The state of a streamed response while it is written: the serializer over a buffer body
// that points into the current piece.
struct HttpSession::Stream {
  http::response<http::buffer_body> res;
  std::optional<http::response_serializer<http::buffer_body>> serializer;
  std::function<void(StreamedResponse::Piece)> next;
  std::string piece;
};

// A streamed body goes through a send buffer of its size (the connection's own is small for
// telemetry), and the connection returns to its own once the body is sent.
void HttpSession::widen_send_buffer(std::size_t bytes) {
  const int own = host_.send_buffer_bytes();
  if (own <= 0 || bytes <= static_cast<std::size_t>(own)) return;  // autotuned, or wide enough
  const auto wide = static_cast<int>(std::min<std::size_t>(bytes, 64U << 20));
  beast::error_code ignored;
  stream_.tcp().socket().set_option(net::socket_base::send_buffer_size(wide), ignored);
  widened_ = !ignored;
}

void HttpSession::restore_send_buffer() {
  if (!widened_) return;
  widened_ = false;
  beast::error_code ignored;
  stream_.tcp().socket().set_option(net::socket_base::send_buffer_size(host_.send_buffer_bytes()),
                                    ignored);
}

void HttpSession::write_streamed(StreamedResponse&& res) {
  widen_send_buffer(res.send_buffer_bytes);
  auto s = std::make_shared<Stream>();
  s->res.base() = std::move(res.head.base());
  s->next = std::move(res.next);
  s->res.body().data = nullptr;
  s->res.body().more = true;
  s->res.erase(http::field::content_length);
  if (s->res.version() >= 11) {
    s->res.chunked(true);
  } else {
    s->res.keep_alive(false);  // HTTP/1.0: the body ends with the connection
  }
  s->res.set("Referrer-Policy", "no-referrer");
  s->serializer.emplace(s->res);
  response_ = s;
  stream_.tcp().expires_after(kRequestTimeout);
  stream_.visit([&](auto& stream) {
    http::async_write_header(stream, *s->serializer,
                             [self = shared_from_this(), s](beast::error_code ec, std::size_t) {
                               if (ec) return self->do_close();
                               self->stream_next(s);
                             });
  });
}

void HttpSession::stream_next(const std::shared_ptr<Stream>& s) {
  s->next([self = shared_from_this(), s](std::string piece, bool more, bool ok) {
    net::post(
        self->stream_.get_executor(), [self, s, piece = std::move(piece), more, ok]() mutable {
          if (!ok) return self->do_close();
          s->piece = std::move(piece);
          s->res.body().data = s->piece.empty() ? nullptr : s->piece.data();
          s->res.body().size = s->piece.size();
          s->res.body().more = more;
          self->stream_.tcp().expires_after(kRequestTimeout);
          self->stream_.visit([&](auto& stream) {
            http::async_write(stream, *s->serializer, [self, s](beast::error_code ec, std::size_t) {
              if (ec == http::error::need_buffer) ec = {};  // piece sent
              if (ec) return self->do_close();
              if (!s->serializer->is_done()) return self->stream_next(s);
              self->restore_send_buffer();
              self->on_write(s->res.need_eof(), ec, 0);
            });
          });
        });
  });
}

void HttpSession::on_write(bool close, beast::error_code ec, std::size_t) {
  response_.reset();
  if (ec || close) return do_close();
  do_read();
}

void HttpSession::do_close() {
  stream_.visit([&](auto& s) {
    using Stream = std::decay_t<decltype(s)>;
    if constexpr (std::is_same_v<Stream, TlsStream>) {
      // close_notify, then the socket; a peer that does not answer is cut off.
      stream_.tcp().expires_after(kTlsShutdownTimeout);
      s.async_shutdown([self = shared_from_this()](beast::error_code) {
        beast::error_code ignored;
        self->stream_.tcp().socket().shutdown(net::ip::tcp::socket::shutdown_both, ignored);
      });
    } else {
      beast::error_code ec;
      s.socket().shutdown(net::ip::tcp::socket::shutdown_send, ec);
    }
  });
}

}  // namespace krhr::server
