#pragma once

#include <boost/beast/http.hpp>
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace krhr::server {

namespace http = boost::beast::http;
using HttpRequest = http::request<http::string_body>;
using HttpResponse = http::response<http::string_body>;

// A response whose body is produced while it is sent (chunked transfer encoding; HTTP/1.0:
// until the connection closes), so a large export never sits in memory whole. `head` holds the
// status and headers (its body is ignored). The session calls `next` for the first piece after
// the headers went out and for every further piece once the previous one was written; `next`
// answers through the callback, later and from any thread. `more` = false ends the body; `ok` =
// false aborts it (the connection is closed, the client sees a truncated body).
//
// `send_buffer_bytes`: the socket send buffer (SO_SNDBUF) the body streams through, when it is
// larger than the connection's own (ServerConfig::send_buffer_bytes, small so that telemetry
// never queues up); back to the connection's once the body is sent. A body larger than a few
// tens of KiB through the small buffer crawls at about 2 MB/s on loopback (every few KiB
// waits for the peer's delayed ACK), so heavy responses set it. The kernel holds up to twice
// this much: whoever sets it counts that in its memory budget. 0: the connection's.
struct StreamedResponse {
  using Piece = std::function<void(std::string piece, bool more, bool ok)>;
  HttpResponse head;
  std::function<void(Piece)> next;
  std::size_t send_buffer_bytes = 0;
};

using AnyResponse = std::variant<HttpResponse, StreamedResponse>;
// Completes a request; may be called later and from any thread (the session posts it).
using Reply = std::function<void(AnyResponse)>;
// Values of the `{name}` segments of the matched pattern, in order.
using PathParams = std::vector<std::pair<std::string, std::string>>;
using Handler = std::function<void(const HttpRequest&, const PathParams&, Reply)>;

// Method + path pattern -> handler. Patterns are literal segments and `{name}` captures:
// "/api/params/{name}". A path matched by a pattern with another method answers 405 with Allow.
class Router {
 public:
  enum class Match : std::uint8_t { kFound, kNoPath, kWrongMethod };
  struct Result {
    Match match = Match::kNoPath;
    const Handler* handler = nullptr;
    PathParams params;
    std::string allow;  // methods of the path, for 405
  };

  void add(http::verb method, std::string pattern, Handler handler);
  [[nodiscard]] Result find(http::verb method, std::string_view path) const;

 private:
  struct Route {
    http::verb method;
    std::vector<std::string> segments;
    Handler handler;
  };
  std::vector<Route> routes_;
};

// The path of a request target without its query string.
[[nodiscard]] std::string_view target_path(std::string_view target) noexcept;
// The value of `key` in the query string of `target` (percent-decoded), or "".
[[nodiscard]] std::string query_value(std::string_view target, std::string_view key);
[[nodiscard]] std::string percent_decode(std::string_view text, bool plus_is_space);

}  // namespace krhr::server
