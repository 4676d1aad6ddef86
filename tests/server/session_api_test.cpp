// The session and program REST endpoints over real loopback connections, on a store prepared
// with known sessions (the station is built for the server but not run: no timing involved).
#include "server/api/session_routes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <sstream>

#include "control/config/robot_config.hpp"
#include "server/net/station_server.hpp"
#include "server/store/session_store.hpp"
#include "server/teach/program_rules.hpp"
#include "tests/server/recorded_sample.hpp"
#include "tests/server/ws_test_client.hpp"
#include "tests/station/station_fixture.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::test {
namespace {

using nlohmann::json;
constexpr const char* kToken = "session-api-test-token-0123456789";

std::vector<std::string> split(const std::string& text, char by) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, by))
    parts.push_back(part);
  if (!text.empty() && text.back() == by) parts.emplace_back();
  return parts;
}

double parse_double(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  EXPECT_EQ(end, text.c_str() + text.size()) << "not a number: '" << text << "'";
  return v;
}

rt::Event make_event(double t, rt::EventKind kind, const char* name, const char* text) {
  rt::Event e;
  e.t_s = t;
  e.kind = kind;
  e.set_name(name);
  e.set_text(text);
  return e;
}

json waypoint(double x, std::vector<double> quat = {1, 0, 0, 0}) {
  return {{"p", {x, 0.01, 0.3}}, {"quat_wxyz", quat}, {"gripper", 0.03},
          {"dwell", 0.5},        {"speed", nullptr},  {"blend", nullptr}};
}

class SessionApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = folder_.file("api.db");
    {
      store::SessionStore store(db_);
      old_id_ = store.begin_session("0.9", R"({"geometry":{"l1":0.1}})", 1000);
      samples_ = store::test::synthetic_samples(4000, 1000);
      samples_[1234].p_m[0] = 1000.0;  // a one-sample spike that every decimation must keep
      samples_[2345].p_m[1] = -1000.0;
      rt::Event change = make_event(1.0, rt::EventKind::kParamChange, "torque_limit", "N m");
      change.actor = rt::Actor::kOperator;  // as the control thread stamps an operator's command
      change.old_value = 1.0;
      change.new_value = 0.8;
      rt::Event fault = make_event(2.0, rt::EventKind::kFault, "", "margin at the stop level");
      fault.code = 12;
      store::test::write_session_data(
          db_, old_id_, samples_,
          {make_event(0.5, rt::EventKind::kModeChange, "guide", "hold -> guide"), change, fault});
      store.end_session(old_id_, store::EndReason::kStopped);
      faulted_id_ = store.begin_session("0.9", "{}", 1000);
      store.end_session(faulted_id_, store::EndReason::kFaultExit);
      running_id_ = store.begin_session("1.0", "{}", 1000);
    }
    station_ = std::make_unique<rt::Station>(default_sim_settings());
    server::ServerConfig config;
    config.port = 0;
    config.token = kToken;
    config.log = [](std::string_view) {};
    server_ = std::make_unique<server::StationServer>(*station_, std::move(config));
    server::SessionApiOptions options;
    options.db_path = db_;
    options.operator_token = kToken;
    options.running_session = running_id_;
    options.grip_min_m = 0.0;
    options.grip_max_m = 0.1;
    options.csv_piece_bytes = 16 * 1024;  // many pieces
    options.on_operator_action = [this](std::string_view name, std::string_view) {
      const std::lock_guard lock(actions_mutex_);
      actions_.emplace_back(name);
    };
    customize(options);
    api_ = std::make_unique<server::SessionApi>(std::move(options));
    api_->add_routes(server_->router_for_setup());
    server_->start();
  }

  virtual void customize(server::SessionApiOptions&) {}

  void TearDown() override {
    server_->stop();
    api_.reset();
    server_.reset();
    station_.reset();
  }

  HttpResult get(const std::string& target) {
    return http_request(server_->port(), http::verb::get, target);
  }
  HttpResult send(http::verb verb, const std::string& target, const std::string& body = "",
                  const char* token = kToken) {
    std::map<std::string, std::string> headers;
    if (token != nullptr) headers["Authorization"] = std::string("Bearer ") + token;
    return http_request(server_->port(), verb, target, body, headers);
  }
  std::vector<std::string> actions() {
    const std::lock_guard lock(actions_mutex_);
    return actions_;
  }
  std::string session_path(std::int64_t id, const std::string& rest = "") {
    return "/api/sessions/" + std::to_string(id) + rest;
  }

  // The body is the {"error", "field", "message"} of json_error() with this status and field.
  static void expect_error(const HttpResult& r, int status, const std::string& field,
                           const std::string& message_part = "") {
    EXPECT_EQ(r.status, status) << r.body;
    const json body = json::parse(r.body, nullptr, false);
    ASSERT_TRUE(body.is_object()) << r.body;
    EXPECT_TRUE(body["error"].is_string()) << r.body;
    EXPECT_EQ(body["field"], field) << r.body;
    EXPECT_NE(body["message"].get<std::string>().find(message_part), std::string::npos)
        << "message lacks '" << message_part << "': " << r.body;
  }

  store::test::TempFolder folder_;
  std::filesystem::path db_;
  std::vector<rt::Sample> samples_;
  std::int64_t old_id_ = 0, faulted_id_ = 0, running_id_ = 0;
  std::unique_ptr<rt::Station> station_;
  std::unique_ptr<server::StationServer> server_;
  std::unique_ptr<server::SessionApi> api_;
  std::mutex actions_mutex_;
  std::vector<std::string> actions_;
};

