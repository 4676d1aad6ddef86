// Faults an operator can rehearse (issue 16), through the binary: every kind injected into
// `krhr --sim`, some by `--sim-fault SPEC` at start and some by the WebSocket command
// `sim_fault`; each ends in its fault code and text, the damped stop and a black box, all in
// the session database. Bad specs, real drives and viewers are refused with a reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "server/store/sample_series.hpp"
#include "server/store/session_store.hpp"
#include "tests/app/app_test_station.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::app {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using test::KrhrChild;

struct Kind {
  const char* spec;
  bool by_command;  // sim_fault over the WebSocket, else --sim-fault at start
  int code;
  const char* text;  // the fault's text contains it
  // The robot comes to rest in the damped stop. Not when a joint loses its torque: the robot
  // has no brakes and the platform sinks along that joint onto the hard stops (README).
  bool comes_to_rest;
};

const Kind kKinds[] = {
    {"drive:can1:2:emcy@2.5", false, 30,
     "joint th_22 (motor 5), EMCY 0x2310 continuous overcurrent", false},
    {"silent:can0:3@2.5", false, 31, "joint th_13 (motor 3)", false},
    {"busoff:can2@2.5", false, 32, "can2 is bus-off", false},
    {"encoder_noise:can2:1", true, 14, "motor 7 (leg 3, joint 1)", true},
    {"torque_saturation", true, 20, "motor 2 (leg 1, joint 2)", false},
};

// The running session's id, once the station lists it.
std::int64_t running_session(unsigned short port) {
  std::int64_t id = -1;
  (void)test::eventually(
      [&] {
        const auto r = test::api_get(port, "/api/sessions");
        if (r.status != 200) return false;
        const json list = r.json();
        for (const auto& s : list["sessions"]) {
          if (s["running"].get<bool>()) id = s["id"].get<std::int64_t>();
        }
        return id >= 0;
      },
      30s);
  return id;
}

// The session's events over REST (what the Review page reads).
json events_of(unsigned short port, std::int64_t session) {
  const auto r = test::api_get(port, "/api/sessions/" + std::to_string(session) + "/events");
  return r.status == 200 ? r.json()["events"] : json::array();
}

