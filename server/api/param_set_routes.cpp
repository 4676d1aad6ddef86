#include "server/api/param_set_routes.hpp"

#include <algorithm>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "server/api/command_parser.hpp"
#include "server/api/json_depth.hpp"
#include "server/api/lease_gate.hpp"
#include "server/api/rest_api.hpp"
#include "server/api/token.hpp"
#include "server/store/param_store.hpp"
#include "server/store/session_store.hpp"

namespace krhr::server {
namespace {

using controller::ParamId;
using nlohmann::json;

constexpr std::size_t kMaxSetNameBytes = 64;
constexpr std::size_t kMaxNotesBytes = 4096;
constexpr int kDefaultHistory = 50;
constexpr int kMaxHistory = 1000;

struct Failure {
  http::status status;
  std::string code;
  std::string field;
  std::string message;
};

HttpResponse failure_response(const HttpRequest& req, const Failure& f) {
  HttpResponse res = json_error(req, f.status, f.code, f.field, f.message);
  if (f.status == http::status::unauthorized) res.set(http::field::www_authenticate, "Bearer");
  return res;
}

// The one check of every write here: the operator's bearer token, as PUT /api/params.
std::optional<Failure> authorize_write(const HttpRequest& req, const ApiBackend& backend,
                                       std::string_view what) {
  auto refusal = bearer_refusal(check_bearer(req, backend.operator_token()), what);
  if (!refusal) return std::nullopt;
  return Failure{refusal->status, std::move(refusal->code), "", std::move(refusal->message)};
}

std::optional<Failure> check_set_name(const std::string& name) {
  if (name.empty() || name.size() > kMaxSetNameBytes) {
    return Failure{http::status::bad_request, "invalid", "name",
                   "a parameter set's name has 1 to " + std::to_string(kMaxSetNameBytes) +
                       " bytes, not " + std::to_string(name.size())};
  }
  if (std::any_of(name.begin(), name.end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == '/'; })) {
    return Failure{http::status::bad_request, "invalid", "name",
                   "a parameter set's name may not contain control characters or '/'"};
  }
  return std::nullopt;
}

json values_json(const store::ParamValues& values) {
  json out = json::object();
  for (const auto& [name, value] : values)
    out[name] = value;
  return out;
}

json set_json(const store::ParamSetRecord& s) {
  return {{"name", s.name},
          {"notes", s.notes},
          {"created_at", s.created_at},
          {"updated_at", s.updated_at},
          {"values", values_json(s.values)}};
}

json param_values_json(const controller::ParamSet& p) {
  json out = json::object();
  for (const controller::ParamInfo& info : controller::param_table())
    out[std::string(info.name)] = p[info.id];
  return out;
}

std::optional<json> parse_object(const HttpRequest& req, std::string_view shape, Failure& error) {
  if (req.body().empty()) return json::object();
  if (json_nesting_depth(req.body(), kMaxJsonDepth + 1) > kMaxJsonDepth) {
    error = {http::status::bad_request, "malformed", "", "JSON nested too deeply"};
    return std::nullopt;
  }
  json body = json::parse(req.body(), nullptr, false);
  if (body.is_discarded() || !body.is_object()) {
    error = {http::status::bad_request, "malformed", "",
             "the body must be a JSON object " + std::string(shape)};
    return std::nullopt;
  }
  return body;
}

// Checks `values` as single changes are checked, against `live` with all of them applied
// (so that margin_stop and margin_warn may move together). Returns the update to apply.
std::optional<controller::ParamUpdate> check_values(const store::ParamValues& values,
                                                    const controller::ParamSet& live,
                                                    std::string_view field_prefix, Failure& error) {
  controller::ParamUpdate update;
  controller::ParamSet merged = live;
  std::vector<std::string> unknown;
  for (const auto& [name, value] : values) {
    const auto id = controller::param_from_name(name);
    if (!id) {
      unknown.push_back(name);
      continue;
    }
    merged[*id] = value;
    update.values[*id] = value;
    update.given[static_cast<std::size_t>(*id)] = true;
  }
  if (!unknown.empty()) {
    std::string list;
    for (const auto& n : unknown)
      list += (list.empty() ? "" : ", ") + n;
    error = {http::status::bad_request, "invalid", std::string(field_prefix) + unknown.front(),
             "not a parameter of this station: " + list + " (see GET /api/params)"};
    return std::nullopt;
  }
  for (const auto& [name, value] : values) {
    const ParamId id = *controller::param_from_name(name);
    if (auto e = check_param_value(merged, id, json(value), std::string(field_prefix) + name)) {
      error = {http::status::bad_request, e->code, e->field, e->message + "; nothing was changed"};
      return std::nullopt;
    }
  }
  return update;
}

std::optional<store::ParamValues> parse_values(const json& body, Failure& error) {
  store::ParamValues values;
  const json& v = body["values"];
  if (!v.is_object()) {
    error = {http::status::bad_request, "invalid", "values",
             "values must be an object {parameter: number}"};
    return std::nullopt;
  }
  for (const auto& [name, value] : v.items()) {
    if (!value.is_number()) {
      error = {http::status::bad_request, "invalid", "values." + name,
               "values." + name + " must be a number"};
      return std::nullopt;
    }
    values.emplace(name, value.get<double>());
  }
  return values;
}

class Routes : public std::enable_shared_from_this<Routes> {
 public:
  explicit Routes(ParamSetApiOptions options) : o_(std::move(options)) {}

