#include "tests/fuzz/rest_env.hpp"

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <variant>

#include "control/config/robot_config.hpp"
#include "server/api/api_backend.hpp"
#include "server/api/kinematics_routes.hpp"
#include "server/api/rest_api.hpp"
#include "server/api/router.hpp"
#include "server/api/session_routes.hpp"
#include "server/store/session_store.hpp"
#include "tests/fuzz/harness.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::fuzz {
namespace {

namespace http = boost::beast::http;
using namespace std::chrono_literals;

// The control thread's side: the defaults, and every command accepted.
class FakeBackend final : public server::ApiBackend {
 public:
  [[nodiscard]] rt::StateSnapshot latest_state() const override { return {}; }
  [[nodiscard]] controller::ParamSet params() const override {
    return controller::default_params();
  }
  [[nodiscard]] server::ServerCounters counters() const override { return {}; }
  [[nodiscard]] nlohmann::json clients_json() const override { return nlohmann::json::array(); }
  [[nodiscard]] bool simulated() const override { return true; }
  [[nodiscard]] controller::ParamSet param_defaults() const override {
    return controller::default_params();
  }
  [[nodiscard]] std::optional<store::StoreHealth> store_health() const override {
    return std::nullopt;
  }
  [[nodiscard]] std::string_view operator_token() const override { return kRestToken; }
  [[nodiscard]] bool is_operator_token(std::string_view bearer) const override {
    return bearer == kRestToken;
  }
  // Any non-empty lease key is the lease: the fuzzer reaches the handlers behind the gate.
  [[nodiscard]] bool lease_key_valid(std::string_view key,
                                     std::optional<server::LeaseHolder>& holder) const override {
    holder.reset();
    return !key.empty();
  }
  void submit(controller::Command command, server::CommandDone done) override {
    server::CommandOutcome outcome;
    outcome.result.id = command.id;
    done(outcome);
  }
  void submit_params(controller::ParamUpdate update, rt::Actor, server::CommandDone done) override {
    server::CommandOutcome outcome;
    outcome.result.id = update.id;
    done(outcome);
  }
};

// Waits for a reply that may come from the API's worker thread, and for the pieces of a
// streamed body.
class Waiter {
 public:
  void reply(server::AnyResponse response) {
    const std::lock_guard lock(mutex_);
    check(!response_, "a request answered twice");
    response_ = std::move(response);
    changed_.notify_all();
  }
  void piece(std::string text, bool more, bool ok) {
    const std::lock_guard lock(mutex_);
    body_ += text;
    more_ = more && ok;
    ok_ = ok;
    ++pieces_;
    changed_.notify_all();
  }
  server::AnyResponse wait_reply() {
    std::unique_lock lock(mutex_);
    check(changed_.wait_for(lock, 30s, [&] { return response_.has_value(); }),
          "no answer within 30 s");
    return *response_;
  }
  // Requests pieces until the last; returns whether the body ended normally.
  bool drain(const server::StreamedResponse& streamed, std::string& body) {
    for (int asked = 1;; ++asked) {
      streamed.next([this](std::string text, bool more, bool ok) { piece(text, more, ok); });
      std::unique_lock lock(mutex_);
      check(changed_.wait_for(lock, 30s, [&] { return pieces_ == asked; }), "no piece within 30 s");
      check(body_.size() < (64u << 20), "a streamed body above 64 MB");
      if (!more_) {
        body = body_;
        return ok_;
      }
    }
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<server::AnyResponse> response_;
  std::string body_;
  bool more_ = true;
  bool ok_ = true;
  int pieces_ = 0;
};

RestAnswer answer_of(const server::HttpResponse& res) {
  RestAnswer a;
  a.status = static_cast<int>(res.result_int());
  for (const auto& f : res)
    a.headers[std::string(f.name_string())] = std::string(f.value());
  a.body = res.body();
  return a;
}

kin::Geometry robot_geometry() {
  return config::load_robot_config(std::filesystem::path(KRHR_SOURCE_DIR) / "config/robot.json")
      .geometry;
}

rt::Event event(double t, rt::EventKind kind, const char* name, const char* text) {
  rt::Event e;
  e.t_s = t;
  e.kind = kind;
  e.set_name(name);
  e.set_text(text);
  return e;
}

// Two ended sessions with samples and events, a running one, a program.
void seed(const std::filesystem::path& db) {
  store::SessionStore s(db);
  const std::int64_t first = s.begin_session("0.1.0", R"({"geometry":{}})", 1000);
  rt::Event fault = event(1.5, rt::EventKind::kFault, "", "margin at the stop level");
  fault.code = 12;
  store::test::write_session_data(
      db, first, store::test::synthetic_samples(600, 250),
      {event(0.5, rt::EventKind::kModeChange, "guide", "hold -> guide"), fault});
  s.end_session(first, store::EndReason::kFaultExit);
  const std::int64_t second = s.begin_session("0.1.0", "{}", 1000);
  store::test::write_session_data(db, second, store::test::synthetic_samples(200, 250));
  s.end_session(second, store::EndReason::kStopped);
  (void)s.begin_session("0.1.0", "{}", 1000);  // running: 3
  store::Waypoint w;
  w.p_m = {0.0, 0.01, 0.3};
  w.gripper_opening_m = 0.03;
  std::vector<store::Waypoint> points{w, w};
  points[1].p_m[0] = 0.02;
  (void)s.save_program("seeded", points);
}

}  // namespace

struct RestEnv::Routes {
  explicit Routes(const std::filesystem::path& db) : api(options(db)) {
    server::add_rest_routes(router, backend);
    api.add_routes(router);
    server::add_kinematics_routes(router, geometry);
  }
  static server::SessionApiOptions options(const std::filesystem::path& db) {
    server::SessionApiOptions o;
    o.db_path = db;
    o.operator_token = kRestToken;
    o.running_session = 3;
    o.grip_min_m = 0.0;
    o.grip_max_m = 0.08;
    o.csv_piece_bytes = 8 * 1024;
    return o;
  }

