// The MCAP export of a stored session, read back by the test reader: every sample, event and
// parameter change of the range, the exact values, the session clock, metadata, and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "server/export/session_mcap.hpp"
#include "server/store/store_error.hpp"
#include "server/store/utc_time.hpp"
#include "tests/export/mcap_test_reader.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::exporting {
namespace {

using nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();

rt::Event param_event(double t, const char* name, double from, double to) {
  rt::Event e;
  e.t_s = t;
  e.kind = rt::EventKind::kParamChange;
  e.actor = rt::Actor::kOperator;  // the sender of the set_param command
  e.set_name(name);
  e.set_text("N m/rad");
  e.old_value = from;
  e.new_value = to;
  return e;
}

rt::Event fault_event(double t) {
  rt::Event e;
  e.t_s = t;
  e.kind = rt::EventKind::kFault;
  e.code = 12;
  e.set_text("platform margin below margin_stop");
  return e;
}

class SessionMcapTest : public ::testing::Test {
 protected:
  SessionMcapTest() : store_(folder_.file("mcap.db")) {
    id_ = store_.begin_session("9.9.9", R"({"geometry":{"alpha":1.5}})", 1000);
  }
  std::string export_file(McapExportRequest r) {
    r.session_id = id_;
    std::ostringstream out;
    write_session_mcap(store_, r, out);
    return out.str();
  }
  store::test::TempFolder folder_;
  store::SessionStore store_;
  std::int64_t id_ = 0;
};

TEST_F(SessionMcapTest, EverySampleEventAndChangeIsAMessageWithItsValuesAndClock) {
  auto samples = store::test::synthetic_samples(3000, 1000);  // several 1 MiB chunks
  samples[7].theta_rad[2] = std::nan("");                     // stored as NULL
  const std::vector<rt::Event> events = {param_event(0.5, "guide_stiffness", 12, 20),
                                         fault_event(1.25),
                                         param_event(2.0, "hold_damping", 0.25, 0.3)};
  store::test::write_session_data(store_.path(), id_, samples, events);
  store_.set_notes(id_, "first try");
  store_.end_session(id_, store::EndReason::kFaultExit);

  const std::string file = export_file({});
  const mcap::test::ReadFile r = mcap::test::read_and_check(file);
  EXPECT_GT(r.chunk_count, 1u);
  EXPECT_EQ(r.library, "krhr " KRHR_VERSION);
  for (const auto& [id, c] : r.channels) {
    EXPECT_EQ(c.encoding, "json");
    EXPECT_EQ(r.schemas.at(c.schema_id).encoding, "jsonschema");
  }
  const std::int64_t start_ns = *store::unix_ns_of_utc_iso8601(store_.session(id_).started_at);

  const auto joints = r.on("/krhr/joints");
  ASSERT_EQ(joints.size(), samples.size());
  EXPECT_EQ(r.on("/krhr/pose").size(), samples.size());
  EXPECT_EQ(r.on("/krhr/mode").size(), samples.size());
  EXPECT_EQ(r.on("/krhr/tf").size(), samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const json m = json::parse(joints[k]->data);
    ASSERT_EQ(m["t"].get<double>(), samples[k].t_s);
    for (std::size_t j = 0; j < 9; ++j) {
      if (k == 7 && j == 2) {
        EXPECT_TRUE(m["theta"][j].is_null());
      } else {
        ASSERT_EQ(m["theta"][j].get<double>(), samples[k].theta_rad[j]) << k << " " << j;
      }
      ASSERT_EQ(m["torque"][j].get<double>(), samples[k].torque_Nm[j]);
    }
    EXPECT_EQ(joints[k]->sequence, static_cast<std::uint32_t>(samples[k].seq));
    EXPECT_EQ(joints[k]->log_time,
              static_cast<std::uint64_t>(start_ns + std::llround(samples[k].t_s * 1e9)));
    EXPECT_EQ(joints[k]->publish_time, joints[k]->log_time);
  }
  const json margins = json::parse(r.on("/krhr/margins")[100]->data);
  EXPECT_EQ(margins["legs"][1]["I3"].get<double>(), samples[100].leg_margins[1].I3);

  const auto event_messages = r.on("/krhr/events");
  ASSERT_EQ(event_messages.size(), 3u);
  EXPECT_EQ(json::parse(event_messages[1]->data)["kind"], "fault");
  EXPECT_EQ(json::parse(event_messages[1]->data)["code"], 12);
  EXPECT_EQ(r.on("/krhr/log").size(), 3u);
  EXPECT_EQ(json::parse(r.on("/krhr/log")[1]->data)["level"], 4);
  const auto params = r.on("/krhr/params");
  ASSERT_EQ(params.size(), 2u);
  const json change = json::parse(params[1]->data);
  EXPECT_EQ(change["name"], "hold_damping");
  EXPECT_EQ(change["new_value"].get<double>(), 0.3);
  EXPECT_EQ(change["role"], "operator");
  EXPECT_EQ(params[1]->log_time, static_cast<std::uint64_t>(start_ns + 2'000'000'000));

  EXPECT_EQ(r.metadata.at("session").at("end_reason"), "fault_exit");
  EXPECT_EQ(r.metadata.at("session").at("software_version"), "9.9.9");
  EXPECT_EQ(r.metadata.at("session").at("id"), std::to_string(id_));
  EXPECT_EQ(r.metadata.at("robot_configuration").at("json"), R"({"geometry":{"alpha":1.5}})");
  EXPECT_EQ(r.metadata.at("notes").at("text"), "first try");
}

TEST_F(SessionMcapTest, TheRangeAndTheFieldsSelectAsInTheCsvExport) {
  const auto samples = store::test::synthetic_samples(1000, 1000);
  store::test::write_session_data(store_.path(), id_, samples,
                                  {param_event(0.1, "a", 0, 1), param_event(0.6, "b", 0, 1)});
  const mcap::test::ReadFile r =
      mcap::test::read_and_check(export_file({0, 0.25, 0.5, {"torque", "mode"}}));
  std::vector<std::string> topics;
  for (const auto& [id, c] : r.channels)
    topics.push_back(c.topic);
  EXPECT_EQ(topics, (std::vector<std::string>{"/krhr/joints", "/krhr/mode", "/krhr/events",
                                              "/krhr/log", "/krhr/params"}));
  const auto joints = r.on("/krhr/joints");
  ASSERT_EQ(joints.size(), 251u);  // 0.250 .. 0.500 s at 1 kHz, both ends included
  EXPECT_EQ(json::parse(joints.front()->data)["t"].get<double>(), samples[250].t_s);
  EXPECT_FALSE(json::parse(joints.front()->data).contains("theta"));
  EXPECT_TRUE(r.on("/krhr/params").empty()) << "both changes lie outside 0.25..0.5 s";
  EXPECT_EQ(r.metadata.at("session").at("export_fields"), "torque,mode");
}

TEST_F(SessionMcapTest, PiecesMakeTheSameFileAsTheWholeAndARunningSessionStopsAtItsLastSample) {
  store::test::write_session_data(store_.path(), id_, store::test::synthetic_samples(2000, 1000));
  const std::string whole = export_file({});
  SessionMcapExport exporter(store_, {id_, -kInf, kInf, {}});
  // Rows that arrive once the export has begun are not part of it (the session is running).
  store::test::write_session_data(store_.path(), id_,
                                  store::test::synthetic_samples(500, 1000, 2000));
  std::string pieces;
  int calls = 0;
  while (exporter.next(store_, pieces, 64 * 1024))
    ++calls;
  EXPECT_GT(calls, 2);
  EXPECT_EQ(exporter.samples_written(), 2000u);
  // Equal but for the metadata's duration (written later: the same) -> compare whole files.
  EXPECT_EQ(pieces, whole);
}

TEST_F(SessionMcapTest, BadRequestsAreRefusedBeforeAnythingIsWritten) {
  EXPECT_THROW(SessionMcapExport(store_, {id_ + 1, -kInf, kInf, {}}), store::NotFoundError);
  EXPECT_THROW(SessionMcapExport(store_, {id_, 2, 1, {}}), store::BadRequestError);
  EXPECT_THROW(SessionMcapExport(store_, {id_, std::nan(""), 1, {}}), store::BadRequestError);
  EXPECT_THROW(SessionMcapExport(store_, {id_, 0, 1, {"speed"}}), store::BadRequestError);
}

TEST_F(SessionMcapTest, AnEmptySessionIsAValidFileWithItsChannelsAndMetadata) {
  const mcap::test::ReadFile r = mcap::test::read_and_check(export_file({}));
  EXPECT_EQ(r.messages.size(), 0u);
  EXPECT_EQ(r.channels.size(), 11u);
  EXPECT_EQ(r.metadata.at("session").at("end_reason"), "running");
}

}  // namespace
}  // namespace krhr::exporting
