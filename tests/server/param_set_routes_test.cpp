// Parameter sets over REST against the running simulated station (real control thread): saved
// from the live values or given ones, checked like single changes, loaded all-or-nothing,
// reset to the defaults, deleted; every write needs the operator token.
#include "server/api/param_set_routes.hpp"

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>

#include "server/api/session_routes.hpp"
#include "server/store/session_store.hpp"
#include "tests/server/live_station.hpp"
#include "tests/server/ws_test_client.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::test {
namespace {

using nlohmann::json;

class ParamSetRoutes : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = folder_.file("params.db");
    { store::SessionStore store(db_); }  // migrated
    server::SessionApiOptions options;
    options.db_path = db_;
    options.operator_token = kTestToken;
    api_ = std::make_unique<server::SessionApi>(std::move(options));
    live_ = std::make_unique<LiveStation>(server::ServerConfig{}, [this](server::StationServer& s) {
      api_->add_routes(s.router_for_setup());
      server::ParamSetApiOptions o;
      o.backend = &s.backend();
      o.run_on_store = api_->store_runner();
      o.on_operator_action = [this](std::string_view name, std::string_view) {
        const std::lock_guard lock(mutex_);
        actions_.emplace_back(name);
      };
      server::add_param_set_routes(s.router_for_setup(), std::move(o));
    });
    // Loading and resetting change the robot's behaviour: they need the operator lease, which
    // this client holds; every write presents its key.
    holder_ = std::make_unique<WsClient>(live_->port());
    ASSERT_EQ(holder_->connect(live_->operator_path()), 101);
    const auto hello = holder_->read_type("hello");
    ASSERT_TRUE(hello);
    lease_ = (*hello)["lease"].get<std::string>();
  }
  void TearDown() override {
    holder_.reset();
    live_.reset();
    api_.reset();
  }

  HttpResult get(const std::string& target) {
    return http_request(live_->port(), http::verb::get, target);
  }
  HttpResult send(http::verb verb, const std::string& target, const json& body = nullptr,
                  bool token = true, bool lease = true) {
    std::map<std::string, std::string> headers;
    if (token) headers["Authorization"] = std::string("Bearer ") + kTestToken;
    if (lease) headers["X-Krhr-Lease"] = lease_;
    return http_request(live_->port(), verb, target, body.is_null() ? "" : body.dump(), headers);
  }
  double live(const std::string& name) {
    for (const json& p : get("/api/params").json()) {
      if (p["name"] == name) return p["value"].get<double>();
    }
    ADD_FAILURE() << "no parameter " << name;
    return 0;
  }
  std::vector<std::string> actions() {
    const std::lock_guard lock(mutex_);
    return actions_;
  }

  store::test::TempFolder folder_;
  std::filesystem::path db_;
  std::unique_ptr<server::SessionApi> api_;
  std::unique_ptr<LiveStation> live_;
  std::unique_ptr<WsClient> holder_;
  std::string lease_;
  std::mutex mutex_;
  std::vector<std::string> actions_;
};

