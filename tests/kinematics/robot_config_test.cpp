#include "control/config/robot_config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace krhr::config {
namespace {

using nlohmann::json;

const std::filesystem::path kSource = KRHR_SOURCE_DIR;

json default_doc() {
  std::ifstream in(kSource / "config" / "robot.json");
  return json::parse(in);
}

// The message of the exception parse_robot_config throws for `doc`.
std::string error_of(const json& doc) {
  try {
    (void)parse_robot_config(doc, "test.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

void expect_mentions(const std::string& message, std::initializer_list<const char*> parts) {
  for (const char* part : parts) {
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
  }
}

void expect_same(const kin::Geometry& a, const kin::Geometry& b) {
  EXPECT_EQ(a.alpha, b.alpha);
  EXPECT_EQ(a.psi, b.psi);
  EXPECT_EQ(a.R_p, b.R_p);
  EXPECT_EQ(a.l1, b.l1);
  EXPECT_EQ(a.l2, b.l2);
  EXPECT_EQ(a.l3, b.l3);
  EXPECT_EQ(a.l4, b.l4);
  EXPECT_EQ(a.l5, b.l5);
  EXPECT_EQ(a.l6, b.l6);
  EXPECT_EQ(a.l7, b.l7);
  EXPECT_EQ(a.kappa_E, b.kappa_E);
  EXPECT_EQ(a.kappa_F, b.kappa_F);
  EXPECT_EQ(a.sigma_G, b.sigma_G);
  EXPECT_EQ(a.beta_nom, b.beta_nom);
  EXPECT_EQ(a.beta_swing, b.beta_swing);
  EXPECT_EQ(a.grip_rho, b.grip_rho);
  EXPECT_EQ(a.grip_g0, b.grip_g0);
  EXPECT_EQ(a.grip_min, b.grip_min);
  EXPECT_EQ(a.grip_max, b.grip_max);
  EXPECT_EQ(a.L_char, b.L_char);
  for (auto [x, y] : {std::pair{a.lim_th1, b.lim_th1}, std::pair{a.lim_th2, b.lim_th2},
                      std::pair{a.lim_th3, b.lim_th3}, std::pair{a.lim_rel, b.lim_rel}}) {
    EXPECT_EQ(x.min, y.min);
    EXPECT_EQ(x.max, y.max);
  }
  EXPECT_EQ(a.thr_leg_I1, b.thr_leg_I1);
  EXPECT_EQ(a.thr_leg_I23, b.thr_leg_I23);
  EXPECT_EQ(a.thr_leg_II, b.thr_leg_II);
  EXPECT_EQ(a.thr_plat_II, b.thr_plat_II);
  EXPECT_EQ(a.home_p, b.home_p);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.leg[i].e1, b.leg[i].e1);
    EXPECT_EQ(a.leg[i].d, b.leg[i].d);
  }
}

TEST(RobotConfig, ShippedFilesHoldExactlyTheTwoParameterSets) {
  expect_same(load_robot_config(kSource / "config" / "robot.json").geometry,
              kin::default_geometry());
  expect_same(load_robot_config(kSource / "config" / "robot_general.json").geometry,
              kin::general_geometry());
}

TEST(RobotConfig, GeometryRoundTripsThroughJson) {
  const kin::Geometry g = kin::general_geometry();
  const json doc = {{"geometry", geometry_to_json(g)}};
  expect_same(parse_robot_config(json::parse(doc.dump()), "x").geometry, g);
}

TEST(RobotConfig, OtherTopLevelSectionsAreKeptButNotParsed) {
  json doc = default_doc();
  doc["drives"] = {{"anything", 1}};
  const RobotConfig c = parse_robot_config(doc, "test.json");
  EXPECT_EQ(c.raw["drives"]["anything"], 1);
}

TEST(RobotConfig, MissingKeyIsNamed) {
  json doc = default_doc();
  doc["geometry"].erase("l5");
  expect_mentions(error_of(doc), {"test.json", "geometry.l5", "missing", "required"});
}

TEST(RobotConfig, MissingGeometryIsAnError) {
  expect_mentions(error_of(json{{"drives", json::object()}}), {"test.json", "geometry", "missing"});
  expect_mentions(error_of(json::array()), {"test.json", "object"});
}

TEST(RobotConfig, UnknownKeyIsRejectedSoTyposDoNotPassSilently) {
  json doc = default_doc();
  doc["geometry"]["l8"] = 0.1;
  expect_mentions(error_of(doc), {"geometry.l8", "0.1", "unknown key", "allowed"});
}

TEST(RobotConfig, WrongTypesAreNamedWithTheValue) {
  json doc = default_doc();
  doc["geometry"]["l2"] = "0.22";
  expect_mentions(error_of(doc), {"geometry.l2", "\"0.22\"", "number"});
  doc = default_doc();
  doc["geometry"]["alpha"] = {0.0, 1.0};
  expect_mentions(error_of(doc), {"geometry.alpha", "[0.0,1.0]", "3 numbers"});
  doc = default_doc();
  doc["geometry"]["home_p"] = {0.0, nullptr, 0.25};
  expect_mentions(error_of(doc), {"geometry.home_p", "null", "number"});
}

TEST(RobotConfig, OutOfRangeValuesNameWhatIsAllowed) {
  struct Case {
    const char* key;
    json value;
    const char* allowed;
  };
  const Case cases[] = {
      {"l3", -0.2, "> 0"},
      {"R_p", 0.0, "> 0"},
      {"kappa_E", 0.5, "-1 or +1"},
      {"sigma_G", 2, "-1 or +1"},
      {"lim_th2", json::array({1.0, 0.5}), "min < max"},
      {"lim_rel", json::array({0.5}), "[min, max]"},
      {"thr_plat_II", 1.5, "[0, 1]"},
      {"thr_leg_I1", -0.1, "[0, 1]"},
      {"grip_max", -0.01, "grip_min"},
      {"l4", 0.05, "0.75 R_p"},
      {"beta_swing", 0.0, "> 0"},
  };
  for (const Case& c : cases) {
    json doc = default_doc();
    doc["geometry"][c.key] = c.value;
    expect_mentions(error_of(doc), {"test.json", c.key, c.allowed});
  }
}

TEST(RobotConfig, UnreadableOrMalformedFileIsNamed) {
  const auto dir = std::filesystem::temp_directory_path();
  try {
    (void)load_robot_config(dir / "krhr-no-such-config.json");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    expect_mentions(e.what(), {"krhr-no-such-config.json", "cannot open"});
  }
  const auto bad = dir / "krhr-kin-bad-config.json";
  std::ofstream(bad) << "{\"geometry\": ";
  try {
    (void)load_robot_config(bad);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    expect_mentions(e.what(), {"krhr-kin-bad-config.json", "not valid JSON"});
  }
  // Found by fuzzing: a number beyond a double escaped as nlohmann's out_of_range.
  std::ofstream(bad, std::ios::trunc) << R"({"geometry": {"alpha": [1e400]}})";
  try {
    (void)load_robot_config(bad);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    expect_mentions(e.what(), {"krhr-kin-bad-config.json", "not valid JSON", "1e400"});
  }
  std::filesystem::remove(bad);
}

TEST(RobotConfig, RefusesAnUnknownSectionNamingItAndTheAllowedOnes) {
  json doc = default_doc();
  doc["server"] = json::object();
  expect_mentions(error_of(doc), {"test.json", "unknown section 'server'",
                                  "allowed: geometry, drives, sim, controller"});
  doc = default_doc();
  doc["controller"] = json::object();
  doc["sim"] = json::object();
  doc["drives"] = json::object();
  EXPECT_EQ(error_of(doc), "(no error)") << "the four sections are known";
}

TEST(RobotConfig, RefusesDeepNestingWithoutRecursingIntoIt) {
  // A million levels in a file: refused while parsing, before anything recurses into it.
  const auto file = std::filesystem::temp_directory_path() / "krhr-deep-config.json";
  {
    std::ofstream out(file);
    out << R"({"geometry": )" << default_doc()["geometry"].dump() << R"(, "drives": {"x": )";
    out << std::string(1'000'000, '[') << std::string(1'000'000, ']') << "}}";
  }
  try {
    (void)load_robot_config(file);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    expect_mentions(e.what(), {"krhr-deep-config.json", "nested more than 16 deep"});
  }
  std::filesystem::remove(file);
  // An already parsed document is measured without recursion too; 16 levels are fine.
  json doc = default_doc();
  json deep = json::array();
  for (int i = 0; i < 14; ++i)
    deep = json::array({deep});
  doc["drives"] = {{"x", deep}};  // 1 (document) + 1 (drives) + 15 = 17 levels
  expect_mentions(error_of(doc), {"test.json", "nested more than 16 deep"});
  doc["drives"] = {{"x", deep[0]}};  // 16 levels (the drives parser judges the key itself)
  EXPECT_EQ(error_of(doc), "(no error)");
}

}  // namespace
}  // namespace krhr::config
