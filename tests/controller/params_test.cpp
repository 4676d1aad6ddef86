#include "control/controller/params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

namespace {

using namespace krhr::controller;

TEST(Params, EveryParameterHasAUniqueNameAUnitRangeAndADefaultInsideIt) {
  std::set<std::string> names;
  for (const ParamInfo& p : param_table()) {
    EXPECT_TRUE(names.insert(std::string(p.name)).second) << p.name;
    EXPECT_LT(p.min, p.max) << p.name;
    EXPECT_GE(p.default_value, p.min) << p.name;
    EXPECT_LE(p.default_value, p.max) << p.name;
    EXPECT_FALSE(p.description.empty()) << p.name;
    EXPECT_EQ(param_from_name(p.name), p.id);
  }
  EXPECT_EQ(names.size(), kParamCount);
  EXPECT_FALSE(param_from_name("no_such_param").has_value());
}

TEST(Params, DefaultsPassTheirOwnChecks) {
  const ParamSet d = default_params();
  for (const ParamInfo& p : param_table()) {
    EXPECT_EQ(check_param(d, p.id, d[p.id]), ParamCheck::kOk) << p.name;
  }
}

TEST(Params, RefusesNonFiniteOutOfRangeAndInconsistentValues) {
  const ParamSet d = default_params();
  EXPECT_EQ(check_param(d, ParamId::kGuideDampingLinear, std::nan("")), ParamCheck::kNotFinite);
  EXPECT_EQ(check_param(d, ParamId::kTorqueLimit, 1.5), ParamCheck::kOutOfRange);
  EXPECT_EQ(check_param(d, ParamId::kTorqueLimit, -0.1), ParamCheck::kOutOfRange);
  EXPECT_EQ(check_param(d, ParamId::kBeta3Mode, 0.5), ParamCheck::kNotAnInteger);
  EXPECT_EQ(check_param(d, ParamId::kMarginStop, d[ParamId::kMarginWarn] + 0.01),
            ParamCheck::kInconsistent);
  EXPECT_EQ(check_param(d, ParamId::kMarginWarn, d[ParamId::kMarginStop]),
            ParamCheck::kInconsistent);
  EXPECT_EQ(check_param(d, ParamId::kContactTorque, d[ParamId::kCollisionTorque]),
            ParamCheck::kInconsistent);
}

}  // namespace