  void add(Router& router) {
    const auto self = shared_from_this();
    const auto route = [&](http::verb verb, std::string pattern,
                           void (Routes::*method)(const HttpRequest&, const PathParams&, Reply)) {
      router.add(verb, std::move(pattern),
                 [self, method](const HttpRequest& req, const PathParams& params, Reply reply) {
                   ((*self).*method)(req, params, std::move(reply));
                 });
    };
    route(http::verb::get, "/api/param-sets", &Routes::list);
    route(http::verb::put, "/api/param-sets", &Routes::save_named_in_body);
    route(http::verb::get, "/api/param-sets/{name}", &Routes::get_one);
    route(http::verb::put, "/api/param-sets/{name}", &Routes::save);
    route(http::verb::delete_, "/api/param-sets/{name}", &Routes::remove);
    route(http::verb::post, "/api/param-sets/{name}/load", &Routes::load);
    route(http::verb::post, "/api/params/reset", &Routes::reset);
    route(http::verb::get, "/api/params/{name}/history", &Routes::history);
  }

 private:
  using Work = std::function<HttpResponse(store::ParamStore&, const HttpRequest&)>;

  // Answers from the store worker with what `work` returns (a store error is a 500).
  void on_store(const HttpRequest& req, Reply reply, Work work) {
    auto head = std::make_shared<HttpRequest>(req.method(), req.target(), req.version());
    head->keep_alive(req.keep_alive());
    const bool queued =
        o_.run_on_store &&
        o_.run_on_store([head, reply, work = std::move(work)](store::SessionStore& s) {
          try {
            store::ParamStore params(s.database());
            reply(work(params, *head));
          } catch (const std::exception& e) {
            reply(json_error(*head, http::status::internal_server_error, "store", "",
                             std::string("session store: ") + e.what()));
          }
        });
    if (!queued) {
      reply(json_error(req, http::status::service_unavailable, "busy", "",
                       "the session store is busy (or shutting down); retry"));
    }
  }

  void action(std::string_view name, const std::string& text) const {
    if (o_.on_operator_action) o_.on_operator_action(name, text);
  }

  void list(const HttpRequest& req, const PathParams&, Reply reply) {
    const controller::ParamSet live = o_.backend->params();
    const controller::ParamSet defaults = o_.backend->param_defaults();
    on_store(req, std::move(reply), [live, defaults](store::ParamStore& p, const HttpRequest& r) {
      json sets = json::array();
      for (const store::ParamSetRecord& s : p.list_sets())
        sets.push_back(set_json(s));
      return json_response(r, http::status::ok,
                           {{"sets", std::move(sets)},
                            {"live", param_values_json(live)},
                            {"defaults", param_values_json(defaults)}});
    });
  }

