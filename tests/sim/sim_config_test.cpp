#include "control/config/sim_config.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace krhr::config {
namespace {

using nlohmann::json;

// The message of the exception parse_sim_section throws, or "" if it does not throw.
std::string error_of(const json& sim) {
  try {
    (void)parse_sim_section(sim, "robot.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(SimConfig, DocumentWithoutSimSectionGivesTheDefaults) {
  const sim::RobotDynamicsParams p =
      sim_params_from_document(json{{"geometry", json::object()}}, "robot.json");
  const sim::RobotDynamicsParams d;
  EXPECT_EQ(p.platform_mass_kg, 0.3);
  EXPECT_EQ(p.platform_com_m, kin::Vector3d(0.01, 0.0, -0.01));
  EXPECT_EQ(p.platform_inertia_kgm2, kin::Vector3d(8e-4, 8e-4, 1.2e-3));
  EXPECT_EQ(p.jaw_mass_kg, 0.05);
  EXPECT_EQ(p.rotor_inertia_kgm2, 3.06e-4);
  EXPECT_EQ(p.link_inertia_kgm2, d.link_inertia_kgm2);
  EXPECT_EQ(p.viscous_Nms, 2e-3);
  EXPECT_EQ(p.coulomb_Nm, 5e-3);
  EXPECT_EQ(p.gravity_m_s2, 9.81);
  EXPECT_EQ(p.substeps, 4);
}

TEST(SimConfig, EmptySectionIsCompleteAndGivenKeysOverrideTheDefaults) {
  EXPECT_EQ(parse_sim_section(json::object(), "robot.json").substeps, 4);
  const json sim = {{"platform_mass_kg", 1.5},
                    {"platform_com_m", {0.0, 0.02, -0.03}},
                    {"link_inertia_kgm2", {1e-3, 2e-3, 3e-3}},
                    {"substeps", 8},
                    {"gravity_m_s2", 0.0}};
  const sim::RobotDynamicsParams p = parse_sim_section(sim, "robot.json");
  EXPECT_EQ(p.platform_mass_kg, 1.5);
  EXPECT_EQ(p.platform_com_m, kin::Vector3d(0.0, 0.02, -0.03));
  EXPECT_EQ(p.link_inertia_kgm2[2], 3e-3);
  EXPECT_EQ(p.substeps, 8);
  EXPECT_EQ(p.gravity_m_s2, 0.0);
  EXPECT_EQ(p.jaw_mass_kg, 0.05);  // untouched
}

TEST(SimConfig, TheDrivesSyncLatencyIsReadFromTheSameSection) {
  using namespace std::chrono_literals;
  EXPECT_EQ(sim_timing_from_document(json::object(), "robot.json").drive_sync_latency, 40us);
  const json doc = {{"sim", {{"drive_sync_latency_us", 150}, {"substeps", 2}}}};
  EXPECT_EQ(sim_timing_from_document(doc, "robot.json").drive_sync_latency, 150us);
  EXPECT_EQ(sim_params_from_document(doc, "robot.json").substeps, 2) << "physics unaffected";
  const std::string e = error_of(json{{"drive_sync_latency_us", -1}});
  EXPECT_NE(e.find("sim.drive_sync_latency_us = -1"), std::string::npos) << e;
  EXPECT_NE(e.find("0..10000"), std::string::npos) << e;
  EXPECT_NE(error_of(json{{"drive_sync_latency_us", 2.5}}), "");
}

TEST(SimConfig, RoundTripsThroughJson) {
  sim::RobotDynamicsParams p;
  p.platform_mass_kg = 0.123456789012345;
  p.platform_com_m = kin::Vector3d(1e-3, -2e-3, 3e-3);
  p.coulomb_smoothing_rad_s = 0.02;
  p.substeps = 16;
  const sim::RobotDynamicsParams q = parse_sim_section(sim_params_to_json(p), "x");
  EXPECT_EQ(sim_params_to_json(q), sim_params_to_json(p));
  EXPECT_EQ(q.platform_mass_kg, p.platform_mass_kg);
}

TEST(SimConfig, ErrorsNameTheKeyTheValueAndWhatIsAllowed) {
  const std::string mass = error_of({{"jaw_mass_kg", -0.1}});
  EXPECT_NE(mass.find("robot.json"), std::string::npos) << mass;
  EXPECT_NE(mass.find("sim.jaw_mass_kg"), std::string::npos) << mass;
  EXPECT_NE(mass.find("-0.1"), std::string::npos) << mass;
  EXPECT_NE(mass.find(">= 0"), std::string::npos) << mass;

  const std::string substeps = error_of({{"substeps", 65}});
  EXPECT_NE(substeps.find("sim.substeps = 65"), std::string::npos) << substeps;
  EXPECT_NE(substeps.find("1..64"), std::string::npos) << substeps;

  EXPECT_NE(error_of({{"rotor_inertia_kgm2", 0.0}}).find("> 0"), std::string::npos);
  EXPECT_NE(error_of({{"platform_inertia_kgm2", {1e-3, 1e-3}}}).find("array of 3"),
            std::string::npos);
  EXPECT_NE(error_of({{"platform_inertia_kgm2", {1e-3, 1e-3, 3e-3}}}).find("I_a <= I_b + I_c"),
            std::string::npos);
  EXPECT_NE(error_of({{"link_inertia_kgm2", {1e-3, -1e-3, 1e-3}}}).find("link_inertia_kgm2"),
            std::string::npos);
  EXPECT_NE(error_of({{"viscous_Nms", "high"}}).find("\"high\""), std::string::npos);
  EXPECT_NE(error_of({{"substeps", 4.5}}).find("integer"), std::string::npos);
  EXPECT_NE(error_of({{"coulomb_smoothing_rad_s", 0.0}}).find("> 0"), std::string::npos);
  EXPECT_NE(error_of({{"gravity_m_s2", -9.81}}).find("sim.gravity_m_s2"), std::string::npos);

  const std::string unknown = error_of({{"platform_mass", 0.6}});
  EXPECT_NE(unknown.find("sim.platform_mass"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("unknown key"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("platform_mass_kg"), std::string::npos) << unknown;

  EXPECT_NE(error_of(json::array()).find("expected an object"), std::string::npos);
}

}  // namespace
}  // namespace krhr::config
