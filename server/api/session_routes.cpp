#include "server/api/session_routes.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <initializer_list>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "server/api/command_parser.hpp"
#include "server/api/json_depth.hpp"
#include "server/api/lease_gate.hpp"
#include "server/api/mcap_export_route.hpp"
#include "server/api/recorded_bodies.hpp"
#include "server/api/response_budget.hpp"
#include "server/api/rest_api.hpp"
#include "server/api/token.hpp"
#include "server/store/field_groups.hpp"
#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "server/teach/program_json.hpp"
#include "server/teach/program_rules.hpp"

namespace krhr::server {
namespace {

using nlohmann::json;

constexpr int kDefaultPerPage = 50;
constexpr int kMaxPerPage = 1000;
constexpr std::int64_t kDefaultMaxPoints = 2000;
constexpr std::int64_t kMinMaxPoints = 2;
constexpr std::int64_t kMaxMaxPoints = 100000;
constexpr std::size_t kMaxNotesBytes = 16 * 1024;
constexpr double kQuatNormTolerance = 1e-3;
constexpr std::size_t kJsonPieceBytes = 64 * 1024;  // pieces of a streamed JSON body

// A request that cannot be served as asked; answered with json_error().
struct RequestError {
  http::status status;
  std::string code;
  std::string field;
  std::string message;
};

RequestError invalid(std::string field, std::string message) {
  return {http::status::bad_request, "invalid", std::move(field), std::move(message)};
}

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

HttpResponse error_response(const HttpRequest& req, const RequestError& e) {
  HttpResponse res = json_error(req, e.status, e.code, e.field, e.message);
  if (e.status == http::status::unauthorized) res.set(http::field::www_authenticate, "Bearer");
  return res;
}

// What a queued job needs of its request to answer it: version and keep-alive.
HttpRequest head_of(const HttpRequest& req) {
  HttpRequest head{req.method(), req.target(), req.version()};
  head.keep_alive(req.keep_alive());
  return head;
}

// The answer to `work`, or to the error it throws.
template <typename Work>
AnyResponse answer(const HttpRequest& req, Work&& work) {
  try {
    return work();
  } catch (const RequestError& e) {
    return error_response(req, e);
  } catch (const store::BadRequestError& e) {
    return json_error(req, http::status::bad_request, "invalid", "", e.what());
  } catch (const store::NotFoundError& e) {
    return json_error(req, http::status::not_found, "not_found", "id", e.what());
  } catch (const store::ConflictError& e) {
    return json_error(req, http::status::conflict, "conflict", "", e.what());
  } catch (const std::exception& e) {
    return json_error(req, http::status::internal_server_error, "store", "",
                      std::string("session store: ") + e.what());
  }
}

// --- the request line ---

using QueryParams = std::vector<std::pair<std::string, std::string>>;

std::string joined(std::initializer_list<std::string_view> names) {
  std::string list;
  for (std::string_view n : names)
    list.append(list.empty() ? "" : ", ").append(n);
  return list;
}

// The query parameters of `req`; an unknown or repeated one is an error naming it.
QueryParams query_params(const HttpRequest& req, std::initializer_list<std::string_view> allowed) {
  const std::string_view target(req.target().data(), req.target().size());
  QueryParams out;
  const std::size_t q = target.find('?');
  if (q == std::string_view::npos) return out;
  std::string_view query = target.substr(q + 1);
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    if (!pair.empty()) {
      const std::size_t eq = pair.find('=');
      std::string key = percent_decode(pair.substr(0, eq), true);
      std::string value =
          eq == std::string_view::npos ? std::string() : percent_decode(pair.substr(eq + 1), true);
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        throw invalid(key, "unknown query parameter '" + key + "'" +
                               (allowed.size() == 0 ? std::string("; this route takes none")
                                                    : "; allowed: " + joined(allowed)));
      }
      for (const auto& [k, v] : out) {
        if (k == key) throw invalid(key, "query parameter '" + key + "' is given twice");
      }
      out.emplace_back(std::move(key), std::move(value));
    }
    if (amp == std::string_view::npos) break;
    query = query.substr(amp + 1);
  }
  return out;
}

// The value of `key`; nothing when absent or empty.
std::optional<std::string> param(const QueryParams& query, std::string_view key) {
  for (const auto& [k, v] : query) {
    if (k == key && !v.empty()) return v;
  }
  return std::nullopt;
}

std::int64_t parse_whole(const std::string& field, const std::string& text, std::int64_t min,
                         std::int64_t max) {
  const bool digits =
      !text.empty() && text.size() <= 19 &&
      std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  errno = 0;
  const long long value = digits ? std::strtoll(text.c_str(), nullptr, 10) : 0;
  if (!digits || errno != 0 || value < min || value > max) {
    throw invalid(field, field + " must be a whole number " + std::to_string(min) + ".." +
                             std::to_string(max) + ", not '" + text + "'");
  }
  return value;
}

