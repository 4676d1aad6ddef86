#include "server/api/kinematics_routes.hpp"

#include <charconv>
#include <cmath>
#include <string>

#include "control/kinematics/kinematics_state.hpp"
#include "server/api/messages.hpp"
#include "server/api/recorded_bodies.hpp"
#include "server/api/rest_api.hpp"

namespace krhr::server {
namespace {

// Nine comma-separated finite numbers, or nothing.
std::optional<kin::Theta> parse_theta(std::string_view text) {
  kin::Theta theta;
  int n = 0;
  while (!text.empty()) {
    const std::size_t comma = text.find(',');
    const std::string item(text.substr(0, comma));
    if (n == 9 || item.empty()) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end != item.c_str() + item.size() || !std::isfinite(v)) return std::nullopt;
    theta[n++] = v;
    text = comma == std::string_view::npos ? std::string_view{} : text.substr(comma + 1);
  }
  if (n != 9) return std::nullopt;
  return theta;
}

}  // namespace

void add_kinematics_routes(Router& router, const kin::Geometry& geometry) {
  router.add(http::verb::get, "/api/kinematics/bodies",
             [geometry](const HttpRequest& req, const PathParams&, Reply reply) {
               const auto theta = parse_theta(query_value(
                   std::string_view(req.target().data(), req.target().size()), "theta"));
               if (!theta) {
                 return reply(json_error(req, http::status::bad_request, "invalid", "theta",
                                         "theta must be 9 comma-separated finite joint angles "
                                         "(rad), in the order of the joints table"));
               }
               kin::KinematicsState state;
               const kin::KinStatus st = kin::update_from_joints(geometry, *theta, state);
               if (st != kin::KinStatus::kOk) {
                 return reply(json_error(req, http::status::unprocessable_entity, "no_solution",
                                         "theta", kin::to_string(st)));
               }
               reply(json_response(req, http::status::ok, kinematics_bodies_json(state)));
             });
}

}  // namespace krhr::server
