#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/app/cli_test_support.hpp"

namespace krhr::app {
namespace {

using nlohmann::json;
using test::config_arg;
using test::run_krhr;

std::vector<json> replies(const std::string& out) {
  std::vector<json> lines;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line))
    lines.push_back(json::parse(line));
  return lines;
}

const char* kHomeIk =
    R"({"op":"ik","p":[0,0,0.25],"Q":[[1,0,0],[0,1,0],[0,0,1]],"gripper_opening":0.04})";

TEST(KinCommand, IkAtHomeGivesTheHomeJointAnglesAndFkOfThemGivesHomeBack) {
  const auto first = run_krhr("kin " + config_arg(), std::string(kHomeIk) + "\n");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const auto ik = replies(first.out);
  ASSERT_EQ(ik.size(), 1u);
  ASSERT_TRUE(ik[0]["ok"].get<bool>()) << ik[0].dump();
  const std::vector<double> theta = ik[0]["theta"];
  ASSERT_EQ(theta.size(), 9u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(theta[3 * i], -0.13909594, 5e-9);
    EXPECT_NEAR(theta[3 * i + 1], 1.22193054, 5e-9);
    EXPECT_NEAR(theta[3 * i + 2], -0.20920769, 5e-9);
  }
  EXPECT_TRUE(ik[0]["valid"].get<bool>());
  EXPECT_NEAR(ik[0]["platform_margin"]["inv_cond"].get<double>(), 0.7071, 5e-5);
  EXPECT_NEAR(ik[0]["platform_margin"]["sigma_min"].get<double>(), 1.2247, 5e-5);
  EXPECT_NEAR(ik[0]["platform_margin"]["sigma_max"].get<double>(), 1.7321, 5e-5);
  ASSERT_EQ(ik[0]["legs"].size(), 3u);
  EXPECT_NEAR(ik[0]["legs"][0]["margins"]["I1"].get<double>(), 0.5737, 5e-5);
  EXPECT_TRUE(ik[0]["legs"][2]["branch_ok"].get<bool>());
  EXPECT_TRUE(ik[0]["legs"][2]["limits_ok"].get<bool>());
  EXPECT_EQ(ik[0]["J"].size(), 6u);
  EXPECT_EQ(ik[0]["K"][0].size(), 9u);
  EXPECT_EQ(ik[0]["forward_velocity_map"].size(), 6u);

  // The reply prints full precision: feeding theta back reproduces the pose to ~1e-12.
  const json fk_request = {{"op", "fk"}, {"theta", ik[0]["theta"]}};
  const auto second = run_krhr("kin " + config_arg(), fk_request.dump() + "\n");
  ASSERT_EQ(second.exit_code, 0);
  const auto fk = replies(second.out);
  ASSERT_EQ(fk.size(), 1u);
  ASSERT_TRUE(fk[0]["ok"].get<bool>()) << fk[0].dump();
  const std::vector<double> p = fk[0]["p"];
  EXPECT_NEAR(p[0], 0.0, 1e-12);
  EXPECT_NEAR(p[1], 0.0, 1e-12);
  EXPECT_NEAR(p[2], 0.25, 1e-12);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(fk[0]["Q"][r][c].get<double>(), r == c ? 1.0 : 0.0, 1e-12);
    }
  }
  EXPECT_NEAR(fk[0]["quat_wxyz"][0].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(fk[0]["gripper_opening"].get<double>(), 0.04, 1e-12);
  EXPECT_NEAR(fk[0]["gripper_offset"].get<double>(), 0.0, 1e-12);
  EXPECT_GE(fk[0]["iterations"].get<int>(), 0);
}

TEST(KinCommand, SeededFkReportsTheNewtonUpdates) {
  const auto ik = replies(run_krhr("kin " + config_arg(), std::string(kHomeIk) + "\n").out);
  const json seed = {{"p", {0.01, 0.0, 0.25}}, {"Q", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}};
  const json exact = {{"p", {0.0, 0.0, 0.25}}, {"Q", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}};
  const std::string in =
      json{{"op", "fk"}, {"theta", ik[0]["theta"]}, {"seed", seed}}.dump() + "\n" +
      json{{"op", "fk"}, {"theta", ik[0]["theta"]}, {"seed", exact}}.dump() + "\n";
  const auto fk = replies(run_krhr("kin " + config_arg(), in).out);
  ASSERT_EQ(fk.size(), 2u);
  EXPECT_GE(fk[0]["iterations"].get<int>(), 2);
  EXPECT_FALSE(fk[0]["cold_start"].get<bool>());
  EXPECT_NEAR(fk[0]["p"][0].get<double>(), 0.0, 1e-12);
  EXPECT_LE(fk[1]["iterations"].get<int>(), 1);
}