TEST_F(SessionApiTest, ListsTheSessionsNewestFirstInPages) {
  const auto all = get("/api/sessions");
  ASSERT_EQ(all.status, 200) << all.body;
  EXPECT_EQ(all.headers.at("Content-Type"), "application/json");
  const json list = all.json();
  EXPECT_EQ(list["total"], 3);
  EXPECT_EQ(list["page"], 1);
  ASSERT_EQ(list["sessions"].size(), 3u);
  const json& running = list["sessions"][0];
  EXPECT_EQ(running["id"], running_id_);
  EXPECT_TRUE(running["running"].get<bool>());
  EXPECT_TRUE(running["ended_at"].is_null());
  EXPECT_TRUE(running["end_reason"].is_null());
  EXPECT_EQ(list["sessions"][1]["end_reason"], "fault_exit");
  const json& old = list["sessions"][2];
  EXPECT_EQ(old["id"], old_id_);
  EXPECT_FALSE(old["running"].get<bool>());
  EXPECT_EQ(old["end_reason"], "stopped");
  EXPECT_EQ(old["sample_count"], 4000);
  EXPECT_EQ(old["fault_count"], 1);
  for (const char* key : {"started_at", "ended_at", "duration_s"})
    EXPECT_TRUE(old.contains(key)) << key;

  const json second = get("/api/sessions?page=2&per_page=2").json();
  EXPECT_EQ(second["per_page"], 2);
  ASSERT_EQ(second["sessions"].size(), 1u);
  EXPECT_EQ(second["sessions"][0]["id"], old_id_);
  EXPECT_TRUE(get("/api/sessions?page=9").json()["sessions"].empty());

  expect_error(get("/api/sessions?page=0"), 400, "page", "1..");
  expect_error(get("/api/sessions?per_page=1001"), 400, "per_page", "1..1000");
  expect_error(get("/api/sessions?per_page=ten"), 400, "per_page", "'ten'");
  expect_error(get("/api/sessions?sort=id"), 400, "sort", "allowed: page, per_page");
  EXPECT_EQ(http_request(server_->port(), http::verb::post, session_path(old_id_)).status, 405);
}

TEST_F(SessionApiTest, DetailsCarryTheConfigurationAsJsonAndTheCounts) {
  const auto r = get(session_path(old_id_));
  ASSERT_EQ(r.status, 200) << r.body;
  const json d = r.json();
  EXPECT_EQ(d["id"], old_id_);
  EXPECT_EQ(d["software_version"], "0.9");
  ASSERT_TRUE(d["config"].is_object()) << r.body;
  EXPECT_EQ(d["config"]["geometry"]["l1"], 0.1);
  EXPECT_EQ(d["notes"], "");
  EXPECT_EQ(d["sample_rate_hz"], 1000.0);
  EXPECT_EQ(d["log_hz"], 0.0);
  EXPECT_EQ(d["sample_count"], 4000);
  EXPECT_EQ(d["event_count"], 3);
  EXPECT_EQ(d["fault_count"], 1);
  EXPECT_EQ(d["black_box_count"], 1);
  EXPECT_EQ(d["end_reason"], "stopped");
  EXPECT_TRUE(get(session_path(running_id_)).json()["running"].get<bool>());

  expect_error(get(session_path(999)), 404, "id", "session 999 does not exist");
  expect_error(get("/api/sessions/abc"), 400, "id", "'abc'");
  expect_error(get("/api/sessions/0"), 400, "id", ">= 1");
}