  void get_one(const HttpRequest& req, const PathParams& params, Reply reply) {
    const std::string name = params.front().second;
    on_store(req, std::move(reply), [name](store::ParamStore& p, const HttpRequest& r) {
      const auto set = p.find_set(name);
      if (!set) return json_error(r, http::status::not_found, "not_found", "name", no_set(name));
      return json_response(r, http::status::ok, set_json(*set));
    });
  }

  void save_named_in_body(const HttpRequest& req, const PathParams&, Reply reply) {
    Failure error;
    const auto body =
        parse_object(req, R"({"name": text, "values"?: {...}, "notes"?: text})", error);
    if (!body) return reply(failure_response(req, error));
    if (!body->contains("name") || !(*body)["name"].is_string()) {
      return reply(failure_response(
          req, {http::status::bad_request, "invalid", "name", "name is required: a text"}));
    }
    save_body(req, (*body)["name"].get<std::string>(), *body, std::move(reply), true);
  }

  void save(const HttpRequest& req, const PathParams& params, Reply reply) {
    Failure error;
    const auto body = parse_object(req, R"({"values"?: {...}, "notes"?: text})", error);
    if (!body) return reply(failure_response(req, error));
    save_body(req, params.front().second, *body, std::move(reply), false);
  }

  void save_body(const HttpRequest& req, const std::string& name, const json& body, Reply reply,
                 bool name_in_body) {
    if (auto e = authorize_write(req, *o_.backend, "saving a parameter set")) {
      return reply(failure_response(req, *e));
    }
    if (auto e = check_set_name(name)) return reply(failure_response(req, *e));
    for (const auto& [key, value] : body.items()) {
      if (key != "values" && key != "notes" && !(name_in_body && key == "name")) {
        return reply(failure_response(
            req, {http::status::bad_request, "invalid", key,
                  "unknown field '" + key + "'; allowed: " +
                      std::string(name_in_body ? "name, " : "") + "values, notes"}));
      }
    }
    std::string notes;
    if (body.contains("notes")) {
      if (!body["notes"].is_string() || body["notes"].get<std::string>().size() > kMaxNotesBytes) {
        return reply(failure_response(
            req, {http::status::bad_request, "invalid", "notes",
                  "notes must be a text of at most " + std::to_string(kMaxNotesBytes) + " bytes"}));
      }
      notes = body["notes"].get<std::string>();
    }
    const controller::ParamSet live = o_.backend->params();
    store::ParamValues values;
    Failure error;
    if (body.contains("values")) {
      auto parsed = parse_values(body, error);
      if (!parsed) return reply(failure_response(req, error));
      values = std::move(*parsed);
      if (values.empty()) {
        return reply(failure_response(req, {http::status::bad_request, "invalid", "values",
                                            "a parameter set holds at least one value"}));
      }
      if (!check_values(values, live, "values.", error)) {
        return reply(failure_response(req, error));
      }
    } else {
      for (const controller::ParamInfo& info : controller::param_table())
        values.emplace(std::string(info.name), live[info.id]);
    }
    on_store(req, std::move(reply),
             [this, self = shared_from_this(), name, notes, values](store::ParamStore& p,
                                                                    const HttpRequest& r) {
               auto [set, created] = p.save_set(name, notes, values);
               action("param_set_saved", "parameter set '" + name + "' " +
                                             (created ? "created" : "saved") + ", " +
                                             std::to_string(values.size()) + " values");
               return json_response(r, created ? http::status::created : http::status::ok,
                                    set_json(set));
             });
  }

