#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tests/app/cli_test_support.hpp"

namespace krhr::app {
namespace {

using test::config_arg;
using test::run_krhr;

TEST(WorkspaceCommand, PrintsTheOrientationTableAsText) {
  const auto r = run_krhr("workspace " + config_arg());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* part : {"identity", "729 / 729", "100.0 %", "+90x", "78.7 %", "-90z", "99.5 %",
                           "all seven", "67.1 %", "+/-90 about x,y,z valid: yes"}) {
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
  }
}

TEST(WorkspaceCommand, PrintsTheTableAsJson) {
  const auto r = run_krhr("workspace --json " + config_arg());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["points"], 729);
  ASSERT_EQ(j["orientations"].size(), 7u);
  EXPECT_EQ(j["orientations"][0]["name"], "identity");
  EXPECT_NEAR(j["orientations"][1]["fraction"].get<double>(), 0.787, 0.005);
  EXPECT_NEAR(j["all"]["fraction"].get<double>(), 0.671, 0.005);
  EXPECT_TRUE(j["home_all_valid"].get<bool>());
}

TEST(WorkspaceCommand, RejectsBadOptionsAndMissingConfig) {
  EXPECT_EQ(run_krhr("workspace --bogus").exit_code, 2);
  EXPECT_EQ(run_krhr("workspace --config /nonexistent.json").exit_code, 1);
  EXPECT_EQ(run_krhr("workspace --help").exit_code, 0);
}

}  // namespace
}  // namespace krhr::app