TEST_F(SessionApiTest, EventsComeInTimeOrderWithWhoDidThem) {
  const auto r = get(session_path(old_id_, "/events"));
  ASSERT_EQ(r.status, 200) << r.body;
  const json events = r.json()["events"];
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0]["kind"], "mode_change");
  EXPECT_EQ(events[0]["name"], "guide");
  EXPECT_EQ(events[0]["text"], "hold -> guide");
  EXPECT_EQ(events[0]["role"], "system");
  EXPECT_EQ(events[0]["t"], 0.5);
  EXPECT_EQ(events[1]["kind"], "param_change");
  EXPECT_EQ(events[1]["name"], "torque_limit");
  EXPECT_EQ(events[1]["role"], "operator");
  EXPECT_EQ(events[1]["old_value"], 1.0);
  EXPECT_EQ(events[1]["new_value"], 0.8);
  EXPECT_EQ(events[2]["kind"], "fault");
  EXPECT_EQ(events[2]["code"], 12);
  for (const auto& e : events) {
    for (const char* key :
         {"id", "t", "kind", "code", "name", "text", "role", "old_value", "new_value"}) {
      EXPECT_TRUE(e.contains(key)) << key;
    }
  }
  EXPECT_TRUE(get(session_path(running_id_, "/events")).json()["events"].empty());
  expect_error(get(session_path(999, "/events")), 404, "id", "999");
}

TEST_F(SessionApiTest, EventsComeInPagesWithACursorInTimeOrder) {
  const json all = get(session_path(old_id_, "/events")).json();
  ASSERT_EQ(all["events"].size(), 3u);
  EXPECT_TRUE(all["next"].is_null()) << "everything fits the default page";
  EXPECT_EQ(all["limit"], 5000);
  std::vector<json> paged;
  std::string query = "/events?limit=2";
  for (int page = 0; page < 10; ++page) {
    const auto r = get(session_path(old_id_, query));
    ASSERT_EQ(r.status, 200) << r.body;
    const json body = r.json();
    EXPECT_LE(body["events"].size(), 2u);
    for (const auto& e : body["events"])
      paged.push_back(e);
    if (body["next"].is_null()) break;
    EXPECT_EQ(body["next"], body["events"].back()["id"]);
    query = "/events?limit=2&after=" + std::to_string(body["next"].get<std::int64_t>());
  }
  ASSERT_EQ(paged.size(), 3u);
  for (std::size_t i = 0; i < paged.size(); ++i)
    EXPECT_EQ(paged[i], all["events"][i]) << i;
  expect_error(get(session_path(old_id_, "/events?limit=0")), 400, "limit", "1..5000");
  expect_error(get(session_path(old_id_, "/events?limit=5001")), 400, "limit", "1..5000");
  expect_error(get(session_path(old_id_, "/events?after=999999")), 400, "",
               "not an event of session");
  expect_error(get(session_path(old_id_, "/events?page=2")), 400, "page", "allowed: limit, after");
}

TEST_F(SessionApiTest, LargeResponsesAreSentInPieces) {
  // 4000 rows of every column: about 4000 x 57 numbers = 228 000, under the 400 000 cap.
  const auto all = get(session_path(old_id_, "/samples?max_points=100000"));
  ASSERT_EQ(all.status, 200) << all.body.substr(0, 300);
  EXPECT_EQ(all.json()["t"].size(), 4000u);
  EXPECT_EQ(all.headers.at("Transfer-Encoding"), "chunked");
}

// The same store with a cap of 10 000 numbers per samples response.
class SessionApiCapTest : public SessionApiTest {
  void customize(server::SessionApiOptions& o) override { o.max_sample_values = 10000; }
};

TEST_F(SessionApiCapTest, ASamplesResponseHoldsAtMostItsCapAndSaysWhatFits) {
  // The numbers of one row of every field, counted in a response small enough to fit: t, each
  // column, and the mode.
  const json two = get(session_path(old_id_, "/samples?max_points=2")).json();
  const std::size_t per_row = 1 + two["columns"].size() + (two.contains("mode") ? 1 : 0);
  ASSERT_GT(per_row, 40u);
  // 4000 rows of them: refused before the rows are read, saying how many points fit.
  expect_error(get(session_path(old_id_, "/samples?max_points=100000")), 400, "max_points",
               "4000 rows of " + std::to_string(per_row) +
                   " numbers are more than the 10000 one response may hold: ask for fewer points "
                   "or fields (at most " +
                   std::to_string(10000 / per_row) + " points with these)");
  // 2000 points of p (and t): 8000 numbers.
  const auto fits = get(session_path(old_id_, "/samples?fields=p&max_points=2000"));
  ASSERT_EQ(fits.status, 200) << fits.body.substr(0, 300);
  EXPECT_LE(fits.json()["t"].size(), 2000u);
  // A short range needs few rows whatever max_points says.
  EXPECT_EQ(get(session_path(old_id_, "/samples?from=1&to=1.05&max_points=100000")).status, 200);
  // Single columns count one number each, beside whole groups: 2000 x (t + 3 + 1) = 10000 fits.
  const auto single = get(session_path(old_id_, "/samples?fields=p,theta_4&max_points=2000"));
  ASSERT_EQ(single.status, 200) << single.body.substr(0, 300);
  EXPECT_EQ(single.json()["columns"].size(), 4u);
  EXPECT_EQ(single.json()["columns"][3]["name"], "theta_4");
  expect_error(get(session_path(old_id_, "/samples?fields=p,theta_4,theta_5&max_points=2000")), 400,
               "max_points", "2000 rows of 6 numbers");
}

