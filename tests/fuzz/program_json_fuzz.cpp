#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "tests/fuzz/harness.hpp"
#include "tests/fuzz/rest_env.hpp"

namespace krhr::fuzz {
namespace {

namespace http = boost::beast::http;
using nlohmann::json;

RestAnswer send(RestEnv& env, http::verb verb, const std::string& target, std::string body) {
  http::request<http::string_body> req{verb, target, 11};
  req.set(http::field::host, "127.0.0.1");
  req.set(http::field::authorization, std::string("Bearer ") + kRestToken);
  req.set(http::field::content_type, "application/json");
  req.body() = std::move(body);
  req.prepare_payload();
  const auto answer = env.request(req);
  check(answer.has_value(), target + " is not routed");
  return *answer;
}

bool near(const json& a, const json& b, double tolerance) {
  if (a.is_null() || b.is_null()) return a.is_null() && b.is_null();
  return a.is_number() && b.is_number() && std::abs(a.get<double>() - b.get<double>()) <= tolerance;
}

// `got` is what the store gives back for the waypoint `sent`: the same numbers, the quaternion
// normalised, dwell 0 and speed and blend null where they were left out.
void check_waypoint(const json& sent, const json& got, std::size_t i) {
  const std::string where =
      "waypoint " + std::to_string(i) + ": sent " + sent.dump() + ", stored " + got.dump();
  for (std::size_t k = 0; k < 3; ++k)
    check(got["p"][k] == sent["p"][k].get<double>(), "p changed, " + where);
  double norm = 0;
  for (std::size_t k = 0; k < 4; ++k)
    norm += std::pow(sent["quat_wxyz"][k].get<double>(), 2);
  norm = std::sqrt(norm);
  for (std::size_t k = 0; k < 4; ++k) {
    check(near(got["quat_wxyz"][k], sent["quat_wxyz"][k].get<double>() / norm, 1e-12),
          "quaternion not the normalised one sent, " + where);
  }
  check(got["gripper"] == sent["gripper"].get<double>(), "gripper changed, " + where);
  const json dwell = sent.contains("dwell") && !sent["dwell"].is_null() ? sent["dwell"] : json(0.0);
  check(near(got["dwell"], dwell, 0), "dwell changed, " + where);
  for (const char* key : {"speed", "blend"}) {
    const json want = sent.contains(key) ? sent[key] : json(nullptr);
    check(near(got[key], want, 0), std::string(key) + " changed, " + where);
  }
}

void check_error(const RestAnswer& a) {
  const json e = json::parse(a.body, nullptr, false);
  check(!e.is_discarded() && e["message"].is_string() && !e["message"].get<std::string>().empty(),
        "a refused program without a message: " + a.body);
  check(e["error"] == "invalid" || e["error"] == "malformed", "refused as " + e.dump());
}

}  // namespace

// The body of POST /api/programs. An accepted program is stored as sent; what GET gives back is
// accepted again by PUT and stays the same.
void program_json(Input data) {
  RestEnv& env = rest_env();
  const std::string body(as_text(data));
  const RestAnswer created = send(env, http::verb::post, "/api/programs", body);
  if (created.status == 400) {
    check_error(created);
    return;  // nothing stored
  }
  check(created.status == 201,
        "POST answered " + std::to_string(created.status) + ": " + created.body.substr(0, 200));
  const json sent = json::parse(body);
  const json stored = json::parse(created.body);
  check(stored["name"] == sent["name"], "name changed");
  check(stored["waypoints"].size() == sent["waypoints"].size(), "waypoint count changed");
  for (std::size_t i = 0; i < sent["waypoints"].size(); ++i)
    check_waypoint(sent["waypoints"][i], stored["waypoints"][i], i);

  const std::string target = "/api/programs/" + std::to_string(stored["id"].get<std::int64_t>());
  const json again = {{"name", stored["name"]}, {"waypoints", stored["waypoints"]}};
  const RestAnswer saved = send(env, http::verb::put, target, again.dump());
  check(saved.status == 200, "PUT of the stored program answered " + std::to_string(saved.status) +
                                 ": " + saved.body.substr(0, 200));
  const json resaved = json::parse(saved.body);
  for (std::size_t i = 0; i < stored["waypoints"].size(); ++i)
    check_waypoint(stored["waypoints"][i], resaved["waypoints"][i], i);
  const RestAnswer read = send(env, http::verb::get, target, "");
  check(read.status == 200 && json::parse(read.body)["waypoints"] == resaved["waypoints"],
        "GET differs from what PUT answered");
  env.reset();
}

}  // namespace krhr::fuzz
