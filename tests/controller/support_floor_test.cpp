// The floors of the parameters that carry the platform (issue 13): derived from the gravity
// torque where the robot is, refusing every value below them (0, -0.0, denormals, NaN), and the
// clamp that never cuts into the gravity torque.
#include "control/controller/support_floor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "control/config/support_check.hpp"
#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/statics.hpp"

namespace {

using namespace krhr;
using namespace krhr::controller;

// The largest gravity torque at home, computed here from the model (IK, J^-1 K, payload).
double need_at_home(const ControllerConfig& c) {
  const kin::Geometry g = kin::default_geometry();
  kin::Pose home;
  home.p = g.home_p;
  kin::KinematicsState s;
  EXPECT_EQ(kin::solve_ik_gripper(g, home, g.grip_g0, 0.0, -M_PI / 2, s), kin::KinStatus::kOk);
  const kin::Theta tau = kin::gravity_compensation_torques(s, c.payload);
  return tau.cwiseAbs().maxCoeff();
}

TEST(SupportFloor, FloorsFollowFromTheGravityTorqueAndAFreeFallOfTwoMillimetres) {
  const double need = 0.35;
  const SupportFloors f = support_floors(need);
  EXPECT_DOUBLE_EQ(f.torque_limit_Nm, 1.1 * need);
  // t = sqrt(2 h / g) = 20.2 ms for h = 2 mm.
  EXPECT_NEAR(f.torque_rate_Nm_s, 1.1 * need / std::sqrt(2 * 0.002 / 9.81), 1e-9);
  EXPECT_NEAR(f.stiffness_Nm_rad, 0.1 * need / 0.01, 1e-12);
  kin::Theta g = kin::Theta::Zero();
  g[4] = -need;
  g[2] = 0.1;
  EXPECT_DOUBLE_EQ(support_need_Nm(g), need);
}

TEST(SupportFloor, RefusesZeroNegativeZeroDenormalsAndNaNNamingTheFloor) {
  const SupportFloors f = support_floors(0.348);
  char message[160];
  const double tiny = std::numeric_limits<double>::denorm_min();
  const double underflow = nlohmann::json::parse("1e-400").get<double>();  // what a client sends
  for (const double v : {0.0, -0.0, tiny, underflow, std::nan(""), 0.38}) {
    EXPECT_FALSE(support_allows(f, ParamId::kTorqueLimit, v, message, sizeof message)) << v;
    EXPECT_NE(std::string(message).find("torque_limit"), std::string::npos) << message;
    EXPECT_NE(std::string(message).find("0.383 N m"), std::string::npos) << message;
  }
  EXPECT_TRUE(support_allows(f, ParamId::kTorqueLimit, 0.384, message, sizeof message));
  EXPECT_FALSE(support_allows(f, ParamId::kHoldStiffness, 0.0, message, sizeof message));
  EXPECT_FALSE(support_allows(f, ParamId::kGuideStiffness, 3.0, message, sizeof message));
  EXPECT_TRUE(support_allows(f, ParamId::kGuideStiffness, 3.5, message, sizeof message));
  EXPECT_FALSE(support_allows(f, ParamId::kTorqueRateLimit, 1.0, message, sizeof message));
  EXPECT_TRUE(support_allows(f, ParamId::kTorqueRateLimit, 19.0, message, sizeof message));
  // Parameters that do not carry the platform have no floor.
  EXPECT_TRUE(support_allows(f, ParamId::kGuideDampingLinear, 0.0, message, sizeof message));
  EXPECT_TRUE(support_allows(f, ParamId::kJogSpeedLinear, 0.001, message, sizeof message));
}

TEST(SupportFloor, TheDefaultsClearTheirFloorsAtHomeAndTheClampCarriesTheWeight) {
  const ControllerConfig c;
  const double need = need_at_home(c);
  std::printf(
      "[ figures  ] gravity torque at home %.4f N m: floors torque_limit %.4f N m, "
      "torque_rate_limit %.1f N m/s, hold/guide stiffness %.2f N m/rad\n",
      need, support_floors(need).torque_limit_Nm, support_floors(need).torque_rate_Nm_s,
      support_floors(need).stiffness_Nm_rad);
  char message[160];
  EXPECT_EQ(first_unsupported(support_floors(need), default_params(), message, sizeof message),
            ParamId::kCount)
      << message;
  // The live limit (even 0) never clamps below 1.1 x the joint's gravity torque, nor above the
  // motors' peak.
  EXPECT_DOUBLE_EQ(support_clamp_Nm(0.0, -0.3, 1.03), 1.1 * 0.3);
  EXPECT_DOUBLE_EQ(support_clamp_Nm(0.8, 0.3, 1.03), 0.8);
  EXPECT_DOUBLE_EQ(support_clamp_Nm(0.5, 2.0, 1.03), 1.03);
  EXPECT_DOUBLE_EQ(support_clamp_Nm(0.5, std::nan(""), 1.03), 0.5);
}

std::string start_error(const ControllerConfig& c) {
  const kin::Geometry g = kin::default_geometry();
  const std::vector<double> parking(9, 0.0);  // not a pose the FK solves: home decides
  try {
    config::check_start_support(g, parking, c, "robot.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

TEST(SupportFloor, TheConfigurationIsCheckedAtTheStartPose) {
  ControllerConfig c;
  EXPECT_EQ(start_error(c), "");
  c.params[ParamId::kTorqueLimit] = 0.0;
  EXPECT_NE(start_error(c).find("robot.json: controller.params.torque_limit = 0 is invalid"),
            std::string::npos)
      << start_error(c);
  c = ControllerConfig{};
  c.params[ParamId::kHoldStiffness] = 1.0;
  EXPECT_NE(start_error(c).find("controller.params.hold_stiffness"), std::string::npos);
  c = ControllerConfig{};
  c.stop_torque_limit_Nm = 0.2;
  EXPECT_NE(start_error(c).find("controller.stop_torque_limit_Nm = 0.2"), std::string::npos)
      << start_error(c);
  c = ControllerConfig{};
  c.payload.mass_kg = 2.0;  // 5 x the weight: more than the motors' peak at home
  EXPECT_NE(start_error(c).find("controller.payload_mass_kg = 2"), std::string::npos)
      << start_error(c);
}

}  // namespace