TEST_F(SessionApiTest, SamplesAtFullRateAreTheStoredValues) {
  const auto r = get(session_path(old_id_, "/samples?fields=p,gripper&max_points=100000"));
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 300);
  const json s = r.json();
  EXPECT_EQ(s["source_rows"], 4000);
  EXPECT_FALSE(s["decimated"].get<bool>());
  EXPECT_FALSE(s.contains("mode"));
  ASSERT_EQ(s["t"].size(), 4000u);
  ASSERT_EQ(s["columns"].size(), 5u);
  EXPECT_EQ(s["columns"][0]["name"], "p_x");
  EXPECT_EQ(s["columns"][0]["unit"], "m");
  EXPECT_EQ(s["columns"][3]["name"], "gripper_opening");
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    ASSERT_EQ(s["t"][i].get<double>(), samples_[i].t_s);
    ASSERT_EQ(s["columns"][1]["values"][i].get<double>(), samples_[i].p_m[1]);
    ASSERT_EQ(s["columns"][4]["values"][i].get<double>(), samples_[i].gripper_offset_m);
  }
  // A time range, and every column by default (with the modes).
  const json part = get(session_path(old_id_, "/samples?from=1&to=1.0095")).json();
  ASSERT_EQ(part["t"].size(), 10u);
  EXPECT_EQ(part["t"][0], 1.0);
  EXPECT_EQ(part["columns"].size(), store::kValueColumns.size());
  ASSERT_EQ(part["mode"].size(), 10u);
  EXPECT_EQ(part["mode"][0], "guide");  // seq 1000: even
  EXPECT_EQ(part["mode"][1], "hold");
}

TEST_F(SessionApiTest, DecimationKeepsTheMinimumAndMaximumOfEveryBucket) {
  const std::size_t max_points = 100;
  const auto r =
      get(session_path(old_id_, "/samples?fields=p,mode&max_points=" + std::to_string(max_points)));
  ASSERT_EQ(r.status, 200) << r.body;
  const json s = r.json();
  EXPECT_TRUE(s["decimated"].get<bool>());
  EXPECT_EQ(s["source_rows"], 4000);
  const std::size_t n = s["t"].size();
  EXPECT_LE(n, max_points);
  EXPECT_GE(n, max_points - 2);
  EXPECT_EQ(s["mode"].size(), n);

  // The buckets as the decimator cuts them: [t_first, t_last] in max_points / 2 intervals.
  const std::size_t buckets = max_points / 2;
  const double t0 = samples_.front().t_s;
  const double width = (samples_.back().t_s - t0) / static_cast<double>(buckets);
  const auto bucket_of = [&](double t) {
    const double b = std::floor((t - t0) / width);
    return b <= 0 ? std::size_t{0} : std::min(buckets - 1, static_cast<std::size_t>(b));
  };
  for (std::size_t c = 0; c < 3; ++c) {
    std::vector<double> lo(buckets, std::numeric_limits<double>::infinity());
    std::vector<double> hi(buckets, -std::numeric_limits<double>::infinity());
    for (const rt::Sample& x : samples_) {
      const std::size_t b = bucket_of(x.t_s);
      lo[b] = std::min(lo[b], x.p_m[c]);
      hi[b] = std::max(hi[b], x.p_m[c]);
    }
    std::vector<std::vector<double>> kept(buckets);
    for (std::size_t i = 0; i < n; ++i) {
      kept[bucket_of(s["t"][i].get<double>())].push_back(
          s["columns"][c]["values"][i].get<double>());
    }
    for (std::size_t b = 0; b < buckets; ++b) {
      const auto& k = kept[b];
      EXPECT_NE(std::find(k.begin(), k.end(), lo[b]), k.end()) << "column " << c << " bucket " << b;
      EXPECT_NE(std::find(k.begin(), k.end(), hi[b]), k.end()) << "column " << c << " bucket " << b;
    }
  }
  const json& px = s["columns"][0]["values"];
  const json& py = s["columns"][1]["values"];
  EXPECT_NE(std::find(px.begin(), px.end(), json(1000.0)), px.end()) << "the spike survives";
  EXPECT_NE(std::find(py.begin(), py.end(), json(-1000.0)), py.end()) << "the dip survives";
}

