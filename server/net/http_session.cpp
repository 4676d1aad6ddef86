#include "server/net/http_session.hpp"

#include <atomic>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/websocket.hpp>

#include "server/api/rest_api.hpp"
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

HttpSession::HttpSession(net::ip::tcp::socket&& socket, SessionHost& host)
    : stream_(std::move(socket)), host_(host) {}

void HttpSession::run() {
  net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->do_read(); });
}

void HttpSession::do_read() {
  parser_.emplace();
  parser_->body_limit(kBodyLimit);
  parser_->header_limit(kHeaderLimit);
  stream_.expires_after(kRequestTimeout);
  http::async_read(
      stream_, buffer_, *parser_,
      [self = shared_from_this()](beast::error_code ec, std::size_t n) { self->on_read(ec, n); });
}

void HttpSession::on_read(beast::error_code ec, std::size_t) {
  if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
      ec == net::error::operation_aborted) {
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
  beast::error_code ec;
  const auto endpoint = stream_.socket().remote_endpoint(ec);
  return ec ? std::string("?")
            : endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
}

void HttpSession::upgrade(HttpRequest&& req) {
  if (!origin_ok(req)) return;
  const std::string target(req.target().data(), req.target().size());
  const bool has_token = host_.operator_token(query_value(target, "token"));
  std::make_shared<WebSocketSession>(std::move(stream_), host_, g_next_client.fetch_add(1),
                                     has_token, remote())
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
  std::make_shared<FoxgloveSession>(std::move(stream_), host_.foxglove_hub(), remote())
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
  response_ = sp;
  stream_.expires_after(kRequestTimeout);
  http::async_write(stream_, *sp,
                    [self = shared_from_this(), close = sp->need_eof()](
                        beast::error_code ec, std::size_t n) { self->on_write(close, ec, n); });
}

// The state of a streamed response while it is written: the serializer over a buffer body
// that points into the current piece.
struct HttpSession::Stream {
  http::response<http::buffer_body> res;
  std::optional<http::response_serializer<http::buffer_body>> serializer;
  std::function<void(StreamedResponse::Piece)> next;
  std::string piece;
};

void HttpSession::write_streamed(StreamedResponse&& res) {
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
  s->serializer.emplace(s->res);
  response_ = s;
  stream_.expires_after(kRequestTimeout);
  http::async_write_header(stream_, *s->serializer,
                           [self = shared_from_this(), s](beast::error_code ec, std::size_t) {
                             if (ec) return self->do_close();
                             self->stream_next(s);
                           });
}

void HttpSession::stream_next(const std::shared_ptr<Stream>& s) {
  s->next([self = shared_from_this(), s](std::string piece, bool more, bool ok) {
    net::post(self->stream_.get_executor(),
              [self, s, piece = std::move(piece), more, ok]() mutable {
                if (!ok) return self->do_close();
                s->piece = std::move(piece);
                s->res.body().data = s->piece.empty() ? nullptr : s->piece.data();
                s->res.body().size = s->piece.size();
                s->res.body().more = more;
                self->stream_.expires_after(kRequestTimeout);
                http::async_write(self->stream_, *s->serializer,
                                  [self, s](beast::error_code ec, std::size_t) {
                                    if (ec == http::error::need_buffer) ec = {};  // piece sent
                                    if (ec) return self->do_close();
                                    if (!s->serializer->is_done()) return self->stream_next(s);
                                    self->on_write(s->res.need_eof(), ec, 0);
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
  beast::error_code ec;
  stream_.socket().shutdown(net::ip::tcp::socket::shutdown_send, ec);
}

}  // namespace krhr::server