TEST_F(ParamSetRoutes, ASetIsSavedLoadedAllOrNothingResetAndDeleted) {
  const json empty = get("/api/param-sets").json();
  EXPECT_TRUE(empty["sets"].empty());
  EXPECT_EQ(empty["live"].size(), controller::kParamCount);
  EXPECT_EQ(empty["defaults"]["hold_stiffness"], 60.0);

  // Writes need the operator token.
  EXPECT_EQ(send(http::verb::put, "/api/param-sets/all", json::object(), false).status, 401);
  // No values: the live values of every parameter.
  const auto all = send(http::verb::put, "/api/param-sets/all", json::object());
  ASSERT_EQ(all.status, 201) << all.body;
  EXPECT_EQ(all.json()["values"].size(), controller::kParamCount);
  EXPECT_EQ(all.json()["values"]["hold_stiffness"], live("hold_stiffness"));

  // Given values (PUT on the collection, the name in the body): both margin levels move
  // together, which single changes in this order could not do (stop must stay below warn).
  const json firm = {
      {"name", "firm"},
      {"notes", "stiffer hold, higher margins"},
      {"values", {{"hold_stiffness", 80}, {"margin_warn", 0.4}, {"margin_stop", 0.35}}}};
  const auto saved = send(http::verb::put, "/api/param-sets", firm);
  ASSERT_EQ(saved.status, 201) << saved.body;
  EXPECT_EQ(saved.json()["notes"], "stiffer hold, higher margins");
  EXPECT_EQ(send(http::verb::put, "/api/param-sets", firm).status, 200) << "saved again: replaced";

  // Checked like single changes: a value out of range, an unknown name; nothing is saved.
  const auto bad =
      send(http::verb::put, "/api/param-sets/bad", {{"values", {{"hold_stiffness", 500}}}});
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.json()["field"], "values.hold_stiffness");
  EXPECT_NE(bad.json()["message"].get<std::string>().find("must be in"), std::string::npos);
  EXPECT_EQ(send(http::verb::put, "/api/param-sets/bad", {{"values", {{"nope", 1}}}}).status, 400);
  EXPECT_EQ(get("/api/param-sets/bad").status, 404);
  EXPECT_EQ(send(http::verb::put, "/api/param-sets/a%2Fb", json::object()).status, 400);
  EXPECT_EQ(get("/api/param-sets").json()["sets"].size(), 2u);

  // Loading needs the lease as well as the token (saving a set does not move the robot).
  const auto no_lease = send(http::verb::post, "/api/param-sets/firm/load", nullptr, true, false);
  EXPECT_EQ(no_lease.status, 409) << no_lease.body;
  EXPECT_EQ(no_lease.json()["error"], "not_operator");
  EXPECT_EQ(live("hold_stiffness"), 60.0) << "a refused load changes nothing";
  // Loading applies every value at once.
  const auto loaded = send(http::verb::post, "/api/param-sets/firm/load");
  ASSERT_EQ(loaded.status, 200) << loaded.body;
  EXPECT_EQ(loaded.json()["changed"].size(), 3u);
  EXPECT_EQ(live("hold_stiffness"), 80.0);
  EXPECT_EQ(live("margin_warn"), 0.4);
  EXPECT_EQ(live("margin_stop"), 0.35);
  EXPECT_EQ(send(http::verb::post, "/api/param-sets/firm/load").json()["changed"].size(), 0u);

  // A set that the live values make inconsistent is refused whole: nothing changes.
  ASSERT_EQ(send(http::verb::put, "/api/param-sets/low",
                 {{"values", {{"margin_warn", 0.36}, {"hold_damping", 0.5}}}})
                .status,
            201);
  ASSERT_EQ(send(http::verb::put, "/api/params/margin_stop", {{"value", 0.38}}).status, 200);
  const auto refused = send(http::verb::post, "/api/param-sets/low/load");
  EXPECT_EQ(refused.status, 400) << refused.body;
  EXPECT_EQ(refused.json()["field"], "margin_warn");
  EXPECT_NE(refused.json()["message"].get<std::string>().find("nothing was changed"),
            std::string::npos);
  EXPECT_EQ(live("hold_damping"), 0.25) << "no value of a refused set is applied";

  // Reset one, then all: back to the configured defaults.
  ASSERT_EQ(send(http::verb::post, "/api/params/reset", {{"names", {"margin_stop"}}}).status, 200);
  EXPECT_EQ(live("margin_stop"), 0.2);
  const auto reset = send(http::verb::post, "/api/params/reset");
  ASSERT_EQ(reset.status, 200) << reset.body;
  EXPECT_EQ(live("hold_stiffness"), 60.0);
  EXPECT_EQ(live("margin_warn"), 0.3);
  EXPECT_EQ(live("margin_stop"), 0.2);
  EXPECT_EQ(send(http::verb::post, "/api/params/reset", json::object(), false).status, 401);

  ASSERT_EQ(send(http::verb::delete_, "/api/param-sets/firm").status, 200);
  EXPECT_EQ(get("/api/param-sets/firm").status, 404);
  EXPECT_EQ(send(http::verb::post, "/api/param-sets/firm/load").status, 404);
  const auto names = actions();
  EXPECT_NE(std::find(names.begin(), names.end(), "param_set_loaded"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "params_reset"), names.end());
}

}  // namespace
}  // namespace krhr::test