TEST_F(SessionApiTest, BadSampleRequestsNameWhatIsWrongAndWhatIsAllowed) {
  const auto samples = [&](const std::string& query) {
    return get(session_path(old_id_, "/samples?" + query));
  };
  expect_error(samples("from=2&to=1"), 400, "from", "after to = 1 s");
  expect_error(samples("from=abc"), 400, "from", "'abc'");
  expect_error(samples("to=inf"), 400, "to", "number of seconds");
  expect_error(samples("to=1e999"), 400, "to", "number of seconds");
  expect_error(samples("fields=p,bogus"), 400, "fields",
               "unknown field 'bogus'; allowed: the groups p, q, theta");
  expect_error(samples("fields=p,,q"), 400, "fields", "empty");
  expect_error(samples("max_points=1"), 400, "max_points", "2..100000");
  expect_error(samples("max_points=100001"), 400, "max_points", "2..100000");
  expect_error(samples("max_points=2.5"), 400, "max_points", "whole number");
  expect_error(samples("step=3"), 400, "step", "allowed: from, to, fields, max_points");
  expect_error(samples("from=1&from=2"), 400, "from", "twice");
  expect_error(get(session_path(999, "/samples")), 404, "id", "999");
  // An empty range is no error.
  const json none = samples("from=100&to=200").json();
  EXPECT_EQ(none["source_rows"], 0);
  EXPECT_TRUE(none["t"].empty());
}

TEST_F(SessionApiTest, BodiesOfARecordedInstantComeFromTheSessionsOwnGeometryAndPose) {
  // A session recorded with another geometry than the live station's (the default one).
  const kin::Geometry recorded = kin::general_geometry();
  std::vector<rt::Sample> samples;
  for (int k = 0; k < 3; ++k) {
    bool solved = false;
    samples.push_back(recorded_sample(
        recorded, pose_near_home(recorded, {0.01 * k, -0.005 * k, 0.01}, 0.1 * k, {0, 1, 1}),
        0.5 * k, solved));
    ASSERT_TRUE(solved) << k;
  }
  std::int64_t id = 0;
  {
    store::SessionStore store(db_);
    id = store.begin_session("1.0", json{{"geometry", config::geometry_to_json(recorded)}}.dump(),
                             1000);
    store::test::write_session_data(db_, id, samples);
    store.end_session(id, store::EndReason::kStopped);
  }

  const HttpResult r = get(session_path(id, "/bodies?t=0.7"));
  ASSERT_EQ(r.status, 200) << r.body;
  const json body = r.json();
  EXPECT_DOUBLE_EQ(body["t"].get<double>(), 0.5) << "the last sample at or before t";
  EXPECT_TRUE(body["seeded"].get<bool>());
  EXPECT_TRUE(body["valid"].get<bool>());
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(body["pose"]["p"][k].get<double>(), samples[1].p_m[k], 1e-9);
    const json& leg = body["bodies"]["legs"][k];
    const auto at = [&](const char* name) {
      return kin::Vector3d(leg[name][0].get<double>(), leg[name][1].get<double>(),
                           leg[name][2].get<double>());
    };
    EXPECT_NEAR((at("E") - at("O")).norm(), recorded.l2, 1e-9);
    EXPECT_NEAR((at("r") - at("E")).norm(), recorded.l3, 1e-9);
  }

  expect_error(get(session_path(old_id_, "/bodies?t=1")), 422, "id", "geometry");
  expect_error(get(session_path(faulted_id_, "/bodies?t=0")), 404, "t", "no samples");
  expect_error(get(session_path(999, "/bodies?t=0")), 404, "id");
  expect_error(get(session_path(id, "/bodies")), 400, "t", "t is required");
  expect_error(get(session_path(id, "/bodies?t=soon")), 400, "t", "number of seconds");
  expect_error(get(session_path(id, "/bodies?t=1&theta=0")), 400, "theta", "allowed: t");
}

