#pragma once

#include <boost/beast/http.hpp>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace krhr::server {

namespace http = boost::beast::http;
using HttpRequest = http::request<http::string_body>;
using HttpResponse = http::response<http::string_body>;
// Completes a request; may be called later and from any thread (the session posts it).
using Reply = std::function<void(HttpResponse)>;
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
