// The channel table: every field group published exactly once, selections as the CSV export's
// fields, messages that conform to their channel's schema and carry the sample's values exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "server/export/channels.hpp"
#include "server/store/field_groups.hpp"
#include "server/store/sample_columns.hpp"
#include "server/store/store_error.hpp"
#include "tests/server/json_schema_check.hpp"

namespace krhr::exporting {
namespace {

using nlohmann::json;

rt::Sample sample_with_distinct_values() {
  rt::Sample s;
  s.t_s = 12.345678901234567;
  s.seq = 4'294'967'301u;  // beyond uint32
  s.mode = controller::Mode::kGuide;
  store::SampleValues v{};
  for (std::size_t c = 0; c < v.size(); ++c)
    v[c] = std::sin(1.3 * static_cast<double>(c) + 0.2) / 3.0;
  store::set_sample_values(s, v);
  const double n =
      std::hypot(s.quat_wxyz[0], s.quat_wxyz[1], s.quat_wxyz[2]) + std::abs(s.quat_wxyz[3]);
  for (double& q : s.quat_wxyz)
    q /= n;
  return s;
}

// channel topic -> message
std::map<std::string, json> messages_of(ChannelSet& set, const rt::Sample& s,
                                        std::uint64_t time_ns) {
  std::map<std::string, json> out;
  set.sample_messages(s, time_ns, [&](std::size_t c, std::string_view text) {
    out[std::string(set.channels()[c].def->topic)] = json::parse(text);
  });
  return out;
}

std::vector<std::string> topics(const ChannelSet& set) {
  std::vector<std::string> out;
  for (const PublishedChannel& c : set.channels())
    out.emplace_back(c.def->topic);
  return out;
}

TEST(Channels, AllFieldsPublishTheDocumentedTopics) {
  const ChannelSet all;
  EXPECT_EQ(topics(all),
            (std::vector<std::string>{"/krhr/joints", "/krhr/pose", "/krhr/gripper", "/krhr/beta",
                                      "/krhr/margins", "/krhr/timing", "/krhr/mode", "/krhr/tf",
                                      "/krhr/events", "/krhr/log", "/krhr/params"}));
  for (const PublishedChannel& c : all.channels()) {
    const json schema = json::parse(c.schema);
    EXPECT_EQ(schema["type"], "object") << c.def->topic;
    EXPECT_EQ(schema["title"], c.def->schema_name) << c.def->topic;
    EXPECT_TRUE(schema["properties"].is_object()) << c.def->topic;
  }
}

TEST(Channels, EveryFieldGroupIsCarriedByExactlyOneSampleChannel) {
  std::map<std::string, int> carried;
  for (const ChannelDef& d : channel_defs()) {
    if (d.kind != ChannelKind::kSamples) continue;
    for (std::string_view g : d.groups)
      ++carried[std::string(g)];
  }
  for (const store::FieldGroup& g : store::field_groups()) {
    EXPECT_EQ(carried[std::string(g.name)], 1) << g.name;
    EXPECT_EQ(sample_group_codec(g.name).name, g.name);
  }
  EXPECT_EQ(carried.size(), store::field_groups().size());
}

TEST(Channels, FieldsSelectChannelsAndTheirFieldsAsTheCsvExportDoes) {
  const std::vector<std::string> theta = {"theta"};
  ChannelSet joints_only(theta);
  EXPECT_EQ(topics(joints_only), (std::vector<std::string>{"/krhr/joints", "/krhr/events",
                                                           "/krhr/log", "/krhr/params"}));
  const auto m = messages_of(joints_only, sample_with_distinct_values(), 1);
  EXPECT_EQ(m.at("/krhr/joints").size(), 2u);  // t and theta
  EXPECT_TRUE(m.at("/krhr/joints").contains("theta"));

  const std::vector<std::string> p = {"p"};
  EXPECT_EQ(topics(ChannelSet(p))[0], "/krhr/pose");
  EXPECT_EQ(topics(ChannelSet(p))[1], "/krhr/events") << "no transform without the orientation";
  const std::vector<std::string> pose = {"q", "p"};
  EXPECT_EQ(topics(ChannelSet(pose))[1], "/krhr/tf");

  const std::vector<std::string> bad = {"theta", "speed"};
  EXPECT_THROW(ChannelSet{bad}, store::BadRequestError);
}

TEST(Channels, SampleMessagesConformToTheirSchemasAndCarryTheExactValues) {
  ChannelSet all;
  const rt::Sample s = sample_with_distinct_values();
  const auto m = messages_of(all, s, 1'700'000'000'123'456'789u);
  for (const PublishedChannel& c : all.channels()) {
    if (c.def->kind == ChannelKind::kEvents || c.def->kind == ChannelKind::kLog ||
        c.def->kind == ChannelKind::kParams) {
      EXPECT_FALSE(m.count(std::string(c.def->topic)));
      continue;
    }
    const json& message = m.at(std::string(c.def->topic));
    const json schema = json::parse(c.schema);
    EXPECT_EQ(test::schema_violation(schema, message), "") << c.def->topic;
    if (c.def->kind == ChannelKind::kSamples) {
      std::set<std::string> keys, properties;
      for (const auto& [k, v] : message.items())
        keys.insert(k);
      for (const auto& [k, v] : schema["properties"].items())
        properties.insert(k);
      EXPECT_EQ(keys, properties) << c.def->topic;
      EXPECT_EQ(message["t"].get<double>(), s.t_s);
    }
  }
  const json& j = m.at("/krhr/joints");
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(j["theta"][i].get<double>(), s.theta_rad[i]);
    EXPECT_EQ(j["theta_dot"][i].get<double>(), s.theta_dot_rad_s[i]);
    EXPECT_EQ(j["torque"][i].get<double>(), s.torque_Nm[i]);
  }
  EXPECT_EQ(m.at("/krhr/pose")["p"][2].get<double>(), s.p_m[2]);
  EXPECT_EQ(m.at("/krhr/pose")["quat_wxyz"][0].get<double>(), s.quat_wxyz[0]);
  EXPECT_EQ(m.at("/krhr/gripper")["opening"].get<double>(), s.gripper_opening_m);
  EXPECT_EQ(m.at("/krhr/gripper")["offset"].get<double>(), s.gripper_offset_m);
  EXPECT_EQ(m.at("/krhr/beta")["beta"][1].get<double>(), s.beta_rad[1]);
  EXPECT_EQ(m.at("/krhr/margins")["platform"]["sigma_min"].get<double>(), s.platform_sigma_min);
  EXPECT_EQ(m.at("/krhr/margins")["legs"][2]["II"].get<double>(), s.leg_margins[2].II);
  EXPECT_EQ(m.at("/krhr/timing")["compute_us"].get<double>(), s.compute_us);
  EXPECT_EQ(m.at("/krhr/mode")["mode"], "guide");