TEST_F(SessionApiTest, CsvExportIsStreamedWithUnitsAndRoundTripsEveryNumberExactly) {
  const auto r = get(session_path(old_id_, "/export.csv"));
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 300);
  EXPECT_EQ(r.headers.at("Content-Type"), "text/csv; charset=utf-8");
  EXPECT_EQ(r.headers.at("Content-Disposition"),
            "attachment; filename=\"session-" + std::to_string(old_id_) + ".csv\"");
  EXPECT_EQ(r.headers.at("Transfer-Encoding"), "chunked");
  EXPECT_EQ(r.headers.count("Content-Length"), 0u);
  EXPECT_EQ(r.headers.at("X-Row-Count"), std::to_string(samples_.size())) << "for a progress bar";
  ASSERT_EQ(r.body.back(), '\n');
  const auto lines = split(r.body.substr(0, r.body.size() - 1), '\n');
  ASSERT_EQ(lines.size(), 1 + samples_.size());
  const auto header = split(lines[0], ',');
  ASSERT_EQ(header.size(), 1 + store::kValueColumns.size() + 1);
  EXPECT_EQ(header[0], "t [s]");
  EXPECT_EQ(header[1], "p_x [m]");
  EXPECT_EQ(header[4], "q_w [1]");
  EXPECT_EQ(header.back(), "mode");
  // Columns in field-group order: p, q, theta, theta_dot, torque, gripper, beta, margins,
  // timing, mode. Check every number of the sample columns that the fixture varies.
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const auto cells = split(lines[1 + i], ',');
    ASSERT_EQ(cells.size(), header.size()) << lines[1 + i];
    const rt::Sample& x = samples_[i];
    ASSERT_EQ(parse_double(cells[0]), x.t_s);
    for (std::size_t k = 0; k < 3; ++k)
      ASSERT_EQ(parse_double(cells[1 + k]), x.p_m[k]) << "row " << i;
    for (std::size_t k = 0; k < 4; ++k)
      ASSERT_EQ(parse_double(cells[4 + k]), x.quat_wxyz[k]) << "row " << i;
    for (std::size_t k = 0; k < 9; ++k) {
      ASSERT_EQ(parse_double(cells[8 + k]), x.theta_rad[k]) << "row " << i;
      ASSERT_EQ(parse_double(cells[17 + k]), x.theta_dot_rad_s[k]) << "row " << i;
      ASSERT_EQ(parse_double(cells[26 + k]), x.torque_Nm[k]) << "row " << i;
    }
    ASSERT_EQ(parse_double(cells[35]), x.gripper_opening_m);
    ASSERT_EQ(parse_double(cells[cells.size() - 2]), x.compute_us);
    ASSERT_EQ(cells.back(), controller::to_string(x.mode));
  }

  const auto part = get(session_path(old_id_, "/export.csv?from=0.5&to=0.6&fields=mode,gripper"));
  ASSERT_EQ(part.status, 200);
  const auto part_lines = split(part.body.substr(0, part.body.size() - 1), '\n');
  ASSERT_EQ(part_lines.size(), 1u + 101);
  EXPECT_EQ(part_lines[0], "t [s],mode,gripper_opening [m],gripper_offset [m]");
  EXPECT_EQ(split(part_lines[1], ',')[0], "0.5");
  // The file is named after the session and the range.
  EXPECT_EQ(part.headers.at("Content-Disposition"),
            "attachment; filename=\"session-" + std::to_string(old_id_) + "_0.5-0.6s.csv\"");
  EXPECT_EQ(part.headers.at("X-Row-Count"), "101");
  const auto from_only = get(session_path(old_id_, "/export.csv?from=3.25&fields=p"));
  EXPECT_EQ(from_only.headers.at("Content-Disposition"),
            "attachment; filename=\"session-" + std::to_string(old_id_) + "_3.2-end.csv\"");
  // Single columns may be chosen beside groups, in the order given.
  const auto cols = get(session_path(old_id_, "/export.csv?from=1&to=1&fields=theta_4,mode,p_z"));
  ASSERT_EQ(cols.status, 200) << cols.body;
  const auto col_lines = split(cols.body.substr(0, cols.body.size() - 1), '\n');
  ASSERT_EQ(col_lines.size(), 2u);
  EXPECT_EQ(col_lines[0], "t [s],theta_4 [rad],mode,p_z [m]");
  const auto cells = split(col_lines[1], ',');
  EXPECT_EQ(parse_double(cells[1]), samples_[1000].theta_rad[3]);
  EXPECT_EQ(parse_double(cells[3]), samples_[1000].p_m[2]);

  expect_error(get(session_path(999, "/export.csv")), 404, "id", "999");
  expect_error(get(session_path(old_id_, "/export.csv?fields=nope")), 400, "fields", "nope");
  expect_error(get(session_path(old_id_, "/export.csv?max_points=3")), 400, "max_points",
               "allowed: from, to, fields");
  // The connection serves other requests in between and afterwards.
  EXPECT_EQ(get("/api/sessions").status, 200);
}

