#include "control/config/drives_config.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace krhr::config {
namespace {

using nlohmann::json;

std::string error_of(const json& doc) {
  try {
    (void)parse_drives_config(doc, "robot.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DrivesConfig, AFileWithoutDrivesGivesTheHardwarePlan) {
  const DrivesConfig c = parse_drives_config(json{{"geometry", json::object()}}, "robot.json");
  EXPECT_EQ(c.rate_hz, 1000.0);
  ASSERT_EQ(c.buses.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(c.buses[i].name, "can" + std::to_string(i));
    EXPECT_EQ(c.buses[i].bitrate_bit_s, 1'000'000u);
    EXPECT_EQ(c.buses[i].nodes, (std::vector<std::uint8_t>{1, 2, 3}));
  }
  EXPECT_EQ(c.drive_count(), 9u);
  EXPECT_EQ(c.tpdo2_every, 5);
  EXPECT_EQ(c.max_missed_cycles, 5);
  EXPECT_EQ(c.heartbeat_ms, 10);
  EXPECT_EQ(c.rated_torque_mNm, 513u);
  EXPECT_EQ(c.rated_torque_unit, TorqueUnit::kMilliNm) << "CiA 402";
  EXPECT_EQ(c.mode_timeout_ms, 500);
  EXPECT_EQ(c.counts_per_turn, 16384);
  EXPECT_EQ(c.host_node_id, 127);
  EXPECT_EQ(c.abort_connection_option, 3);
  EXPECT_EQ(c.quick_stop_option, 2);
  EXPECT_DOUBLE_EQ(c.feedback_wait_fraction, 0.4);
  ASSERT_EQ(c.parking_pose_rad.size(), 9u);
  EXPECT_DOUBLE_EQ(c.parking_pose_rad[0], -0.13909594);  // GEOMETRY.md section 7
  EXPECT_DOUBLE_EQ(c.parking_pose_rad[4], 1.22193054);
  EXPECT_DOUBLE_EQ(c.parking_pose_rad[8], -0.20920769);
}

TEST(DrivesConfig, ReadsEveryKey) {
  const json doc = json::parse(R"({"drives": {
      "rate_hz": 250, "buses": [{"name": "vcan0", "bitrate": 500000, "nodes": [4, 5]}],
      "tpdo2_every": 10, "max_missed_cycles": 3, "heartbeat_ms": 20, "heartbeat_loss_periods": 3,
      "host_node_id": 100, "rated_torque_mNm": 600, "counts_per_turn": 4096,
      "rated_torque_unit": "uNm", "mode_timeout_ms": 120,
      "feedback_wait_fraction": 0.5, "sdo_timeout_ms": 50, "boot_timeout_ms": 500,
      "abort_connection_option": 1, "quick_stop_option": 6,
      "position_reference": "parking_pose", "parking_pose_rad": [0.1, -0.2]}})");
  const DrivesConfig c = parse_drives_config(doc, "robot.json");
  EXPECT_EQ(c.rate_hz, 250.0);
  ASSERT_EQ(c.buses.size(), 1u);
  EXPECT_EQ(c.buses[0].name, "vcan0");
  EXPECT_EQ(c.buses[0].bitrate_bit_s, 500'000u);
  EXPECT_EQ(c.buses[0].nodes, (std::vector<std::uint8_t>{4, 5}));
  EXPECT_EQ(c.tpdo2_every, 10);
  EXPECT_EQ(c.max_missed_cycles, 3);
  EXPECT_EQ(c.heartbeat_ms, 20);
  EXPECT_EQ(c.heartbeat_loss_periods, 3);
  EXPECT_EQ(c.host_node_id, 100);
  EXPECT_EQ(c.rated_torque_mNm, 600u);
  EXPECT_EQ(c.rated_torque_unit, TorqueUnit::kMicroNm);
  EXPECT_EQ(c.rated_torque_counts(), 600'000u);
  EXPECT_EQ(c.mode_timeout_ms, 120);
  EXPECT_EQ(c.counts_per_turn, 4096);
  EXPECT_EQ(c.feedback_wait_fraction, 0.5);
  EXPECT_EQ(c.sdo_timeout_ms, 50);
  EXPECT_EQ(c.boot_timeout_ms, 500);
  EXPECT_EQ(c.abort_connection_option, 1);
  EXPECT_EQ(c.quick_stop_option, 6);
  EXPECT_EQ(c.parking_pose_rad, (std::vector<double>{0.1, -0.2}));
}

TEST(DrivesConfig, ErrorsNameTheKeyTheValueAndWhatIsAllowed) {
  std::string e = error_of(json::parse(R"({"drives": {"rate_hz": 5000}})"));
  EXPECT_NE(e.find("robot.json: drives.rate_hz = 5000"), std::string::npos) << e;
  EXPECT_NE(e.find("[250, 4000]"), std::string::npos) << e;

  e = error_of(json::parse(R"({"drives": {"buses": [{"name": "can0", "nodes": [1, 200]}]}})"));
  EXPECT_NE(e.find("drives.buses[0].nodes[1] = 200"), std::string::npos) << e;
  EXPECT_NE(e.find("[1, 127]"), std::string::npos) << e;

  e = error_of(json::parse(R"({"drives": {"tpdo2_every": 2.5}})"));
  EXPECT_NE(e.find("drives.tpdo2_every = 2.5"), std::string::npos) << e;
  EXPECT_NE(e.find("an integer in [1, 240]"), std::string::npos) << e;

  e = error_of(json::parse(R"({"drives": {"rate": 1000}})"));
  EXPECT_NE(e.find("drives.rate = 1000"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key; allowed:"), std::string::npos) << e;
  EXPECT_NE(e.find("rate_hz"), std::string::npos) << e;

  e = error_of(json::parse(R"({"drives": {"rated_torque_unit": "Nm"}})"));
  EXPECT_NE(e.find("drives.rated_torque_unit = \"Nm\""), std::string::npos) << e;
  EXPECT_NE(e.find("\"mNm\""), std::string::npos) << e;
  EXPECT_NE(e.find("\"uNm\""), std::string::npos) << e;

  e = error_of(json::parse(R"({"drives": {"position_reference": "guess"}})"));
  EXPECT_NE(e.find("\"parking_pose\" or \"homing\""), std::string::npos) << e;
}

TEST(DrivesConfig, InconsistentPlansAreRefused) {
  std::string e =
      error_of(json::parse(R"({"drives": {"buses": [{"name": "a", "nodes": [1, 1]}]}})"));
  EXPECT_NE(e.find("unique"), std::string::npos) << e;
  e = error_of(json::parse(
      R"({"drives": {"buses": [{"name": "a", "nodes": [1]}, {"name": "a", "nodes": [2]}],
                     "position_reference": "homing"}})"));
  EXPECT_NE(e.find("drives.buses[1].name"), std::string::npos) << e;
  e = error_of(json::parse(R"({"drives": {"host_node_id": 2}})"));
  EXPECT_NE(e.find("other than host_node_id"), std::string::npos) << e;
  e = error_of(json::parse(R"({"drives": {"buses": [{"name": "a", "nodes": [1, 2]}]}})"));
  EXPECT_NE(e.find("drives.parking_pose_rad"), std::string::npos) << e;
  EXPECT_NE(e.find("one joint angle per drive (2)"), std::string::npos) << e;
}

TEST(DrivesConfig, HomingNeedsNoParkingPose) {
  const DrivesConfig c =
      parse_drives_config(json::parse(R"({"drives": {"buses": [{"name": "a", "nodes": [1, 2]}],
                                 "position_reference": "homing"}})"),
                          "robot.json");
  EXPECT_EQ(c.position_reference, PositionReference::kHoming);
  EXPECT_EQ(c.parking_pose_rad.size(), 2u);
}

TEST(DrivesConfig, TheShippedConfigurationParses) {
  const DrivesConfig c = load_drives_config(std::string(KRHR_SOURCE_DIR) + "/config/robot.json");
  EXPECT_GE(c.drive_count(), 1u);
}

TEST(DrivesConfig, AMissingFileIsNamed) {
  try {
    (void)load_drives_config("no/such/robot.json");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/robot.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace krhr::config