std::int64_t path_id(const PathParams& params, std::string_view what) {
  const std::string& text = params.front().second;
  const bool digits =
      !text.empty() && text.size() <= 18 &&
      std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  const long long value = digits ? std::strtoll(text.c_str(), nullptr, 10) : 0;
  if (!digits || value < 1) {
    throw invalid("id",
                  "a " + std::string(what) + " id is a whole number >= 1, not '" + text + "'");
  }
  return value;
}

double parse_seconds(const std::string& field, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(value) || errno == ERANGE) {
    throw invalid(field, field + " must be a number of seconds since the session started, not '" +
                             text + "'");
  }
  return value;
}

struct TimeRange {
  double from = -std::numeric_limits<double>::infinity();
  double to = std::numeric_limits<double>::infinity();
};

TimeRange parse_range(const QueryParams& query) {
  TimeRange r;
  if (const auto from = param(query, "from")) r.from = parse_seconds("from", *from);
  if (const auto to = param(query, "to")) r.to = parse_seconds("to", *to);
  if (r.from > r.to) {
    throw invalid("from", "from = " + number_text(r.from) + " s is after to = " +
                              number_text(r.to) + " s; the range is from <= t <= to");
  }
  return r;
}

// session-3.csv, session-3_12.0-63.5s.csv, session-3_12.0-end.csv
std::string csv_file_name(std::int64_t id, const TimeRange& r) {
  std::string name = "session-" + std::to_string(id);
  const bool from = std::isfinite(r.from), to = std::isfinite(r.to);
  if (from || to) {
    char range[64];
    std::snprintf(range, sizeof range, "_%.1f-", from ? r.from : 0.0);
    name += range;
    if (to) {
      std::snprintf(range, sizeof range, "%.1fs", r.to);
      name += range;
    } else {
      name += "end";
    }
  }
  return name + ".csv";
}

std::string field_names() {
  std::string list;
  for (const store::FieldGroup& g : store::field_groups())
    list.append(list.empty() ? "" : ", ").append(g.name);
  return list;
}

// The field groups of `fields=a,b` (none = all), checked.
std::vector<std::string> parse_fields(const QueryParams& query) {
  std::vector<std::string> names;
  const auto text = param(query, "fields");
  if (!text) return names;
  std::string_view rest = *text;
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view name = rest.substr(0, comma);
    if (name.empty()) {
      throw invalid("fields", "fields is a comma-separated list of " + field_names() +
                                  " or single columns, without empty items, not '" + *text + "'");
    }
    names.emplace_back(name);
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  try {
    (void)store::resolve_columns(names);
  } catch (const store::BadRequestError& e) {
    throw invalid("fields", e.what());
  }
  return names;
}

bool includes_text_fields(const std::vector<std::string>& fields) {
  for (const store::FieldColumn* c : store::resolve_columns(fields)) {
    if (c->unit.empty()) return true;
  }
  return false;
}

// --- the body ---

json parse_body(const HttpRequest& req, std::string_view shape) {
  if (json_nesting_depth(req.body(), kMaxJsonDepth + 1) > kMaxJsonDepth) {
    throw RequestError{http::status::bad_request, "malformed", "", "JSON nested too deeply"};
  }
  json body = json::parse(req.body(), nullptr, false);
  if (body.is_discarded() || !body.is_object()) {
    throw RequestError{http::status::bad_request, "malformed", "",
                       "the body must be a JSON object " + std::string(shape)};
  }
  return body;
}

void only_keys(const json& object, const std::string& prefix,
               std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      throw invalid(prefix + key,
                    "unknown field '" + prefix + key + "'; allowed: " + joined(allowed));
    }
  }
}

void require_operator(const HttpRequest& req, const std::string& token, std::string_view what) {
  if (auto refusal = bearer_refusal(check_bearer(req, token), what)) {
    throw RequestError{refusal->status, std::move(refusal->code), "", std::move(refusal->message)};
  }
}

// --- programs ---

struct ProgramBody {
  std::string name;
  std::vector<store::Waypoint> waypoints;
};

double finite_number(const json& v, const std::string& field, std::string_view what) {
  if (!v.is_number()) throw invalid(field, field + " must be " + std::string(what));
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw invalid(field, field + " must be a finite number");
  return x;
}

template <std::size_t N>
std::array<double, N> finite_array(const json& v, const std::string& field, std::string_view what) {
  if (!v.is_array() || v.size() != N) {
    throw invalid(field, field + " must be " + std::string(what));
  }
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i)
    out[i] = finite_number(v[i], field + "[" + std::to_string(i) + "]", "a number");
  return out;
}