TEST_F(SessionApiTest, NotesNeedTheOperatorTokenAndAreValidated) {
  const std::string body = R"({"notes":"gripper slipped at 2 s"})";
  const auto none = send(http::verb::patch, session_path(old_id_), body, nullptr);
  expect_error(none, 401, "", "Bearer");
  EXPECT_EQ(none.headers.at("WWW-Authenticate"), "Bearer");
  expect_error(send(http::verb::patch, session_path(old_id_), body, "wrong"), 403, "",
               "not the operator token");
  EXPECT_EQ(get(session_path(old_id_)).json()["notes"], "");

  const auto ok = send(http::verb::patch, session_path(old_id_), body);
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_EQ(ok.json()["notes"], "gripper slipped at 2 s");
  EXPECT_EQ(get(session_path(old_id_)).json()["notes"], "gripper slipped at 2 s");

  expect_error(send(http::verb::patch, session_path(old_id_), "not json"), 400, "", "JSON object");
  expect_error(send(http::verb::patch, session_path(old_id_), R"({"notes":5})"), 400, "notes",
               "text");
  expect_error(send(http::verb::patch, session_path(old_id_), R"({"notes":"x","end":1})"), 400,
               "end", "allowed: notes");
  expect_error(send(http::verb::patch, session_path(999), body), 404, "id", "999");
  EXPECT_EQ(actions(), std::vector<std::string>{"session_notes"});
}

TEST_F(SessionApiTest, DeletingRefusesTheRunningSessionAndRemovesAnEndedOneWhole) {
  expect_error(send(http::verb::delete_, session_path(old_id_), "", nullptr), 401, "", "Bearer");
  expect_error(send(http::verb::delete_, session_path(running_id_)), 409, "id",
               "being recorded by this station");
  EXPECT_EQ(get(session_path(running_id_)).status, 200);

  const auto r = send(http::verb::delete_, session_path(old_id_));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.json()["deleted"], old_id_);
  expect_error(get(session_path(old_id_)), 404, "id", "does not exist");
  expect_error(send(http::verb::delete_, session_path(old_id_)), 404, "id", "does not exist");
  store::SessionStore check(db_);
  EXPECT_EQ(check.database().query_int("SELECT COUNT(*) FROM samples"), 0);
  EXPECT_EQ(check.database().query_int("SELECT COUNT(*) FROM events"), 0);
  EXPECT_EQ(check.database().query_int("SELECT COUNT(*) FROM black_box_samples"), 0);
  EXPECT_EQ(get("/api/sessions").json()["total"], 2);
  EXPECT_EQ(actions(), std::vector<std::string>{"delete_session"});
}

TEST_F(SessionApiTest, ProgramsAreCreatedReadReplacedAndDeleted) {
  EXPECT_TRUE(get("/api/programs").json()["programs"].empty());
  json body = {{"name", "square"},
               {"waypoints", {waypoint(0.01, {1.0005, 0, 0, 0}), waypoint(0.05)}}};
  body["waypoints"][1]["dwell"] = 0;
  body["waypoints"][1]["speed"] = 0.04;
  body["waypoints"][1]["blend"] = 0.01;
  expect_error(send(http::verb::post, "/api/programs", body.dump(), nullptr), 401, "", "Bearer");
  expect_error(send(http::verb::post, "/api/programs", body.dump(), "nope"), 403, "", "operator");

  const auto created = send(http::verb::post, "/api/programs", body.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const json program = created.json();
  const std::int64_t id = program["id"];
  EXPECT_EQ(created.headers.at("Location"), "/api/programs/" + std::to_string(id));
  EXPECT_EQ(program["name"], "square");
  ASSERT_EQ(program["waypoints"].size(), 2u);
  EXPECT_EQ(program["waypoints"][0]["quat_wxyz"], json({1.0, 0.0, 0.0, 0.0})) << "normalised";
  EXPECT_EQ(program["waypoints"][0]["p"], json({0.01, 0.01, 0.3}));
  EXPECT_EQ(program["waypoints"][0]["dwell"], 0.5);
  EXPECT_TRUE(program["waypoints"][0]["speed"].is_null());
  EXPECT_TRUE(program["waypoints"][0]["blend"].is_null());
  EXPECT_EQ(program["waypoints"][1]["speed"], 0.04);
  EXPECT_EQ(program["waypoints"][1]["blend"], 0.01);
  EXPECT_EQ(get("/api/programs/" + std::to_string(id)).json(), program);
  const json list = get("/api/programs").json()["programs"];
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0]["waypoint_count"], 2);
  EXPECT_EQ(list[0]["name"], "square");

  expect_error(send(http::verb::post, "/api/programs", body.dump()), 409, "", "exists already");

  const json replacement = {{"name", "line"}, {"waypoints", {waypoint(0.02)}}};
  const auto replaced =
      send(http::verb::put, "/api/programs/" + std::to_string(id), replacement.dump());
  ASSERT_EQ(replaced.status, 200) << replaced.body;
  EXPECT_EQ(replaced.json()["name"], "line");
  EXPECT_EQ(replaced.json()["waypoints"].size(), 1u);
  EXPECT_EQ(get("/api/programs/" + std::to_string(id)).json()["name"], "line");
  expect_error(send(http::verb::put, "/api/programs/999", replacement.dump()), 404, "id", "999");

  const auto deleted = send(http::verb::delete_, "/api/programs/" + std::to_string(id));
  ASSERT_EQ(deleted.status, 200) << deleted.body;
  expect_error(get("/api/programs/" + std::to_string(id)), 404, "id", "does not exist");
  expect_error(get("/api/programs/x"), 400, "id", "'x'");
  EXPECT_EQ(actions(),
            (std::vector<std::string>{"save_program", "save_program", "delete_program"}));
}