void rehearse(const Kind& kind, const std::filesystem::path& folder) {
  SCOPED_TRACE(kind.spec);
  const auto db = folder / "rehearsal.db";
  std::vector<std::string> more;
  if (!kind.by_command) more = {"--sim-fault", kind.spec};
  KrhrChild station(test::sim_args(db, more), folder, "rehearsal");
  const auto port = station.port(60s);
  ASSERT_TRUE(port) << station.out() << station.err();
  const std::int64_t session = running_session(*port);
  ASSERT_GE(session, 0);
  if (!kind.by_command) {
    EXPECT_NE(station.out().find("krhr: simulation: will inject"), std::string::npos)
        << station.out();
  }

  // In hold first (the simulation's start mode), for 2 s.
  ASSERT_TRUE(test::eventually(
      [&] {
        const auto r = test::api_get(*port, "/api/status");
        if (r.status != 200) return false;
        const json status = r.json();
        // Held for 2 s: a whole black box of hold before the fault.
        return status["mode"] == "hold" && status["t"].get<double>() > 2.0;
      },
      30s))
      << station.out() << station.err();

  if (kind.by_command) {
    krhr::test::WsClient viewer(*port);
    ASSERT_EQ(viewer.connect("/ws"), 101);
    const auto refused = viewer.command(1, "sim_fault", {{"spec", kind.spec}});
    ASSERT_TRUE(refused);
    EXPECT_EQ((*refused)["type"], "error") << refused->dump();
    EXPECT_EQ((*refused)["code"], "not_operator") << refused->dump();

    krhr::test::WsClient op(*port);
    ASSERT_EQ(op.connect(std::string("/ws?token=") + test::kAppToken), 101);
    const auto lease = op.command(1, "take_control");
    ASSERT_TRUE(lease && (*lease)["type"] == "ack") << (lease ? lease->dump() : "no answer");
    const auto bad = op.command(2, "sim_fault", {{"spec", "busoff:can7"}});
    ASSERT_TRUE(bad);
    EXPECT_EQ((*bad)["type"], "error");
    EXPECT_EQ((*bad)["field"], "args.spec");
    const std::string message = (*bad)["message"];
    EXPECT_NE(message.find("unknown bus 'can7' (buses: can0, can1, can2)"), std::string::npos)
        << message;
    EXPECT_NE(message.find("torque_saturation[:<bus>:<node>][@t]"), std::string::npos) << message;
    const auto ack = op.command(3, "sim_fault", {{"spec", kind.spec}});
    ASSERT_TRUE(ack);
    ASSERT_EQ((*ack)["type"], "ack") << ack->dump();
    EXPECT_EQ((*ack)["simulation"], true);
    EXPECT_NE((*ack)["fault"].get<std::string>().find("on can"), std::string::npos) << ack->dump();
  }

  // The fault, as the station logged it.
  json fault;
  ASSERT_TRUE(test::eventually(
      [&] {
        const json events = events_of(*port, session);
        for (const auto& e : events) {
          if (e["kind"] == "fault") fault = e;
        }
        return !fault.is_null();
      },
      30s))
      << events_of(*port, session).dump(1);
  const double t_fault = fault["t"];
  // Let the damped stop run for 3 s of session time (a stalled machine pauses the simulation
  // with the loop), then stop the station.
  EXPECT_TRUE(test::eventually(
      [&] {
        const auto r = test::api_get(*port, "/api/status");
        return r.status == 200 && r.json()["t"].get<double>() > t_fault + 3.0;
      },
      120s));
  station.signal(SIGTERM);
  const auto code = station.wait(60s);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 0) << station.err();

  store::SessionStore store(db);
  const auto events = store.events(session);
  const store::EventRecord* injected = nullptr;
  const store::EventRecord* stored_fault = nullptr;
  for (const auto& e : events) {
    if (e.kind == "operator_action" && e.name == "sim_fault" && injected == nullptr) injected = &e;
    if (e.kind == "fault" && stored_fault == nullptr) stored_fault = &e;
  }
  ASSERT_NE(injected, nullptr);
  EXPECT_EQ(injected->text.rfind("simulation: injected ", 0), 0u) << injected->text;
  EXPECT_EQ(injected->role, kind.by_command ? "operator" : "system");
  ASSERT_NE(stored_fault, nullptr);
  EXPECT_EQ(stored_fault->code, kind.code) << stored_fault->text;
  EXPECT_NE(stored_fault->text.find(kind.text), std::string::npos) << stored_fault->text;
  EXPECT_LE(injected->t_s, stored_fault->t_s);
  EXPECT_LT(stored_fault->t_s - injected->t_s, 1.0) << "detected within a second";
  if (!kind.by_command) {
    // At the first cycle at or after 2.5 s (later only when the loop skipped periods).
    EXPECT_GE(injected->t_s, 2.5 - 1e-9);
    EXPECT_LT(injected->t_s, 3.0);
  }

  const auto boxes = store.black_boxes(session);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].fault_code, kind.code);
  EXPECT_NEAR(boxes[0].t_fault_s, t_fault, 1e-6);
  const auto box = store.black_box_samples(boxes[0].id);
  ASSERT_FALSE(box.empty());
  // The 2 s of session time before the fault at full rate (every cycle the loop ran: 2001 at
  // 1 kHz; fewer only for periods a stalled machine skipped), the last one in fault.
  EXPECT_NEAR(box.front().t_s, t_fault - 2.0, 0.05);
  EXPECT_NEAR(box.back().t_s, t_fault, 1e-6);
  EXPECT_GT(box.size(), 1000u);
  EXPECT_LE(box.size(), 2001u);
  EXPECT_EQ(box.back().mode, controller::Mode::kFault);
  EXPECT_EQ(box.front().mode, controller::Mode::kHold);

  // After the fault: the damped stop, in fault until the station stopped (samples at 250 Hz).
  const std::vector<std::string> fields = {"mode", "theta_dot", "torque"};
  const store::SampleSeries after =
      store.samples(session, t_fault + 0.01, std::numeric_limits<double>::infinity(), fields, 0);
  ASSERT_GT(after.t.size(), 100u);
  double largest_torque = 0, fastest_last = 0;
  const double t_end = after.t.back();
  std::size_t in_fault = 0;
  for (std::size_t i = 0; i < after.t.size(); ++i) {
    const bool stopping = after.mode[i] == "fault";
    in_fault += stopping ? 1 : 0;
    for (const auto& column : after.columns) {
      const double v = std::abs(column.values[i]);
      if (column.name.starts_with("torque_") && stopping)
        largest_torque = std::max(largest_torque, v);
      if (column.name.starts_with("theta_dot_") && stopping && after.t[i] > t_end - 0.5)
        fastest_last = std::max(fastest_last, v);
    }
  }
  EXPECT_GT(in_fault, after.t.size() * 8 / 10);  // then shutdown disables the drives
  EXPECT_LE(largest_torque, 1.0 + 1e-9);         // the stop's own limit (stop_torque_limit_Nm)
  std::printf(
      "%-24s fault %d at t = %.3f s (%.3f s after the injection): %s; black box %zu rows; "
      "fastest joint in the last 0.5 s in fault %.3f rad/s\n",
      kind.spec, kind.code, t_fault, stored_fault->t_s - injected->t_s, stored_fault->text.c_str(),
      box.size(), fastest_last);
  if (kind.comes_to_rest) {
    EXPECT_LT(fastest_last, 0.05);
  }
}

TEST(SimFaultRehearsal, EveryKindEndsInItsFaultWithADampedStopAndABlackBox) {
  for (const Kind& kind : kKinds) {
    store::test::TempFolder folder;
    rehearse(kind, folder.path());
  }
}

TEST(SimFaultRehearsal, ABadSpecOrRealDrivesAreRefusedAtStartWithExitCode2) {
  store::test::TempFolder folder;
  KrhrChild bad(test::sim_args(folder.file("bad.db"), {"--sim-fault", "drive:can1:9:emcy@3"}),
                folder.path(), "bad");
  const auto code = bad.wait(60s);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 2);
  const std::string err = bad.err();
  EXPECT_NE(err.find("--sim-fault: sim fault 'drive:can1:9:emcy@3': node 9 is not on can1 "
                     "(nodes: 1, 2, 3); allowed: drive:<bus>:<node>:emcy[@t]"),
            std::string::npos)
      << err;

  KrhrChild real({"--can", "vcan0,vcan1,vcan2", "--sim-fault", "busoff:can0", "--port", "0", "--db",
                  folder.file("real.db").string()},
                 folder.path(), "real");
  const auto real_code = real.wait(60s);
  ASSERT_TRUE(real_code);
  EXPECT_EQ(*real_code, 2);
  EXPECT_NE(real.err().find("--sim-fault exists only in simulation"), std::string::npos)
      << real.err();
}

}  // namespace
}  // namespace krhr::app