  const json& tf = m.at("/krhr/tf");
  EXPECT_EQ(tf["timestamp"]["sec"], 1'700'000'000u);
  EXPECT_EQ(tf["timestamp"]["nsec"], 123'456'789u);
  EXPECT_EQ(tf["parent_frame_id"], "base");
  EXPECT_EQ(tf["child_frame_id"], "platform");
  EXPECT_EQ(tf["translation"]["x"].get<double>(), s.p_m[0]);
  EXPECT_EQ(tf["rotation"]["w"].get<double>(), s.quat_wxyz[0]);
  EXPECT_EQ(tf["rotation"]["z"].get<double>(), s.quat_wxyz[3]);
}

TEST(Channels, ANotANumberValueIsNullAndANonFinitePoseHasNoTransform) {
  ChannelSet all;
  rt::Sample s = sample_with_distinct_values();
  s.theta_rad[4] = std::nan("");
  s.p_m[1] = std::nan("");
  const auto m = messages_of(all, s, 5);
  EXPECT_TRUE(m.at("/krhr/joints")["theta"][4].is_null());
  EXPECT_TRUE(m.at("/krhr/pose")["p"][1].is_null());
  EXPECT_FALSE(m.count("/krhr/tf"));
}

TEST(Channels, EventsGoToTheEventsAndTheLogAndParameterChangesToParams) {
  ChannelSet all;
  rt::Event e;
  e.t_s = 3.5;
  e.kind = rt::EventKind::kParamChange;
  e.actor = rt::Actor::kOperator;  // the sender of the set_param command
  e.set_name("guide_stiffness");
  e.set_text("N m/rad");
  e.old_value = 12;
  e.new_value = 20;
  std::map<std::string, json> m;
  const auto collect = [&](std::size_t c, std::string_view text) {
    m[std::string(all.channels()[c].def->topic)] = json::parse(text);
  };
  all.event_messages(event_record(e), 42, collect);
  all.param_messages(param_change_record(e), collect);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m["/krhr/events"]["kind"], "param_change");
  EXPECT_EQ(m["/krhr/events"]["role"], "operator");
  EXPECT_EQ(m["/krhr/events"]["new_value"].get<double>(), 20.0);
  EXPECT_EQ(m["/krhr/log"]["level"], 2);
  EXPECT_EQ(m["/krhr/log"]["message"], "guide_stiffness: 12 -> 20 N m/rad (operator)");
  EXPECT_EQ(m["/krhr/log"]["timestamp"]["nsec"], 42);
  EXPECT_EQ(m["/krhr/params"]["name"], "guide_stiffness");
  EXPECT_EQ(m["/krhr/params"]["unit"], "N m/rad");
  EXPECT_EQ(m["/krhr/params"]["old_value"].get<double>(), 12.0);
  for (const PublishedChannel& c : all.channels()) {
    const auto it = m.find(std::string(c.def->topic));
    if (it != m.end()) {
      EXPECT_EQ(test::schema_violation(json::parse(c.schema), it->second), "") << c.def->topic;
    }
  }

  rt::Event fault;
  fault.kind = rt::EventKind::kFault;
  fault.code = 21;
  fault.set_text("collision: external torque 0.8 N m");
  m.clear();
  all.event_messages(event_record(fault), 0, collect);
  EXPECT_EQ(m["/krhr/log"]["level"], 4);
  EXPECT_EQ(m["/krhr/log"]["message"], "fault 21: collision: external torque 0.8 N m");
  EXPECT_EQ(m["/krhr/events"]["role"], "system");
}

TEST(Channels, SessionTimeIsTheStartPlusTInWholeNanoseconds) {
  const std::int64_t start = 1'714'564'800'123'000'000;  // 2024-05-01T12:00:00.123Z
  EXPECT_EQ(session_time_ns(start, 0), 1'714'564'800'123'000'000u);
  EXPECT_EQ(session_time_ns(start, 0.004), 1'714'564'800'127'000'000u);
  EXPECT_EQ(session_time_ns(start, 1234.567891), 1'714'566'034'690'891'000u);
  EXPECT_EQ(session_time_ns(start, std::nan("")), 1'714'564'800'123'000'000u);
  EXPECT_EQ(session_time_ns(5, -1.0), 0u);
}

}  // namespace
}  // namespace krhr::exporting