TEST_F(SessionApiTest, InvalidProgramsAreRefusedNamingTheField) {
  const auto refused = [&](json w, const std::string& field, const std::string& part) {
    const json body = {{"name", "p"}, {"waypoints", {waypoint(0.0), std::move(w)}}};
    expect_error(send(http::verb::post, "/api/programs", body.dump()), 400, field, part);
  };
  json w = waypoint(0.01, {1, 1, 0, 0});
  refused(w, "waypoints[1].quat_wxyz", "unit quaternion");
  w = waypoint(0.01, {1, 0, 0});
  refused(w, "waypoints[1].quat_wxyz", "[w, x, y, z]");
  w = waypoint(0.01);
  w["speed"] = 0;
  refused(w, "waypoints[1].speed", "> 0 m/s");
  w = waypoint(0.01);
  w["dwell"] = -1;
  refused(w, "waypoints[1].dwell", ">= 0 s");
  w = waypoint(0.01);
  w["blend"] = -0.01;
  refused(w, "waypoints[1].blend", ">= 0 m");
  w = waypoint(0.01);
  w["speed"] = 1.5;
  refused(w, "waypoints[1].speed", "<= 1 m/s");
  w = waypoint(0.01);
  w["dwell"] = 7200;
  refused(w, "waypoints[1].dwell", "<= 3600 s");
  w = waypoint(0.01);
  w["dwell"] = 0;
  w["blend"] = 0.6;
  refused(w, "waypoints[1].blend", "<= 0.5 m");
  w = waypoint(0.01);
  w["blend"] = 0.01;  // with dwell 0.5
  refused(w, "waypoints[1].blend", "not both");
  w = waypoint(0.01);
  w["gripper"] = 0.5;
  refused(w, "waypoints[1].gripper", "outside 0..0.1 m");
  w = waypoint(0.01);
  w["gripper"] = "wide";
  refused(w, "waypoints[1].gripper", "an opening in m");
  w = waypoint(0.01);
  w.erase("p");
  refused(w, "waypoints[1].p", "required");
  w = waypoint(0.01);
  w["p"] = {0.0, true, 0.3};
  refused(w, "waypoints[1].p[1]", "a number");
  w = waypoint(0.01);
  w["speeed"] = 1;
  refused(w, "waypoints[1].speeed", "allowed: p, quat_wxyz, gripper, dwell, speed, blend");
  refused(json::array(), "waypoints[1]", "object");

  const auto program = [&](const std::string& body, const std::string& field,
                           const std::string& part) {
    expect_error(send(http::verb::post, "/api/programs", body), 400, field, part);
  };
  program(R"({"waypoints":[]})", "name", "required");
  program(R"({"name":"","waypoints":[]})", "name", "1 to 64 bytes");
  program(R"({"name":"p","waypoints":{}})", "waypoints", "array");
  program(R"({"name":"a\u0007b","waypoints":[]})", "name", "control characters");
  // The planner's capacity, as the WebSocket editor has it: what is saved can be played.
  json too_long = {{"name", "long"}, {"waypoints", json::array()}};
  for (std::size_t i = 0; i <= server::program_rules::kMaxWaypoints; ++i) {
    too_long["waypoints"].push_back(waypoint(0.001 * static_cast<double>(i % 10)));
  }
  program(too_long.dump(), "waypoints",
          "at most " + std::to_string(server::program_rules::kMaxWaypoints) + " waypoints");
  program(R"({"name":"p","waypoints":[],"speed":1})", "speed", "allowed: name, waypoints");
  program("[1,2]", "", "JSON object");
  program(std::string(200, '[') + std::string(200, ']'), "", "nested");
  EXPECT_TRUE(get("/api/programs").json()["programs"].empty()) << "nothing was saved";
  EXPECT_TRUE(actions().empty());
}

}  // namespace
}  // namespace krhr::test