std::optional<double> optional_number(const json& w, const std::string& prefix, const char* key,
                                      std::string_view what) {
  if (!w.contains(key) || w[key].is_null()) return std::nullopt;
  return finite_number(w[key], prefix + key, what);
}

store::Waypoint parse_waypoint(const json& w, std::size_t index, const SessionApiOptions& o) {
  const std::string prefix = "waypoints[" + std::to_string(index) + "].";
  if (!w.is_object()) {
    throw invalid(prefix.substr(0, prefix.size() - 1),
                  "a waypoint is an object {\"p\", \"quat_wxyz\", \"gripper\", \"dwell\", "
                  "\"speed\", \"blend\"}");
  }
  only_keys(w, prefix, {"p", "quat_wxyz", "gripper", "dwell", "speed", "blend"});
  for (const char* key : {"p", "quat_wxyz", "gripper"}) {
    if (!w.contains(key)) throw invalid(prefix + key, prefix + key + " is required");
  }
  store::Waypoint out;
  out.p_m = finite_array<3>(w["p"], prefix + "p", "[x, y, z] in m");
  out.quat_wxyz = finite_array<4>(w["quat_wxyz"], prefix + "quat_wxyz", "[w, x, y, z]");
  double norm = 0;
  for (double c : out.quat_wxyz)
    norm += c * c;
  norm = std::sqrt(norm);
  if (!(std::abs(norm - 1.0) <= kQuatNormTolerance)) {
    throw invalid(prefix + "quat_wxyz",
                  prefix + "quat_wxyz must be a unit quaternion (norm 1 within " +
                      number_text(kQuatNormTolerance) + "), its norm is " + number_text(norm));
  }
  for (double& c : out.quat_wxyz)
    c /= norm;
  out.gripper_opening_m = finite_number(w["gripper"], prefix + "gripper", "an opening in m");
  if (out.gripper_opening_m < o.grip_min_m || out.gripper_opening_m > o.grip_max_m) {
    throw invalid(prefix + "gripper", prefix + "gripper " + number_text(out.gripper_opening_m) +
                                          " m is outside " + number_text(o.grip_min_m) + ".." +
                                          number_text(o.grip_max_m) + " m");
  }
  out.dwell_s = optional_number(w, prefix, "dwell", "a time in s").value_or(0.0);
  if (auto p = program_rules::dwell_problem(prefix + "dwell", out.dwell_s)) {
    throw invalid(prefix + "dwell", *p);
  }
  out.speed_m_s = optional_number(w, prefix, "speed", "a speed in m/s or null");
  if (auto p = program_rules::speed_problem(prefix + "speed", out.speed_m_s)) {
    throw invalid(prefix + "speed", *p);
  }
  out.blend_m = optional_number(w, prefix, "blend", "a radius in m or null");
  if (auto p = program_rules::blend_problem(prefix + "blend", out.blend_m)) {
    throw invalid(prefix + "blend", *p);
  }
  if (program_rules::dwells_and_blends(out.dwell_s, out.blend_m.value_or(0))) {
    throw invalid(prefix + "blend",
                  "a waypoint either blends (blend > 0) or dwells (dwell > 0), not both");
  }
  return out;
}

ProgramBody parse_program(const HttpRequest& req, const SessionApiOptions& o) {
  const json body = parse_body(req, "{\"name\": text, \"waypoints\": [...]}");
  only_keys(body, "", {"name", "waypoints"});
  ProgramBody p;
  if (!body.contains("name") || !body["name"].is_string()) {
    throw invalid("name", "name is required: a text of 1 to " +
                              std::to_string(program_rules::kMaxNameBytes) + " bytes");
  }
  p.name = body["name"].get<std::string>();
  if (auto problem = program_rules::name_problem("name", p.name)) throw invalid("name", *problem);
  if (!body.contains("waypoints") || !body["waypoints"].is_array()) {
    throw invalid("waypoints", "waypoints is required: an array of waypoints");
  }
  const json& points = body["waypoints"];
  if (auto problem = program_rules::waypoint_count_problem(points.size())) {
    throw invalid("waypoints", *problem);
  }
  for (std::size_t i = 0; i < points.size(); ++i)
    p.waypoints.push_back(parse_waypoint(points[i], i, o));
  return p;
}

