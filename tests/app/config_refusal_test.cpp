// Configurations the station refuses, with a message naming the file, the key and why, and
// exit code 1, never a crash (issue 13): nesting a million deep, an unknown section, initial
// parameters that would let the platform fall.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/app/cli_test_support.hpp"

namespace krhr::app {
namespace {

nlohmann::json robot() {
  std::ifstream in(std::string(KRHR_SOURCE_DIR) + "/config/robot.json");
  return nlohmann::json::parse(in);
}

test::RunResult run_with(const std::string& name, const std::string& text) {
  const auto file = test::scratch_dir() / name;
  std::ofstream(file) << text;
  const auto db = test::scratch_dir() / (name + ".db");
  return test::run_krhr("--sim --port 0 --duration 0.2 --print-hz 0 --db '" + db.string() +
                        "' --config '" + file.string() + "'");
}

TEST(ConfigRefusal, ANestingAMillionDeepIsRefusedWithoutACrash) {
  std::string text = R"({"geometry": )" + robot()["geometry"].dump() + R"(, "sim": {"x": )";
  text += std::string(1'000'000, '[') + std::string(1'000'000, ']') + "}}";
  const auto r = run_with("deep.json", text);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("deep.json: arrays and objects nested more than 16 deep"), std::string::npos)
      << r.err.substr(0, 400);
}

TEST(ConfigRefusal, AnUnknownSectionIsRefusedNamingTheAllowedOnes) {
  nlohmann::json doc = robot();
  doc["servre"] = {{"port", 8080}};
  const auto r = run_with("section.json", doc.dump());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("section.json: unknown section 'servre' (allowed: geometry, drives, sim, "
                       "controller)"),
            std::string::npos)
      << r.err;
}

TEST(ConfigRefusal, InitialParametersThatWouldDropThePlatformAreRefused) {
  for (const char* name : {"torque_limit", "hold_stiffness", "guide_stiffness"}) {
    nlohmann::json doc = robot();
    doc["controller"] = {{"params", {{name, 0}}}};
    const auto r = run_with(std::string(name) + ".json", doc.dump());
    EXPECT_EQ(r.exit_code, 1) << name;
    EXPECT_NE(r.err.find("controller.params." + std::string(name) + " = 0 is invalid: " + name +
                         " 0 is below"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.out.find("operator station at"), std::string::npos) << "it never started";
  }
  nlohmann::json doc = robot();
  doc["controller"] = {{"params", {{"torque_limit", 0.5}}}};  // above 0.383 N m: fine
  const auto r = run_with("fine.json", doc.dump());
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace krhr::app
