// The review's replay of a recorded instant: forward kinematics with the geometry stored with
// the session, seeded with the recorded pose (issue 17, item 7). Checked against the inverse
// kinematics that made the recorded joints and against the link lengths of that geometry.
#include "server/api/recorded_bodies.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "control/config/robot_config.hpp"
#include "server/store/session_store.hpp"
#include "tests/server/recorded_sample.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::test {
namespace {

using nlohmann::json;

std::string config_with(const kin::Geometry& g) {
  return json{{"geometry", config::geometry_to_json(g)}}.dump();
}

kin::Vector3d point(const json& v) {
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

TEST(RecordedBodies, AreDrawnWithTheSessionsOwnGeometryAtTheRecordedPose) {
  // Recorded with the general geometry; the live station would have the default one.
  const kin::Geometry recorded = kin::general_geometry();
  const kin::Pose pose =
      pose_near_home(recorded, {0.012, -0.015, 0.02}, 0.15, kin::Vector3d(1, 1, 0));
  bool solved = false;
  const rt::Sample sample = recorded_sample(recorded, pose, 1.5, solved);
  ASSERT_TRUE(solved);

  const kin::Geometry g = server::recorded_geometry(config_with(recorded), 7);
  kin::KinematicsState state;
  ASSERT_EQ(server::recorded_state(g, sample, state), kin::KinStatus::kOk);
  EXPECT_FALSE(state.fk_cold_start) << "the recorded pose seeds the forward kinematics";
  EXPECT_LT((state.pose.p - pose.p).norm(), 1e-9);
  EXPECT_LT((state.pose.Q - pose.Q).cwiseAbs().maxCoeff(), 1e-9);

  const json body = server::kinematics_bodies_json(state);
  EXPECT_TRUE(body["valid"].get<bool>());
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(body["pose"]["p"][k].get<double>(), pose.p[k], 1e-9);
  for (std::size_t i = 0; i < 3; ++i) {
    const json& leg = body["bodies"]["legs"][i];
    const kin::Vector3d O = point(leg["O"]), E = point(leg["E"]), F = point(leg["F"]),
                        G = point(leg["G"]), r = point(leg["r"]);
    const kin::Vector3d joint = point(body["bodies"]["platform_joints"][i]);
    EXPECT_NEAR((E - O).norm(), recorded.l2, 1e-9) << "leg " << i + 1;
    EXPECT_NEAR((r - E).norm(), recorded.l3, 1e-9) << "leg " << i + 1;
    EXPECT_NEAR((F - O).norm(), recorded.l6, 1e-9) << "leg " << i + 1;
    EXPECT_NEAR((G - F).norm(), recorded.l5, 1e-9) << "leg " << i + 1;
    EXPECT_NEAR((joint - r).norm(), recorded.l4, 1e-9) << "leg " << i + 1;
  }

  // What the replay drew before: the live geometry's links for the same joints are not the
  // recorded robot (the test would see the difference).
  kin::KinematicsState live;
  const kin::KinStatus live_status =
      kin::update_from_joints(kin::default_geometry(), state.theta, live);
  if (live_status == kin::KinStatus::kOk) {
    EXPECT_GT((live.pose.p - pose.p).norm(), 1e-3);
  }
}

TEST(RecordedBodies, AnUnreadableRecordedPoseFallsBackToTheColdStart) {
  const kin::Geometry g = kin::default_geometry();
  const kin::Pose pose = pose_near_home(g, {0.005, 0.0, -0.01}, 0.05, kin::Vector3d(0, 0, 1));
  bool solved = false;
  rt::Sample sample = recorded_sample(g, pose, 0.0, solved);
  ASSERT_TRUE(solved);
  sample.quat_wxyz = {0, 0, 0, 0};
  kin::KinematicsState state;
  ASSERT_EQ(server::recorded_state(g, sample, state), kin::KinStatus::kOk);
  EXPECT_TRUE(state.fk_cold_start);
  EXPECT_LT((state.pose.p - pose.p).norm(), 1e-9);
}

TEST(RecordedBodies, AConfigurationWithoutACompleteGeometryNamesTheSessionAndWhatIsMissing) {
  const auto message = [](const std::string& config) {
    try {
      (void)server::recorded_geometry(config, 3);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("{}").find("session 3 has no geometry"), std::string::npos) << message("{}");
  EXPECT_NE(message("not json").find("not a JSON object"), std::string::npos);
  const std::string partial = message(R"({"geometry":{"l1":0.1}})");
  EXPECT_NE(partial.find("session 3"), std::string::npos) << partial;
  EXPECT_EQ(partial.find("accepted"), std::string::npos);
}

TEST(RecordedBodies, TheSampleOfAnInstantIsTheLastAtOrBeforeIt) {
  store::test::TempFolder folder;
  const auto db = folder.file("bodies.db");
  store::SessionStore store(db);
  const std::int64_t empty = store.begin_session("1", "{}", 1000);
  store.end_session(empty, store::EndReason::kStopped);
  const std::int64_t id = store.begin_session("1", "{}", 1000);
  std::vector<rt::Sample> samples = store::test::synthetic_samples(3, 2.0);  // t = 0, 0.5, 1
  store::test::write_session_data(db, id, samples);
  const auto t_at = [&](double t) { return store.sample_at(id, t).value().t_s; };
  EXPECT_DOUBLE_EQ(t_at(0.7), 0.5);
  EXPECT_DOUBLE_EQ(t_at(0.5), 0.5);
  EXPECT_DOUBLE_EQ(t_at(-1.0), 0.0) << "before the first: the first";
  EXPECT_DOUBLE_EQ(t_at(9.0), 1.0);
  EXPECT_EQ(store.sample_at(id, 0.7)->theta_rad, samples[1].theta_rad);
  EXPECT_FALSE(store.sample_at(empty, 0.0).has_value());
}

}  // namespace
}  // namespace krhr::test