  FakeBackend backend;
  kin::Geometry geometry = robot_geometry();
  server::Router router;
  server::SessionApi api;
};

RestEnv::RestEnv() {
  std::string pattern = (std::filesystem::temp_directory_path() / "krhr-fuzz-XXXXXX").string();
  check(mkdtemp(pattern.data()) != nullptr, "mkdtemp failed");
  folder_ = pattern;
  pristine_db_ = folder_ / "seeded.db";
  db_ = folder_ / "api.db";
  seed(pristine_db_);
  reset();
}

RestEnv::~RestEnv() {
  routes_.reset();
  std::error_code ec;
  std::filesystem::remove_all(folder_, ec);
}

void RestEnv::reset() {
  routes_.reset();
  for (const char* suffix : {"", "-wal", "-shm"})
    std::filesystem::remove(db_.string() + suffix);
  std::filesystem::copy_file(pristine_db_, db_);
  routes_ = std::make_unique<Routes>(db_);
}

std::optional<RestAnswer> RestEnv::request(const http::request<http::string_body>& req) {
  const std::string_view target(req.target().data(), req.target().size());
  const std::string_view path = server::target_path(target);
  const server::Router::Result route = routes_->router.find(req.method(), path);
  if (route.match == server::Router::Match::kWrongMethod) {
    RestAnswer a;
    a.status = 405;
    a.headers["Allow"] = route.allow;
    return a;
  }
  if (route.match == server::Router::Match::kNoPath) return std::nullopt;
  Waiter waiter;
  (*route.handler)(req, route.params,
                   [&waiter](server::AnyResponse response) { waiter.reply(std::move(response)); });
  const server::AnyResponse response = waiter.wait_reply();
  if (const auto* plain = std::get_if<server::HttpResponse>(&response)) return answer_of(*plain);
  const auto& streamed = std::get<server::StreamedResponse>(response);
  RestAnswer a = answer_of(streamed.head);
  a.streamed = true;
  std::string body;
  check(waiter.drain(streamed, body), "a streamed body aborted");
  a.body = std::move(body);
  return a;
}

RestEnv& rest_env() {
  static RestEnv env;
  return env;
}

}  // namespace krhr::fuzz
