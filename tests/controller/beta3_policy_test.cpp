#include "control/controller/beta3_policy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "control/kinematics/angles.hpp"
#include "control/kinematics/gripper.hpp"
#include "control/kinematics/platform_jacobians.hpp"

namespace {

using krhr::controller::Beta3Policy;
using krhr::kin::Beta;

double margin(const krhr::kin::Geometry& g, double b1, double b2, double b3) {
  return krhr::kin::platform_margin_from_beta(g, Beta(b1, b2, b3)).inv_cond;
}

TEST(Beta3Policy, ConstantModeApproachesTheTargetAtTheRateLimit) {
  const auto g = krhr::kin::default_geometry();
  Beta3Policy policy;
  policy.reset(-1.2);
  const double target = -std::numbers::pi / 2;
  double previous = policy.target();
  for (int i = 0; i < 2000; ++i) {
    const double now = policy.update(g, false, target, 0.3, 0.001, g.beta_nom[0], g.beta_nom[1]);
    EXPECT_LE(std::abs(krhr::kin::wrap_angle(now - previous)), 0.3 * 0.001 + 1e-15);
    previous = now;
  }
  EXPECT_NEAR(policy.target(), target, 1e-12);
}

TEST(Beta3Policy, MaxMarginModeNeverEndsBelowTheConstantAndClimbsFromAPoorStart) {
  const auto g = krhr::kin::default_geometry();
  // Over the gripper range, starting from the constant of GEOMETRY.md 6.1, the climb never
  // loses margin against the constant.
  for (double opening : {0.0, 0.02, 0.04, 0.06, 0.08}) {
    const Beta b = krhr::kin::beta_from_gripper(g, opening, 0.0, g.beta_nom[2]);
    Beta3Policy policy;
    policy.reset(g.beta_nom[2]);
    for (int i = 0; i < 3000; ++i)
      policy.update(g, true, g.beta_nom[2], 0.3, 0.001, b[0], b[1]);
    EXPECT_GE(margin(g, b[0], b[1], policy.target()) + 1e-12, margin(g, b[0], b[1], g.beta_nom[2]))
        << "opening " << opening;
  }
  // From 150 degrees (worst margin 0.095 in the table of 6.1) it climbs to a better value.
  Beta3Policy policy;
  const double start = krhr::kin::deg_to_rad(150.0);
  policy.reset(start);
  for (int i = 0; i < 5000; ++i) {
    policy.update(g, true, g.beta_nom[2], 0.3, 0.001, g.beta_nom[0], g.beta_nom[1]);
  }
  EXPECT_GT(margin(g, g.beta_nom[0], g.beta_nom[1], policy.target()),
            margin(g, g.beta_nom[0], g.beta_nom[1], start) + 0.1);
}

}  // namespace
