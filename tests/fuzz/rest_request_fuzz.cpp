#include <boost/asio/buffer.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/fuzz/harness.hpp"
#include "tests/fuzz/rest_env.hpp"

namespace krhr::fuzz {
namespace {

namespace http = boost::beast::http;
using nlohmann::json;

// The statuses the REST API documents (README "REST API", server/api/session_routes.hpp);
// 500 is never an answer to a request, however wrong.
const std::set<int> kStatuses = {200, 201, 204, 400, 401, 403, 404, 405, 409, 413, 422, 503, 504};

std::string header(const RestAnswer& a, const std::string& name) {
  const auto it = a.headers.find(name);
  return it == a.headers.end() ? std::string() : it->second;
}

void check_answer(const http::request<http::string_body>& req, const RestAnswer& a) {
  const std::string where = std::string(req.method_string()) + " " + std::string(req.target()) +
                            " -> " + std::to_string(a.status) + " " + a.body.substr(0, 200);
  check(kStatuses.contains(a.status), "undocumented status: " + where);
  if (a.status == 405) {
    check(!header(a, "Allow").empty(), "405 without Allow: " + where);
    return;
  }
  const std::string type = header(a, "Content-Type");
  if (a.status >= 400) {
    const json e = json::parse(a.body, nullptr, false);
    check(!e.is_discarded() && e.is_object() && e.contains("error") && e.contains("field") &&
              e["message"].is_string() && !e["message"].get<std::string>().empty(),
          "error without {error, field, message}: " + where);
    if (a.status == 401) check(header(a, "WWW-Authenticate") == "Bearer", "401 without challenge");
    return;
  }
  if (req.method() == http::verb::head) return;
  if (type.starts_with("application/json")) {
    check(!json::parse(a.body, nullptr, false).is_discarded(), "invalid JSON body: " + where);
  } else {
    check(type.starts_with("text/"), "unexpected content type '" + type + "': " + where);
  }
}

}  // namespace

// The input is an HTTP/1.1 request as a client sends it (request line, headers, body), parsed by
// Beast as the server does, then routed.
void rest_request(Input data) {
  http::request_parser<http::string_body> parser;
  parser.header_limit(16 * 1024);
  parser.body_limit(1024 * 1024);
  parser.eager(true);
  boost::beast::error_code ec;
  parser.put(boost::asio::buffer(data.data(), data.size()), ec);
  // The end of the connection after what was sent (Beast asserts that something was).
  if (ec == http::error::need_more && parser.got_some()) parser.put_eof(ec);
  if (ec || !parser.is_done()) return;  // the server answers 400/413 and closes
  const http::request<http::string_body>& req = parser.get();
  RestEnv& env = rest_env();
  const auto answer = env.request(req);
  if (answer) check_answer(req, *answer);
  const auto method = req.method();
  if (method != http::verb::get && method != http::verb::head) env.reset();
}

}  // namespace krhr::fuzz
