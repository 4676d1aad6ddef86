// The live parameters at start: the previous runs' values over the configuration, each only if
// this station knows it and it passes the checks of a change.
#include "server/api/param_restore.hpp"

#include <gtest/gtest.h>

namespace krhr::server {
namespace {

using controller::ParamId;

store::LiveParam stored(const char* name, double value) {
  store::LiveParam p;
  p.name = name;
  p.value = value;
  return p;
}

TEST(ParamRestore, StoredValuesOverTheConfigurationAreRestored) {
  const controller::ParamSet configured = controller::default_params();
  const RestoredParams r = restore_params(
      configured, {stored("guide_damping_linear", 9.5), stored("hold_stiffness", 60.0)});
  EXPECT_EQ(r.values[ParamId::kGuideDampingLinear], 9.5);
  EXPECT_EQ(r.values[ParamId::kHoldStiffness], 60.0);
  EXPECT_EQ(r.restored, 1) << "a value equal to the configured one is not counted";
  ASSERT_EQ(r.lines.size(), 1u);
  EXPECT_NE(r.lines[0].find("guide_damping_linear 9.5 (configured 6)"), std::string::npos)
      << r.lines[0];
}

TEST(ParamRestore, UnknownNamesAndRefusedValuesKeepTheConfiguration) {
  const controller::ParamSet configured = controller::default_params();
  const RestoredParams r =
      restore_params(configured, {stored("removed_param", 1.0), stored("torque_limit", 7.0),
                                  stored("margin_stop", 0.35), stored("hold_damping", 0.4)});
  EXPECT_EQ(r.values[ParamId::kTorqueLimit], configured[ParamId::kTorqueLimit]);
  // margin_stop 0.35 would be above the configured margin_warn 0.30: kept at 0.20.
  EXPECT_EQ(r.values[ParamId::kMarginStop], configured[ParamId::kMarginStop]);
  EXPECT_EQ(r.values[ParamId::kHoldDamping], 0.4);
  EXPECT_EQ(r.restored, 1);
  std::string all;
  for (const auto& l : r.lines)
    all += l + "\n";
  EXPECT_NE(all.find("removed_param: not a parameter"), std::string::npos) << all;
  EXPECT_NE(all.find("torque_limit: stored value 7 refused"), std::string::npos) << all;
  EXPECT_NE(all.find("margin_stop: stored value 0.35 refused"), std::string::npos) << all;
}

TEST(ParamRestore, PartnersStoredTogetherAreRestoredTogether) {
  const controller::ParamSet configured = controller::default_params();
  const RestoredParams r =
      restore_params(configured, {stored("margin_stop", 0.35), stored("margin_warn", 0.45)});
  EXPECT_EQ(r.values[ParamId::kMarginStop], 0.35);
  EXPECT_EQ(r.values[ParamId::kMarginWarn], 0.45);
  EXPECT_EQ(r.restored, 2);
}

}  // namespace
}  // namespace krhr::server