  void remove(const HttpRequest& req, const PathParams& params, Reply reply) {
    if (auto e = authorize_write(req, *o_.backend, "deleting a parameter set")) {
      return reply(failure_response(req, *e));
    }
    const std::string name = params.front().second;
    on_store(req, std::move(reply),
             [this, self = shared_from_this(), name](store::ParamStore& p, const HttpRequest& r) {
               if (!p.delete_set(name)) {
                 return json_error(r, http::status::not_found, "not_found", "name", no_set(name));
               }
               action("param_set_deleted", "parameter set '" + name + "' deleted");
               return json_response(r, http::status::ok, {{"deleted", name}});
             });
  }

  void load(const HttpRequest& req, const PathParams& params, Reply reply) {
    // It changes the robot's behaviour: the operator lease too, as PUT /api/params.
    if (auto refused = refuse_without_lease(req, *o_.backend, "loading a parameter set")) {
      return reply(std::move(*refused));
    }
    const std::string name = params.front().second;
    auto head = std::make_shared<HttpRequest>(req.method(), req.target(), req.version());
    head->keep_alive(req.keep_alive());
    const auto self = shared_from_this();
    const bool queued = o_.run_on_store && o_.run_on_store([self, head, reply,
                                                            name](store::SessionStore& s) {
      std::optional<store::ParamSetRecord> set;
      try {
        store::ParamStore p(s.database());
        set = p.find_set(name);
      } catch (const std::exception& e) {
        return reply(json_error(*head, http::status::internal_server_error, "store", "",
                                std::string("session store: ") + e.what()));
      }
      if (!set) {
        return reply(json_error(*head, http::status::not_found, "not_found", "name", no_set(name)));
      }
      self->apply(*head, set->values, "parameter set '" + name + "' loaded", "param_set_loaded",
                  {{"name", name}}, reply);
    });
    if (!queued) {
      reply(json_error(req, http::status::service_unavailable, "busy", "",
                       "the session store is busy (or shutting down); retry"));
    }
  }

  void reset(const HttpRequest& req, const PathParams&, Reply reply) {
    // It changes the robot's behaviour: the operator lease too, as PUT /api/params.
    if (auto refused = refuse_without_lease(req, *o_.backend, "resetting parameters")) {
      return reply(std::move(*refused));
    }
    Failure error;
    const auto body = parse_object(req, R"({"names"?: [parameter, ...]})", error);
    if (!body) return reply(failure_response(req, error));
    const controller::ParamSet defaults = o_.backend->param_defaults();
    store::ParamValues values;
    for (const auto& [key, value] : body->items()) {
      if (key != "names") {
        return reply(failure_response(
            req, {http::status::bad_request, "invalid", key,
                  "unknown field '" + key + "'; the body is {\"names\": [parameter, ...]}"}));
      }
    }
    if (body->contains("names")) {
      const json& names = (*body)["names"];
      if (!names.is_array() || names.empty()) {
        return reply(failure_response(
            req, {http::status::bad_request, "invalid", "names",
                  "names must be a non-empty array of parameter names (or leave it out: all)"}));
      }
      for (const json& n : names) {
        const auto id =
            n.is_string() ? controller::param_from_name(n.get<std::string>()) : std::nullopt;
        if (!id) {
          return reply(failure_response(
              req, {http::status::bad_request, "invalid", "names",
                    "not a parameter of this station: " + n.dump() + " (see GET /api/params)"}));
        }
        values.emplace(n.get<std::string>(), defaults[*id]);
      }
    } else {
      for (const controller::ParamInfo& info : controller::param_table())
        values.emplace(std::string(info.name), defaults[info.id]);
    }
    auto head = std::make_shared<HttpRequest>(req.method(), req.target(), req.version());
    head->keep_alive(req.keep_alive());
    apply(*head, values, std::to_string(values.size()) + " parameters reset to their defaults",
          "params_reset", json::object(), std::move(reply));
  }