json optional_json(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

json program_json(const store::Program& p) {
  json points = json::array();
  for (const store::Waypoint& w : p.waypoints)
    points.push_back(waypoint_json(w));  // as in the WebSocket `program` message
  return {{"id", p.id},
          {"name", p.name},
          {"created_at", p.created_at},
          {"updated_at", p.updated_at},
          {"waypoints", std::move(points)}};
}

// --- sessions ---

json optional_text(const std::optional<std::string>& v) {
  return v ? json(*v) : json(nullptr);
}

void put_summary(json& out, const store::SessionSummary& s) {
  out["id"] = s.id;
  out["started_at"] = s.started_at;
  out["ended_at"] = optional_text(s.ended_at);
  out["end_reason"] = s.end_reason ? json(store::to_string(*s.end_reason)) : json(nullptr);
  out["duration_s"] = s.duration_s;
  out["sample_count"] = s.sample_count;
  out["fault_count"] = s.fault_count;
  out["running"] = !s.end_reason.has_value();
}

json details_json(const store::SessionDetails& d) {
  json out = json::object();
  put_summary(out, d);
  out["software_version"] = d.software_version;
  json config = json::parse(d.config_json, nullptr, false);
  out["config"] = config.is_discarded() ? json(d.config_json) : std::move(config);
  out["notes"] = d.notes;
  out["host"] = d.host;
  out["sample_rate_hz"] = d.sample_rate_hz;
  out["log_hz"] = optional_json(d.log_hz);
  out["event_count"] = d.event_count;
  out["black_box_count"] = d.black_box_count;
  out["samples_lost"] = d.samples_lost;
  out["end_detail"] = d.end_detail;
  return out;
}

json event_json(const store::EventRecord& e) {
  return {{"id", e.id},
          {"t", e.t_s},
          {"kind", e.kind},
          {"code", e.code},
          {"detail", e.detail},
          {"name", e.name},
          {"text", e.text},
          {"role", e.role},
          {"old_value", optional_json(e.old_value)},
          {"new_value", optional_json(e.new_value)}};
}

json series_json(const store::SampleSeries& s, bool with_mode) {
  json columns = json::array();
  for (const store::SeriesColumn& c : s.columns)
    columns.push_back({{"name", c.name}, {"unit", c.unit}, {"values", c.values}});
  json out = {{"t", s.t},
              {"columns", std::move(columns)},
              {"source_rows", s.source_rows},
              {"decimated", s.decimated}};
  if (with_mode) out["mode"] = s.mode;
  return out;
}

}  // namespace

// --- the worker and the handlers ---

struct SessionApi::Impl : std::enable_shared_from_this<SessionApi::Impl> {
  using Job = std::function<void(store::SessionStore&)>;

  explicit Impl(SessionApiOptions o)
      : options(std::move(o)),
        store(options.db_path),
        budget(options.max_heavy_requests, options.max_heavy_bytes) {}

  // Queues a job for the worker; false when the queue is full or the API stopped.
  bool post(Job job) {
    {
      const std::lock_guard lock(mutex);
      if (stopping || jobs.size() >= options.max_queued) return false;
      jobs.push_back(std::move(job));
    }
    wake.notify_one();
    return true;
  }

  void run() {
    std::unique_lock lock(mutex);
    while (true) {
      wake.wait(lock, [this] { return stopping || !jobs.empty(); });
      if (stopping) return;
      Job job = std::move(jobs.front());
      jobs.pop_front();
      lock.unlock();
      try {
        job(store);
      } catch (...) {  // NOLINT(bugprone-empty-catch): each job answers its own errors
      }
      job = nullptr;
      lock.lock();
    }
  }

  void stop() {
    {
      const std::lock_guard lock(mutex);
      stopping = true;
    }
    wake.notify_all();
    if (worker.joinable()) worker.join();
    std::deque<Job> dropped;
    {
      const std::lock_guard lock(mutex);
      dropped.swap(jobs);
    }
  }

  void action(std::string_view name, const std::string& text) const {
    if (options.on_operator_action) options.on_operator_action(name, text);
  }

  // Answers `req` from the worker with what `work` returns (or throws).
  void serve(const HttpRequest& req, const Reply& reply,
             std::function<AnyResponse(store::SessionStore&, const HttpRequest&)> work) {
    auto head = std::make_shared<const HttpRequest>(head_of(req));
    const bool queued = post([head, reply, work = std::move(work)](store::SessionStore& s) {
      reply(answer(*head, [&] { return work(s, *head); }));
    });
    if (!queued) {
      reply(json_error(req, http::status::service_unavailable, "busy", "",
                       "the session store is busy (or shutting down); retry"));
    }
  }

