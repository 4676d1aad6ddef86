// Jog, teach and playback over the WebSocket, as the browser drives them: real clients over
// loopback, the simulated station in real time, programs in a real session database.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>
#include <vector>

#include "server/teach/program_rules.hpp"
#include "server/teach/store_program_repository.hpp"
#include "tests/server/json_schema_check.hpp"
#include "tests/server/live_station.hpp"
#include "tests/server/ws_test_client.hpp"

namespace krhr::server {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using test::WsClient;

std::filesystem::path fresh_db(const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("krhr_teach_" + name + "_" + std::to_string(::getpid()) + ".db");
  std::filesystem::remove(path);
  return path;
}

class Teach : public ::testing::Test {
 protected:
  Teach()
      : db_(fresh_db(::testing::UnitTest::GetInstance()->current_test_info()->name())),
        programs_(db_),
        live_(config()) {
    EXPECT_EQ(op_.connect(live_.operator_path()), 101);
    const auto hello = op_.read_type("hello");
    EXPECT_TRUE(hello);
    const auto program = op_.read_type("program");
    EXPECT_TRUE(program);
    if (program) {
      EXPECT_EQ(test::message_violation(*program), "") << program->dump();
    }
    wait_mode("hold");
  }
  ~Teach() override { std::filesystem::remove(db_); }
  ServerConfig config() {
    ServerConfig c;
    c.programs = &programs_;
    return c;
  }
  json command(const std::string& name, json args = json::object()) {
    const auto r = op_.command(next_id_++, name, std::move(args));
    EXPECT_TRUE(r) << name << ": no reply";
    return r ? *r : json{{"type", "none"}};
  }
  // Reads states until `mode` (sending heartbeats every 100 ms when `heartbeat`).
  json wait_mode(const std::string& mode, std::chrono::milliseconds timeout = 30s,
                 bool heartbeat = false) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    auto next_beat = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < deadline) {
      if (heartbeat && std::chrono::steady_clock::now() >= next_beat) {
        op_.send_text(json{{"type", "command"}, {"id", next_id_++}, {"name", "heartbeat"}}.dump());
        next_beat += 100ms;
      }
      const auto s = op_.read_type("state", 1s);
      if (s && (*s)["mode"] == mode && !(*s)["enabling"].get<bool>()) return *s;
    }
    ADD_FAILURE() << "mode " << mode << " not reached";
    return {};
  }
  // Jogs along `linear` for `seconds`, then lets go.
  void jog(const json& linear, double seconds) {
    EXPECT_EQ(command("jog", {{"linear", linear}})["type"], "ack");
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      op_.send_text(json{
          {"type", "command"}, {"id", next_id_++}, {"name", "jog"}, {"args", {{"linear", linear}}}}
                        .dump());
      (void)op_.read_type("state", 1s);
      std::this_thread::sleep_for(50ms);
    }
    // A stall of this client longer than the 300 ms deadman already stopped the jog (as it
    // must); then `stop` finds the robot in hold.
    const json stop = command("stop");
    if (stop["type"] != "ack") {
      EXPECT_EQ(stop["code"], "refused") << stop.dump();
    }
    wait_mode("hold");
  }
  // move_to_start, then play. Move-to-start is hold-to-run: a stall of this client beyond the
  // 300 ms deadman stops it short of the start, as it must; then it is held again, as an
  // operator would, and play tried again. Returns play's reply.
  json move_to_start_and_play() {
    json play;
    for (int attempt = 0; attempt < 5; ++attempt) {
      EXPECT_EQ(command("move_to_start")["type"], "ack");
      wait_mode("playback", 30s, true);
      wait_mode("hold", 60s, true);
      play = command("play");
      const bool short_of_start =
          play["type"] == "error" &&
          play["message"].get<std::string>().find("move_to_start") != std::string::npos;
      if (!short_of_start) return play;
    }
    return play;
  }

  std::filesystem::path db_;
  StoreProgramRepository programs_;
  test::LiveStation live_;
  WsClient op_{live_.port()};
  std::uint64_t next_id_ = 1;
};

TEST_F(Teach, RecordsPlaysSavesAndLoadsAProgram) {
  const json r0 = command("record_waypoint");
  ASSERT_EQ(r0["type"], "ack") << r0.dump();
  EXPECT_EQ(r0["index"], 0);
  const auto program = op_.read_type("program");
  ASSERT_TRUE(program);
  EXPECT_EQ((*program)["waypoints"].size(), 1u);
  EXPECT_FALSE((*program)["saved"]);

  jog({0.02, 0, 0}, 0.6);
  EXPECT_EQ(command("record_waypoint", {{"dwell", 0.2}})["index"], 1);
  jog({0, 0.02, 0.01}, 0.6);
  EXPECT_EQ(command("record_waypoint")["index"], 2);

  // At the last waypoint: play from the first is refused until the robot is back there.
  const json refused = command("play");
  ASSERT_EQ(refused["type"], "error") << refused.dump();
  EXPECT_EQ(refused["code"], "refused");
  EXPECT_NE(refused["message"].get<std::string>().find("move to the start"), std::string::npos)
      << refused.dump();

  const json play = move_to_start_and_play();
  ASSERT_EQ(play["type"], "ack") << play.dump();
  EXPECT_EQ(play["segments"], 2);
  const json s = wait_mode("playback", 30s);
  EXPECT_EQ(test::message_violation(s), "");
  wait_mode("hold", 60s);
  const auto st = op_.read_type("state");
  ASSERT_TRUE(st);
  EXPECT_EQ((*st)["playback"]["state"], "idle");

  const json saved = command("save_program", {{"name", "square"}});
  ASSERT_EQ(saved["type"], "ack") << saved.dump();
  EXPECT_GT(saved["program_id"].get<int>(), 0);
  ASSERT_EQ(command("new_program")["type"], "ack");
  ASSERT_EQ(command("load_program", {{"name", "square"}})["type"], "ack");
  const auto loaded = op_.read_type("program");
  ASSERT_TRUE(loaded);
  EXPECT_EQ((*loaded)["name"], "square");
  EXPECT_EQ((*loaded)["waypoints"].size(), 3u);
  EXPECT_EQ((*loaded)["waypoints"][1]["dwell"], 0.2);
  EXPECT_EQ(command("load_program", {{"name", "nope"}})["field"], "args.name");
}