  // Checks `values` against the live ones and sends them to the control thread as one update.
  void apply(const HttpRequest& head, const store::ParamValues& values, std::string what,
             std::string action_name, json extra, const Reply& reply) {
    const controller::ParamSet live = o_.backend->params();
    Failure error;
    const auto update = check_values(values, live, "", error);
    if (!update) return reply(failure_response(head, error));
    auto request = std::make_shared<HttpRequest>(head);
    o_.backend->submit_params(
        *update, rt::Actor::kOperator,
        [self = shared_from_this(), request, reply, live, update = *update, what = std::move(what),
         action_name = std::move(action_name), extra = std::move(extra)](const CommandOutcome& o) {
          const HttpRequest& r = *request;
          if (o.kind == CommandOutcome::Kind::kTimeout) {
            return reply(json_error(r, http::status::gateway_timeout, "timeout", "",
                                    "the control loop did not answer within 1 s"));
          }
          if (o.kind == CommandOutcome::Kind::kQueueFull) {
            return reply(json_error(r, http::status::service_unavailable, "busy", "",
                                    "command queue full; retry"));
          }
          if (o.result.status != controller::CommandStatus::kOk) {
            return reply(json_error(
                r,
                o.result.status == controller::CommandStatus::kRefused ? http::status::conflict
                                                                       : http::status::bad_request,
                o.result.status == controller::CommandStatus::kRefused ? "refused" : "invalid",
                std::string(o.result.field_view()), std::string(o.result.message_view())));
          }
          json changed = json::array();
          std::size_t unchanged = 0;
          for (const controller::ParamInfo& info : controller::param_table()) {
            const auto i = static_cast<std::size_t>(info.id);
            if (!update.given[i]) continue;
            if (update.values[info.id] == live[info.id]) {
              ++unchanged;
              continue;
            }
            changed.push_back(
                {{"name", info.name}, {"old", live[info.id]}, {"new", update.values[info.id]}});
          }
          self->action(action_name, what + " (" + std::to_string(changed.size()) + " changed)");
          json body = std::move(extra);
          body["changed"] = std::move(changed);
          body["unchanged"] = unchanged;
          reply(json_response(r, http::status::ok, body));
        });
  }

  void history(const HttpRequest& req, const PathParams& params, Reply reply) {
    const std::string name = params.front().second;
    if (!controller::param_from_name(name)) {
      return reply(json_error(req, http::status::not_found, "not_found", "name",
                              "unknown parameter '" + name + "' (see GET /api/params)"));
    }
    int limit = kDefaultHistory;
    if (const std::string text =
            query_value(std::string_view(req.target().data(), req.target().size()), "limit");
        !text.empty()) {
      char* end = nullptr;
      const long v = std::strtol(text.c_str(), &end, 10);
      if (end != text.c_str() + text.size() || v < 1 || v > kMaxHistory) {
        return reply(json_error(req, http::status::bad_request, "invalid", "limit",
                                "limit must be a whole number 1.." + std::to_string(kMaxHistory) +
                                    ", not '" + text + "'"));
      }
      limit = static_cast<int>(v);
    }
    on_store(req, std::move(reply), [name, limit](store::ParamStore& p, const HttpRequest& r) {
      json changes = json::array();
      for (const store::ParamHistoryEntry& e : p.history(name, limit)) {
        changes.push_back({{"session_id", e.session_id},
                           {"t", e.t_s},
                           {"at", e.at},
                           {"old_value", e.old_value ? json(*e.old_value) : json(nullptr)},
                           {"new_value", e.new_value ? json(*e.new_value) : json(nullptr)},
                           {"role", e.role}});
      }
      return json_response(r, http::status::ok, {{"name", name}, {"changes", std::move(changes)}});
    });
  }

  static std::string no_set(const std::string& name) {
    return "no parameter set named '" + name + "' (see GET /api/param-sets)";
  }

  ParamSetApiOptions o_;
};

}  // namespace

void add_param_set_routes(Router& router, ParamSetApiOptions options) {
  std::make_shared<Routes>(std::move(options))->add(router);
}

}  // namespace krhr::server