  void list_sessions(const HttpRequest& req, const PathParams&, const Reply& reply) {
    const QueryParams query = query_params(req, {"page", "per_page"});
    const auto page_text = param(query, "page");
    const auto per_page_text = param(query, "per_page");
    const int page =
        page_text ? static_cast<int>(parse_whole("page", *page_text, 1, 1'000'000'000)) : 1;
    const int per_page =
        per_page_text ? static_cast<int>(parse_whole("per_page", *per_page_text, 1, kMaxPerPage))
                      : kDefaultPerPage;
    serve(req, reply, [page, per_page](store::SessionStore& s, const HttpRequest& head) {
      const store::SessionPage p = s.list_sessions(page, per_page);
      json sessions = json::array();
      for (const store::SessionSummary& summary : p.sessions) {
        json row = json::object();
        put_summary(row, summary);
        sessions.push_back(std::move(row));
      }
      return json_response(head, http::status::ok,
                           {{"sessions", std::move(sessions)},
                            {"total", p.total},
                            {"page", p.page},
                            {"per_page", p.per_page}});
    });
  }

  void get_session(const HttpRequest& req, const PathParams& params, const Reply& reply) {
    (void)query_params(req, {});
    const std::int64_t id = path_id(params, "session");
    serve(req, reply, [id](store::SessionStore& s, const HttpRequest& head) {
      return json_response(head, http::status::ok, details_json(s.session(id)));
    });
  }

  // The links of the recorded instant nearest before t, with the session's own geometry and
  // the recorded pose as the forward kinematics' seed (recorded_bodies.hpp).
  void get_bodies(const HttpRequest& req, const PathParams& params, const Reply& reply) {
    const QueryParams query = query_params(req, {"t"});
    const std::int64_t id = path_id(params, "session");
    const auto t_text = param(query, "t");
    if (!t_text) {
      throw invalid("t",
                    "t is required: the instant to draw, in seconds since the session started");
    }
    const double t = parse_seconds("t", *t_text);
    serve(req, reply, [id, t](store::SessionStore& s, const HttpRequest& head) {
      const store::SessionDetails details = s.session(id);
      const std::optional<rt::Sample> sample = s.sample_at(id, t);
      if (!sample) {
        throw RequestError{http::status::not_found, "not_found", "t",
                           "session " + std::to_string(id) + " has no samples"};
      }
      kin::Geometry geometry;
      try {
        geometry = recorded_geometry(details.config_json, id);
      } catch (const std::exception& e) {
        throw RequestError{http::status::unprocessable_entity, "no_geometry", "id", e.what()};
      }
      kin::KinematicsState state;
      const kin::KinStatus status = recorded_state(geometry, *sample, state);
      if (status != kin::KinStatus::kOk) {
        throw RequestError{http::status::unprocessable_entity, "no_solution", "t",
                           "the joints recorded at t = " + number_text(sample->t_s) +
                               " s have no forward kinematics solution with the session's "
                               "geometry: " +
                               std::string(kin::to_string(status))};
      }
      json body = kinematics_bodies_json(state);
      body["t"] = sample->t_s;
      body["seeded"] = !state.fk_cold_start;
      return json_response(head, http::status::ok, body);
    });
  }

  // A heavy request's slot in the budget, or the 503 that says it is exhausted.
  ResponseBudget::Ticket admit_heavy(const HttpRequest& req, const Reply& reply) {
    auto ticket = budget.admit();
    if (!ticket) reply(budget_exhausted(req));
    return ticket;
  }

  HttpResponse budget_exhausted(const HttpRequest& req) const {
    return json_error(req, http::status::service_unavailable, "busy", "",
                      "too many large responses are being served (at most " +
                          std::to_string(budget.max_requests()) + " requests and " +
                          std::to_string(budget.max_bytes() >> 20) +
                          " MiB at once, clients that do not read included); retry later");
  }

  // `body` streamed while it fits the budget, else 503; its send buffer (kernel memory) counts.
  AnyResponse budgeted(const HttpRequest& head, std::string body,
                       const ResponseBudget::Ticket& ticket) {
    const std::size_t socket = std::min(options.stream_send_buffer_bytes, body.size());
    if (!budget.reserve(ticket, body.size() + 2 * socket)) return budget_exhausted(head);
    return streamed_json(head, http::status::ok, std::move(body), ticket, kJsonPieceBytes, socket);
  }

  void get_events(const HttpRequest& req, const PathParams& params, const Reply& reply) {
    const QueryParams query = query_params(req, {"limit", "after"});
    const std::int64_t id = path_id(params, "session");
    const auto limit_text = param(query, "limit");
    const auto limit = static_cast<std::size_t>(
        limit_text ? parse_whole("limit", *limit_text, 1,
                                 static_cast<std::int64_t>(options.max_events_per_page))
                   : static_cast<std::int64_t>(options.max_events_per_page));
    std::optional<std::int64_t> after;
    if (const auto after_text = param(query, "after")) {
      after = parse_whole("after", *after_text, 1, std::numeric_limits<std::int64_t>::max() / 2);
    }
    auto ticket = admit_heavy(req, reply);
    if (!ticket) return;
    serve(req, reply,
          [this, id, after, limit, ticket](store::SessionStore& s, const HttpRequest& head) {
            const store::EventPage page = s.events_page(id, after, limit);
            json events = json::array();
            for (const store::EventRecord& e : page.events)
              events.push_back(event_json(e));
            const json body = {{"events", std::move(events)},
                               {"next", page.next ? json(*page.next) : json(nullptr)},
                               {"limit", limit}};
            return budgeted(head, body.dump(-1, ' ', false, json::error_handler_t::replace),
                            ticket);
          });
  }

  void get_samples(const HttpRequest& req, const PathParams& params, const Reply& reply) {
    const QueryParams query = query_params(req, {"from", "to", "fields", "max_points"});
    const std::int64_t id = path_id(params, "session");
    const TimeRange range = parse_range(query);
    std::vector<std::string> fields = parse_fields(query);
    const auto max_text = param(query, "max_points");
    const auto max_points = static_cast<std::size_t>(
        max_text ? parse_whole("max_points", *max_text, kMinMaxPoints, kMaxMaxPoints)
                 : kDefaultMaxPoints);
    const bool with_mode = includes_text_fields(fields);
    // Every row carries t and one number per column (the mode counts as one).
    std::size_t columns = 1 + (with_mode ? 1 : 0);
    for (const store::FieldColumn* c : store::resolve_columns(fields))
      columns += c->unit.empty() ? 0 : 1;  // groups and single columns alike; text is the mode
    auto ticket = admit_heavy(req, reply);
    if (!ticket) return;
    serve(req, reply,
          [this, id, range, fields = std::move(fields), max_points, with_mode, columns, ticket](
              store::SessionStore& s, const HttpRequest& head) {
            // Counted before anything is read: a response never holds more than its cap.
            const std::size_t rows = s.sample_rows(id, range.from, range.to, max_points);
            if (rows * columns > options.max_sample_values) {
              throw invalid("max_points",
                            std::to_string(rows) + " rows of " + std::to_string(columns) +
                                " numbers are more than the " +
                                std::to_string(options.max_sample_values) +
                                " one response may hold: ask for fewer points or fields (at "
                                "most " +
                                std::to_string(options.max_sample_values / columns) +
                                " points with these), a shorter range, or export.csv, which "
                                "streams any amount");
            }
            const store::SampleSeries series =
                s.samples(id, range.from, range.to, fields, max_points);
            return budgeted(
                head,
                series_json(series, with_mode).dump(-1, ' ', false, json::error_handler_t::replace),
                ticket);
          });
  }

  struct CsvExport {
    std::int64_t id = 0;
    TimeRange range;
    std::vector<std::string> fields;
    store::CsvExportCursor cursor;
    std::string header;  // the first piece, until sent
  };

  void export_csv(const HttpRequest& req, const PathParams& params, const Reply& reply) {
    const QueryParams query = query_params(req, {"from", "to", "fields"});
    auto state = std::make_shared<CsvExport>();
    state->id = path_id(params, "session");
    state->range = parse_range(query);
    state->fields = parse_fields(query);
    const std::size_t piece_bytes = options.csv_piece_bytes;
    const std::size_t socket = options.stream_send_buffer_bytes;
    // An export holds about one piece at a time, and the kernel its send buffer, for as long as
    // it streams.
    auto ticket = admit_heavy(req, reply);
    if (!ticket) return;
    if (!budget.reserve(ticket, piece_bytes + 2 * socket)) return reply(budget_exhausted(req));
    serve(req, reply,
          [self = shared_from_this(), state, piece_bytes, socket, ticket](
              store::SessionStore& s, const HttpRequest& head) -> AnyResponse {
            // The header first: a bad request or an unknown session is still a JSON error.
            (void)s.export_csv_chunk(state->id, state->range.from, state->range.to, state->fields,
                                     state->cursor, state->header, piece_bytes);
            const std::size_t rows = s.count_samples(state->id, state->range.from, state->range.to);
            StreamedResponse res;
            res.head = HttpResponse{http::status::ok, head.version()};
            res.head.set(http::field::server, "krhr/" KRHR_VERSION);
            res.head.set(http::field::content_type, "text/csv; charset=utf-8");
            res.head.set(http::field::content_disposition,
                         "attachment; filename=\"" + csv_file_name(state->id, state->range) + "\"");
            // For a progress bar: the body has this many lines after the header.
            res.head.set("X-Row-Count", std::to_string(rows));
            res.head.set(http::field::access_control_expose_headers, "X-Row-Count");
            res.head.set(http::field::cache_control, "no-store");
            res.head.keep_alive(head.keep_alive());
            res.send_buffer_bytes = socket;
            res.next = [self, state, piece_bytes, ticket](StreamedResponse::Piece piece) {
              if (!state->header.empty()) {
                std::string first = std::move(state->header);
                state->header.clear();
                return piece(std::move(first), true, true);
              }
              const bool queued = self->post([state, piece, piece_bytes](store::SessionStore& st) {
                std::string out;
                bool more = false;
                try {
                  more = st.export_csv_chunk(state->id, state->range.from, state->range.to,
                                             state->fields, state->cursor, out, piece_bytes);
                } catch (const std::exception&) {
                  return piece({}, false, false);
                }
                piece(std::move(out), more, true);
              });
              if (!queued) piece({}, false, false);
            };
            return res;
          });
  }

  void export_mcap(const HttpRequest& req, const PathParams& params, const Reply& reply) {
    const QueryParams query = query_params(req, {"from", "to", "fields"});
    const TimeRange range = parse_range(query);
    exporting::McapExportRequest request{path_id(params, "session"), range.from, range.to,
                                         parse_fields(query)};
    const std::size_t piece_bytes = options.csv_piece_bytes;
    const std::size_t socket = options.stream_send_buffer_bytes;
    // While it streams: one piece, the writer's open chunk (and its compressed copy) and the
    // kernel's send buffer.
    auto ticket = admit_heavy(req, reply);
    if (!ticket) return;
    const std::size_t chunk = exporting::default_mcap_options().chunk_bytes;
    if (!budget.reserve(ticket, piece_bytes + 2 * chunk + 2 * socket)) {
      return reply(budget_exhausted(req));
    }
    serve(req, reply,
          [self = shared_from_this(), request = std::move(request), piece_bytes, socket, ticket](
              store::SessionStore& s, const HttpRequest& head) mutable -> AnyResponse {
            AnyResponse res = begin_mcap_export(
                s, head, std::move(request),
                [self](StoreJob job) { return self->post(std::move(job)); }, piece_bytes);
            if (auto* streamed = std::get_if<StreamedResponse>(&res)) {
              streamed->send_buffer_bytes = socket;
              // The share is held until the body is sent or the connection ends.
              streamed->next = [next = std::move(streamed->next),
                                ticket](StreamedResponse::Piece piece) { next(std::move(piece)); };
            }
            return res;
          });
  }

  void patch_session(const HttpRequest& req, const PathParams& params, const Reply& reply) {
    (void)query_params(req, {});
    require_operator(req, options.operator_token, "changing a session's notes");
    const std::int64_t id = path_id(params, "session");
    const json body = parse_body(req, "{\"notes\": text}");
    only_keys(body, "", {"notes"});
    if (!body.contains("notes") || !body["notes"].is_string()) {
      throw invalid("notes", "notes is required: a text of at most " +
                                 std::to_string(kMaxNotesBytes) + " bytes");
    }
    std::string notes = body["notes"].get<std::string>();
    if (notes.size() > kMaxNotesBytes) {
      throw invalid("notes", "notes may have at most " + std::to_string(kMaxNotesBytes) +
                                 " bytes, not " + std::to_string(notes.size()));
    }
    serve(req, reply,
          [this, id, notes = std::move(notes)](store::SessionStore& s, const HttpRequest& head) {
            s.set_notes(id, notes);
            action("session_notes", "notes of session " + std::to_string(id) + " changed (" +
                                        std::to_string(notes.size()) + " bytes)");
            return json_response(head, http::status::ok, details_json(s.session(id)));
          });
  }

  void delete_session(const HttpRequest& req, const PathParams& params, const Reply& reply) {
    (void)query_params(req, {});
    require_operator(req, options.operator_token, "deleting a session");
    const std::int64_t id = path_id(params, "session");
    if (options.running_session == id) {
      throw RequestError{http::status::conflict, "conflict", "id",
                         "session " + std::to_string(id) +
                             " is being recorded by this station; it can be deleted once it "
                             "has ended"};
    }
    serve(req, reply, [this, id](store::SessionStore& s, const HttpRequest& head) {
      s.delete_session(id);
      action("delete_session", "session " + std::to_string(id) + " deleted");
      return json_response(head, http::status::ok, {{"deleted", id}});
    });
  }

  void list_programs(const HttpRequest& req, const PathParams&, const Reply& reply) {
    (void)query_params(req, {});
    serve(req, reply, [](store::SessionStore& s, const HttpRequest& head) {
      json programs = json::array();
      for (const store::ProgramSummary& p : s.list_programs()) {
        programs.push_back({{"id", p.id},
                            {"name", p.name},
                            {"created_at", p.created_at},
                            {"updated_at", p.updated_at},
                            {"waypoint_count", p.waypoint_count}});
      }
      return json_response(head, http::status::ok, {{"programs", std::move(programs)}});
    });
  }

  void get_program(const HttpRequest& req, const PathParams& params, const Reply& reply) {
    (void)query_params(req, {});
    const std::int64_t id = path_id(params, "program");
    serve(req, reply, [id](store::SessionStore& s, const HttpRequest& head) {
      return json_response(head, http::status::ok, program_json(s.load_program_by_id(id)));
    });
  }

  void post_program(const HttpRequest& req, const PathParams&, const Reply& reply) {
    (void)query_params(req, {});
    require_operator(req, options.operator_token, "saving a program");
    ProgramBody body = parse_program(req, options);
    serve(req, reply,
          [this, body = std::move(body)](store::SessionStore& s, const HttpRequest& head) {
            const std::int64_t id = s.create_program(body.name, body.waypoints);
            action("save_program", "program '" + body.name + "' (" + std::to_string(id) +
                                       ") created, " + std::to_string(body.waypoints.size()) +
                                       " waypoints");
            HttpResponse res =
                json_response(head, http::status::created, program_json(s.load_program_by_id(id)));
            res.set(http::field::location, "/api/programs/" + std::to_string(id));
            return res;
          });
  }

  void put_program(const HttpRequest& req, const PathParams& params, const Reply& reply) {
    (void)query_params(req, {});
    require_operator(req, options.operator_token, "saving a program");
    const std::int64_t id = path_id(params, "program");
    ProgramBody body = parse_program(req, options);
    serve(req, reply,
          [this, id, body = std::move(body)](store::SessionStore& s, const HttpRequest& head) {
            s.update_program(id, body.name, body.waypoints);
            action("save_program", "program '" + body.name + "' (" + std::to_string(id) +
                                       ") saved, " + std::to_string(body.waypoints.size()) +
                                       " waypoints");
            return json_response(head, http::status::ok, program_json(s.load_program_by_id(id)));
          });
  }

  void delete_program(const HttpRequest& req, const PathParams& params, const Reply& reply) {
    (void)query_params(req, {});
    require_operator(req, options.operator_token, "deleting a program");
    const std::int64_t id = path_id(params, "program");
    serve(req, reply, [this, id](store::SessionStore& s, const HttpRequest& head) {
      s.delete_program_by_id(id);
      action("delete_program", "program " + std::to_string(id) + " deleted");
      return json_response(head, http::status::ok, {{"deleted", id}});
    });
  }

  SessionApiOptions options;
  store::SessionStore store;  // the worker's only, once it runs
  ResponseBudget budget;

  std::mutex mutex;  // the queue below
  std::condition_variable wake;
  std::deque<Job> jobs;
  bool stopping = false;
  std::thread worker;
};

SessionApi::SessionApi(SessionApiOptions options)
    : impl_(std::make_shared<Impl>(std::move(options))) {
  impl_->worker = std::thread([impl = impl_.get()] { impl->run(); });
}

SessionApi::~SessionApi() {
  impl_->stop();
}

std::function<bool(SessionApi::StoreJob)> SessionApi::store_runner() const {
  // Shares ownership like the routes: safe to call after the SessionApi is gone (false).
  return [impl = impl_](StoreJob job) { return impl->post(std::move(job)); };
}

void SessionApi::add_routes(Router& router) {
  using Method = void (Impl::*)(const HttpRequest&, const PathParams&, const Reply&);
  const auto add = [&](http::verb verb, std::string pattern, Method method) {
    router.add(
        verb, std::move(pattern),
        [impl = impl_, method](const HttpRequest& req, const PathParams& params, Reply reply) {
          try {
            ((*impl).*method)(req, params, reply);
          } catch (const RequestError& e) {
            reply(error_response(req, e));
          } catch (const std::exception& e) {
            reply(json_error(req, http::status::internal_server_error, "internal", "", e.what()));
          }
        });
  };
  add(http::verb::get, "/api/sessions", &Impl::list_sessions);
  add(http::verb::get, "/api/sessions/{id}", &Impl::get_session);
  add(http::verb::patch, "/api/sessions/{id}", &Impl::patch_session);
  add(http::verb::delete_, "/api/sessions/{id}", &Impl::delete_session);
  add(http::verb::get, "/api/sessions/{id}/bodies", &Impl::get_bodies);
  add(http::verb::get, "/api/sessions/{id}/events", &Impl::get_events);
  add(http::verb::get, "/api/sessions/{id}/samples", &Impl::get_samples);
  add(http::verb::get, "/api/sessions/{id}/export.csv", &Impl::export_csv);
  add(http::verb::get, "/api/sessions/{id}/export.mcap", &Impl::export_mcap);
  add(http::verb::get, "/api/programs", &Impl::list_programs);
  add(http::verb::post, "/api/programs", &Impl::post_program);
  add(http::verb::get, "/api/programs/{id}", &Impl::get_program);
  add(http::verb::put, "/api/programs/{id}", &Impl::put_program);
  add(http::verb::delete_, "/api/programs/{id}", &Impl::delete_program);
}

}  // namespace krhr::server