// One set of program rules (issue 17): a program as long as they allow is one the planner plays;
// a longer one stored before the rules were one (REST took 1000) is refused when loaded,
// naming the limit, instead of loading and then never playing.
TEST_F(Teach, AProgramAsLongAsTheRulesAllowPlaysAndALongerStoredOneIsRefusedAtLoad) {
  const json s = wait_mode("hold");
  ASSERT_TRUE(s.contains("pose")) << s.dump();
  const auto points = [&](std::size_t n) {
    // A circle of 5 mm radius through the held pose, at the held orientation and opening.
    std::vector<store::Waypoint> out(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = 2 * M_PI * static_cast<double>(i) / static_cast<double>(n);
      store::Waypoint& w = out[i];
      for (int k = 0; k < 3; ++k)
        w.p_m[k] = s["pose"]["p"][k].get<double>();
      w.p_m[0] += 0.005 * (std::cos(a) - 1);
      w.p_m[1] += 0.005 * std::sin(a);
      for (int k = 0; k < 4; ++k)
        w.quat_wxyz[k] = s["pose"]["quat_wxyz"][k].get<double>();
      w.gripper_opening_m = s["gripper"]["opening"].get<double>();
    }
    return out;
  };
  const std::size_t most = program_rules::kMaxWaypoints;
  programs_.save("longest", points(most));
  programs_.save("too long", points(most + 1));

  ASSERT_EQ(command("load_program", {{"name", "longest"}})["type"], "ack");
  const json play = move_to_start_and_play();
  ASSERT_EQ(play["type"], "ack") << play.dump();
  EXPECT_EQ(play["segments"], static_cast<int>(most) - 1);
  wait_mode("playback", 30s);
  EXPECT_EQ(command("stop")["type"], "ack");
  wait_mode("hold");

  const json refused = command("load_program", {{"name", "too long"}});
  ASSERT_EQ(refused["type"], "error") << refused.dump();
  EXPECT_EQ(refused["code"], "refused");
  EXPECT_NE(refused["message"].get<std::string>().find("at most " + std::to_string(most)),
            std::string::npos)
      << refused.dump();
}

TEST_F(Teach, EditsWaypointsWithoutReteaching) {
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(command("record_waypoint", {{"speed", 0.01 * (i + 1)}})["type"], "ack")
        << command("record_waypoint").dump();
  ASSERT_EQ(command("move_waypoint", {{"from", 0}, {"to", 2}})["type"], "ack");
  ASSERT_EQ(command("update_waypoint", {{"index", 1}, {"dwell", 1.5}, {"speed", nullptr}})["type"],
            "ack");
  ASSERT_EQ(command("delete_waypoint", {{"index", 0}})["type"], "ack");
  json program;
  while (true) {
    const auto p = op_.read_type("program");
    ASSERT_TRUE(p);
    program = *p;
    if (program["waypoints"].size() == 2) break;
  }
  EXPECT_EQ(program["waypoints"][0]["dwell"], 1.5);
  EXPECT_TRUE(program["waypoints"][0]["speed"].is_null());
  EXPECT_DOUBLE_EQ(program["waypoints"][1]["speed"].get<double>(), 0.01);
  const json bad = command("delete_waypoint", {{"index", 5}});
  EXPECT_EQ(bad["field"], "args.index");
  EXPECT_EQ(bad["message"], "there is no waypoint 6 (index 5): the program has 2 (index 0..1)");
  const json both = command("update_waypoint", {{"index", 0}, {"blend", 0.01}});
  EXPECT_EQ(both["field"], "args.blend");
}

TEST_F(Teach, DroppingTheOperatorDuringJogStopsTheMotion) {
  WsClient viewer(live_.port());
  ASSERT_EQ(viewer.connect("/ws"), 101);
  ASSERT_EQ(command("jog", {{"linear", {0.02, 0, 0}}})["type"], "ack");
  wait_mode("jog", 30s);
  // The operator goes away while still "holding" the jog button.
  op_.close_socket();
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  std::string mode;
  while (std::chrono::steady_clock::now() < deadline && mode != "hold") {
    const auto s = viewer.read_type("state", 1s);
    if (s) mode = (*s)["mode"];
  }
  EXPECT_EQ(mode, "hold");
}

TEST_F(Teach, AViewerCannotTeach) {
  WsClient viewer(live_.port());
  ASSERT_EQ(viewer.connect("/ws"), 101);
  const auto r = viewer.command(1, "record_waypoint");
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["code"], "not_operator");
  const auto j = viewer.command(2, "jog", {{"linear", {0.01, 0, 0}}});
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["code"], "not_operator");
}

}  // namespace
}  // namespace krhr::server
