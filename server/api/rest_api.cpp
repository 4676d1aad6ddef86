#include "server/api/rest_api.hpp"

#include "control/controller/mode.hpp"
#include "server/api/command_parser.hpp"
#include "server/api/json_depth.hpp"
#include "server/api/lease_gate.hpp"
#include "server/api/messages.hpp"
#include "server/api/metrics.hpp"
#include "server/api/store_status.hpp"

namespace krhr::server {
namespace {

using nlohmann::json;

void get_status(ApiBackend& backend, const HttpRequest& req, Reply reply) {
  const rt::StateSnapshot s = backend.latest_state();
  json body = {{"t", s.t_s},
               {"seq", s.seq},
               {"mode", controller::to_string(s.mode)},
               {"fault", s.mode == controller::Mode::kFault ? fault_json(s) : json(nullptr)},
               {"pose", pose_json(s)},
               {"gripper", {{"opening", s.gripper_opening_m}, {"offset", s.gripper_offset_m}}},
               {"timing", timing_json(s.timing)},
               {"drives", drives_json(s)},
               {"bus_load", bus_load_json(s)},
               {"bus_timing", bus_timing_json(s)},
               {"simulated", backend.simulated()},
               {"clients", backend.clients_json()},
               {"version", KRHR_VERSION}};
  const auto store = backend.store_health();
  body["store"] = store ? store_health_json(*store) : json(nullptr);
  reply(json_response(req, http::status::ok, body));
}

void put_param(ApiBackend& backend, const HttpRequest& req, const PathParams& params, Reply reply) {
  if (auto refused = refuse_without_lease(req, backend, "changing a parameter")) {
    return reply(std::move(*refused));
  }
  const std::string& name = params.front().second;
  const auto id = controller::param_from_name(name);
  if (!id) {
    return reply(json_error(req, http::status::not_found, "not_found", "name",
                            "unknown parameter '" + name + "' (see GET /api/params)"));
  }
  if (json_nesting_depth(req.body(), kMaxJsonDepth + 1) > kMaxJsonDepth) {
    return reply(
        json_error(req, http::status::bad_request, "malformed", "", "JSON nested too deeply"));
  }
  const json body = json::parse(req.body(), nullptr, false);
  if (body.is_discarded() || !body.is_object()) {
    return reply(json_error(req, http::status::bad_request, "malformed", "",
                            "the body must be a JSON object {\"value\": number}"));
  }
  for (const auto& [key, value] : body.items()) {
    if (key != "value") {
      return reply(json_error(req, http::status::bad_request, "invalid", key,
                              "unknown field '" + key + "'; the body is {\"value\": number}"));
    }
  }
  if (!body.contains("value")) {
    return reply(json_error(req, http::status::bad_request, "invalid", "value",
                            "value is required (a number)"));
  }
  if (auto error = check_param_value(backend.params(), *id, body["value"], "value")) {
    return reply(
        json_error(req, http::status::bad_request, error->code, error->field, error->message));
  }
  controller::Command c;
  c.kind = controller::CommandKind::kSetParam;
  c.actor = rt::Actor::kOperator;  // the bearer token is the operator's
  c.param = *id;
  c.value = body["value"].get<double>();
  const double old_value = backend.params()[*id];
  // The request outlives this call: the reply comes when the control thread answers.
  auto request = std::make_shared<HttpRequest>(req);
  backend.submit(c, [request, reply, name, value = c.value, old_value](const CommandOutcome& o) {
    const HttpRequest& r = *request;
    switch (o.kind) {
      case CommandOutcome::Kind::kTimeout:
        return reply(json_error(r, http::status::gateway_timeout, "timeout", "",
                                "the control loop did not answer within 1 s"));
      case CommandOutcome::Kind::kQueueFull:
        return reply(json_error(r, http::status::service_unavailable, "busy", "",
                                "command queue full; retry"));
      case CommandOutcome::Kind::kDone:
        break;
    }
    switch (o.result.status) {
      case controller::CommandStatus::kOk:
        return reply(json_response(r, http::status::ok,
                                   {{"name", name}, {"value", value}, {"old", old_value}}));
      case controller::CommandStatus::kRefused:
        return reply(json_error(r, http::status::conflict, "refused",
                                std::string(o.result.field_view()),
                                std::string(o.result.message_view())));
      case controller::CommandStatus::kInvalid:
        return reply(json_error(r, http::status::bad_request, "invalid",
                                std::string(o.result.field_view()),
                                std::string(o.result.message_view())));
    }
  });
}

}  // namespace

HttpResponse json_response(const HttpRequest& req, http::status status, const json& body) {
  return text_response(req, status, "application/json",
                       body.dump(-1, ' ', false, json::error_handler_t::replace));
}

HttpResponse json_error(const HttpRequest& req, http::status status, std::string_view code,
                        std::string_view field, std::string_view message) {
  return json_response(req, status, {{"error", code}, {"field", field}, {"message", message}});
}

HttpResponse text_response(const HttpRequest& req, http::status status,
                           std::string_view content_type, std::string body) {
  HttpResponse res{status, req.version()};
  res.set(http::field::server, "krhr/" KRHR_VERSION);
  res.set(http::field::content_type, std::string(content_type));
  res.set(http::field::cache_control, "no-store");
  res.keep_alive(req.keep_alive());
  res.body() = std::move(body);
  res.prepare_payload();
  return res;
}

void add_rest_routes(Router& router, ApiBackend& backend) {
  router.add(http::verb::get, "/api/status",
             [&backend](const HttpRequest& req, const PathParams&, Reply reply) {
               get_status(backend, req, std::move(reply));
             });
  router.add(http::verb::get, "/api/params",
             [&backend](const HttpRequest& req, const PathParams&, Reply reply) {
               reply(json_response(req, http::status::ok,
                                   params_json(backend.params(), backend.param_defaults())));
             });
  router.add(http::verb::put, "/api/params/{name}",
             [&backend](const HttpRequest& req, const PathParams& params, Reply reply) {
               put_param(backend, req, params, std::move(reply));
             });
  router.add(http::verb::get, "/metrics",
             [&backend](const HttpRequest& req, const PathParams&, Reply reply) {
               reply(text_response(req, http::status::ok, "text/plain; version=0.0.4",
                                   prometheus_text(backend.latest_state(), backend.counters(),
                                                   backend.store_health())));
             });
}

}  // namespace krhr::server