TEST(KinCommand, BadLinesAreAnsweredWithAnErrorAndTheNextLineStillAnswered) {
  const std::string in =
      std::string("{not json\n") + "\n" + "   \n" + R"({"op":"fly"})" + "\n" +
      R"({"op":"ik","p":[0,0,null],"Q":[[1,0,0],[0,1,0],[0,0,1]],"beta":[0,0,0]})" + "\n" +
      R"({"op":"ik","p":[0,0,0.25],"Q":[[1,0,0],[0,1,0],[0,0,1]],"beta":[0,"NaN",0]})" + "\n" +
      R"({"op":"ik","p":[0,0,0.25],"Q":[[1,0,0],[0,1,0]],"beta":[0,0,0]})" + "\n" +
      R"({"op":"ik","p":[0,0,0.25],"Q":[[1,0,0],[0,1,0],[0,0,3]],"beta":[0,0,0]})" + "\n" +
      R"({"op":"ik","p":[0,0,0.9],"Q":[[1,0,0],[0,1,0],[0,0,1]],"gripper_opening":0.04})" + "\n" +
      R"({"op":"fk","theta":[1,2,3]})" + "\n" + R"([1,2])" + "\n" +
      R"({"op":"ik_velocity","p":[0,0,0.25],"Q":[[1,0,0],[0,1,0],[0,0,1]],"gripper_opening":0.04,"t":[0,0,0,0,0,0]})" +
      "\n" + kHomeIk + "\n";
  const auto r = run_krhr("kin " + config_arg(), in);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = replies(r.out);
  ASSERT_EQ(out.size(), 11u);  // blank lines skipped
  const char* expected[10] = {
      "malformed JSON", "unknown op 'fly'", "'p[2]'", "'beta[1]'", "'Q'", "rotation",
      "reach",          "'theta'",          "object", "'beta_dot'"};
  for (int k = 0; k < 10; ++k) {
    EXPECT_FALSE(out[k]["ok"].get<bool>()) << k;
    EXPECT_NE(out[k]["error"].get<std::string>().find(expected[k]), std::string::npos)
        << k << ": " << out[k]["error"];
  }
  EXPECT_TRUE(out[10]["ok"].get<bool>());
}

TEST(KinCommand, IkVelocityReturnsNineJointRates) {
  const std::string in =
      R"({"op":"ik_velocity","p":[0,0,0.25],"Q":[[1,0,0],[0,1,0],[0,0,1]],"gripper_opening":0.04,"t":[0,0,0.1,0,0,0],"beta_dot":[0,0,0]})"
      "\n";
  const auto out = replies(run_krhr("kin " + config_arg(), in).out);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(out[0]["ok"].get<bool>()) << out[0].dump();
  const std::vector<double> rates = out[0]["theta_dot"];
  ASSERT_EQ(rates.size(), 9u);
  // A pure vertical translation at home is symmetric: the three legs move alike.
  for (int i = 1; i < 3; ++i) {
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(rates[3 * i + k], rates[k], 1e-12);
  }
}

TEST(KinCommand, OptionErrorsGiveUsageAndConfigErrorsAMessage) {
  const auto help = run_krhr("kin --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("usage: krhr kin"), std::string::npos);
  const auto bad = run_krhr("kin --frobnicate");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("usage"), std::string::npos);
  const auto none = run_krhr("kin");
  EXPECT_EQ(none.exit_code, 2);
  const auto missing = run_krhr("kin --config /nonexistent/robot.json");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("/nonexistent/robot.json"), std::string::npos);
}

TEST(KinCommand, GeneralParameterSetIsAccepted) {
  const auto r = run_krhr("kin " + config_arg("robot_general.json"), std::string(kHomeIk) + "\n");
  const auto out = replies(r.out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0]["ok"].get<bool>()) << out[0].dump();
}

}  // namespace
}  // namespace krhr::app
