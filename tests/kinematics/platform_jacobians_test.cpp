#include "control/kinematics/platform_jacobians.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <functional>

#include "control/kinematics/gripper.hpp"
#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/platform_kinematics.hpp"
#include "tests/kinematics/kin_test_support.hpp"

namespace krhr::kin {
namespace {

Beta nominal_beta(const Geometry& g) {
  return {g.beta_nom[0], g.beta_nom[1], g.beta_nom[2]};
}

// The pose moved along twist t for time h: p + h p_dot, exp(h [omega]x) Q.
Pose moved(const Pose& x, const Twist& t, double h) {
  return Pose{x.p + h * t.head<3>(), test::rotation(h * Vector3d(t.tail<3>())) * x.Q};
}

// Twist that takes pose a to pose b in unit time (central-difference helper).
Twist twist_between(const Pose& a, const Pose& b) {
  Twist t;
  t.head<3>() = b.p - a.p;
  t.tail<3>() = test::rotation_vector(b.Q * a.Q.transpose());
  return t;
}

// Constraint values (|a_i|^2 / 2, n . a_i) of the pose with the S centres held fixed.
Vector6d constraints(const Geometry& g, const Pose& x, const PerLeg3d& r) {
  PerLeg3d joints;
  platform_joints(g, x, joints);
  Vector6d c;
  for (int i = 0; i < 3; ++i) {
    const Vector3d a = joints[i] - r[i];
    c[2 * i] = 0.5 * a.squaredNorm();
    c[2 * i + 1] = x.Q.col(2).dot(a);
  }
  return c;
}

TEST(PlatformJacobians, JMatchesFiniteDifferencesOfTheConstraints) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    double worst = 0;
    for (const test::PoseSample& x : test::random_valid_poses(g, 50, 31)) {
      KinematicsState s;
      ASSERT_EQ(solve_ik(g, x.pose, x.beta, s), KinStatus::kOk);
      const PerLeg3d r{s.legs[0].r, s.legs[1].r, s.legs[2].r};
      Matrix6d fd;
      const double h = 1e-6;
      for (int k = 0; k < 6; ++k) {
        const Twist t = Twist::Unit(k);
        fd.col(k) =
            (constraints(g, moved(x.pose, t, h), r) - constraints(g, moved(x.pose, t, -h), r)) /
            (2 * h);
      }
      worst = std::max(worst, test::relative_error(s.J, fd));
    }
    EXPECT_LT(worst, 1e-9);
  }
}

TEST(PlatformJacobians, KMatchesFiniteDifferencesThroughTheLegFk) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    double worst = 0;
    for (const test::PoseSample& x : test::random_valid_poses(g, 50, 32)) {
      KinematicsState s;
      ASSERT_EQ(solve_ik(g, x.pose, x.beta, s), KinStatus::kOk);
      // J t = K th_dot: K = -d(constraints)/d(theta) with the pose held fixed.
      Matrix69d fd;
      const double h = 1e-6;
      for (int k = 0; k < 9; ++k) {
        PerLeg3d rp;
        PerLeg3d rm;
        for (int i = 0; i < 3; ++i) {
          LegState lp;
          LegState lm;
          ASSERT_EQ(leg_fk(g, i, leg_theta(s.theta + h * Theta::Unit(k), i), lp), KinStatus::kOk);
          ASSERT_EQ(leg_fk(g, i, leg_theta(s.theta - h * Theta::Unit(k), i), lm), KinStatus::kOk);
          rp[i] = lp.r;
          rm[i] = lm.r;
        }
        fd.col(k) = -(constraints(g, x.pose, rp) - constraints(g, x.pose, rm)) / (2 * h);
      }
      worst = std::max(worst, test::relative_error(s.K, fd));
    }
    EXPECT_LT(worst, 1e-8);
  }
}

TEST(PlatformJacobians, ForwardVelocityMapAndBetaRatesMatchFiniteDifferencesOfTheFullFk) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    double worst_map = 0;
    double worst_beta = 0;
    double worst_jt = 0;
    for (const test::PoseSample& x : test::random_valid_poses(g, 40, 33)) {
      KinematicsState s;
      ASSERT_EQ(solve_ik(g, x.pose, x.beta, s), KinStatus::kOk);
      Matrix69d fd;
      Eigen::Matrix<double, 3, 9> fd_beta;
      const double h = 1e-6;
      for (int k = 0; k < 9; ++k) {
        KinematicsState plus;
        KinematicsState minus;
        plus.pose = minus.pose = x.pose;
        plus.tracking = minus.tracking = true;
        ASSERT_EQ(update_from_joints(g, s.theta + h * Theta::Unit(k), plus), KinStatus::kOk);
        ASSERT_EQ(update_from_joints(g, s.theta - h * Theta::Unit(k), minus), KinStatus::kOk);
        fd.col(k) = twist_between(minus.pose, plus.pose) / (2 * h);
        for (int i = 0; i < 3; ++i) {
          fd_beta(i, k) = wrap_angle(plus.beta[i] - minus.beta[i]) / (2 * h);
        }
      }
      worst_map = std::max(worst_map, test::relative_error(s.forward_velocity_map, fd));
      worst_jt = std::max(worst_jt, test::relative_error(s.J * fd, s.K));
      Eigen::Matrix<double, 3, 9> beta_map;
      for (int k = 0; k < 9; ++k) {
        Twist t;
        Beta bd;
        forward_velocity(g, s, Theta::Unit(k), t, bd);
        EXPECT_LT((t - s.forward_velocity_map.col(k)).norm(), 1e-14);
        beta_map.col(k) = bd;
      }
      worst_beta = std::max(worst_beta, test::relative_error(beta_map, fd_beta));
    }
    EXPECT_LT(worst_map, 5e-8);
    EXPECT_LT(worst_jt, 1e-8);
    EXPECT_LT(worst_beta, 5e-8);
  }
}

TEST(PlatformJacobians, InverseVelocityMatchesFiniteDifferencesOfTheIk) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    double worst = 0;
    double worst_round_trip = 0;
    std::mt19937 rng(6);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (const test::PoseSample& x : test::random_valid_poses(g, 40, 34)) {
      KinematicsState s;
      ASSERT_EQ(solve_ik(g, x.pose, x.beta, s), KinStatus::kOk);
      Twist t;
      for (int k = 0; k < 6; ++k)
        t[k] = u(rng) * (k < 3 ? 0.1 : 1.0);
      const Beta beta_dot(u(rng), u(rng), u(rng));
      Theta theta_dot;
      ASSERT_EQ(inverse_velocity(g, s, t, beta_dot, theta_dot), KinStatus::kOk);
      const double h = 1e-6;
      KinematicsState plus;
      KinematicsState minus;
      ASSERT_EQ(solve_ik(g, moved(x.pose, t, h), x.beta + h * beta_dot, plus), KinStatus::kOk);
      ASSERT_EQ(solve_ik(g, moved(x.pose, t, -h), x.beta - h * beta_dot, minus), KinStatus::kOk);
      const Theta fd = (plus.theta - minus.theta) / (2 * h);
      worst = std::max(worst, test::relative_error(theta_dot, fd));
      // Forward velocity of the result gives (t, beta_dot) back.
      Twist t_back;
      Beta bd_back;
      forward_velocity(g, s, theta_dot, t_back, bd_back);
      worst_round_trip = std::max({worst_round_trip, test::relative_error(t_back, t),
                                   test::relative_error(bd_back, beta_dot)});
    }
    EXPECT_LT(worst, 1e-8);
    EXPECT_LT(worst_round_trip, 1e-11);
  }
}

TEST(PlatformJacobians, GripperRatesFollowTheBetaRates) {
  const Geometry g = default_geometry();
  const Beta beta0 = beta_from_gripper(g, 0.03, 0.002, 4.5);
  const Beta beta_dot(0.3, -0.1, 0.7);
  const double h = 1e-6;
  const GripperState plus = gripper_from_beta(g, beta0 + h * beta_dot);
  const GripperState minus = gripper_from_beta(g, beta0 - h * beta_dot);
  const GripperState rate = gripper_rates_from_beta_rates(g, beta_dot);
  EXPECT_NEAR(rate.opening_m, (plus.opening_m - minus.opening_m) / (2 * h), 1e-9);
  EXPECT_NEAR(rate.offset_m, (plus.offset_m - minus.offset_m) / (2 * h), 1e-9);
  const Beta back = beta_rates_from_gripper_rates(g, rate.opening_m, rate.offset_m, 0.7);
  EXPECT_LT((back - beta_dot).norm(), 1e-15);
}

TEST(PlatformJacobians, HomeMarginIsTheSpecifiedInverseConditionNumber) {
  const Geometry g = default_geometry();
  KinematicsState s;
  ASSERT_EQ(solve_ik(g, Pose{g.home_p, Matrix3d::Identity()}, nominal_beta(g), s), KinStatus::kOk);
  EXPECT_NEAR(s.platform_margin.inv_cond, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(s.platform_margin.sigma_min, std::sqrt(1.5), 1e-12);
  EXPECT_NEAR(s.platform_margin.sigma_max, std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(s.platform_margin.inv_cond, 0.7071, 5e-5);
}

TEST(PlatformJacobians, MarginAgreesWithAFullSingularValueDecomposition) {
  const Geometry g = default_geometry();
  std::vector<Beta> betas;
  for (const test::PoseSample& x : test::random_valid_poses(g, 50, 36))
    betas.push_back(x.beta);
  for (double eps : {0.3, 0.03, 3e-3, 1e-3, 3e-4, 1e-6, 1e-9}) {
    betas.push_back(Beta(g.psi[0] + eps, g.psi[1] + eps, g.psi[2] + eps));
  }
  for (const Beta& beta : betas) {
    KinematicsState s;
    ASSERT_NE(solve_ik(g, Pose{g.home_p, Matrix3d::Identity()}, beta, s), KinStatus::kUnreachable);
    const Eigen::JacobiSVD<Matrix6d> svd(s.J_n);
    const auto& sv = svd.singularValues();
    EXPECT_NEAR(s.platform_margin.sigma_max, sv[0], 1e-13);
    EXPECT_NEAR(s.platform_margin.sigma_min, sv[5], 1e-12);
    EXPECT_NEAR(s.platform_margin.inv_cond, sv[5] / sv[0], 1e-12);
  }
}

TEST(PlatformJacobians, MarginDependsOnlyOnBeta) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    for (const test::PoseSample& x : test::random_valid_poses(g, 30, 35)) {
      KinematicsState s;
      ASSERT_EQ(solve_ik(g, x.pose, x.beta, s), KinStatus::kOk);
      const PlatformMargin m = platform_margin_from_beta(g, x.beta);
      EXPECT_NEAR(s.platform_margin.inv_cond, m.inv_cond, 1e-12);
      EXPECT_NEAR(s.platform_margin.sigma_min, m.sigma_min, 1e-12);
      EXPECT_NEAR(s.platform_margin.sigma_max, m.sigma_max, 1e-12);
    }
  }
}

TEST(PlatformJacobians, BetaThreeScanReproducesTheWorstMarginTable) {
  const Geometry g = default_geometry();
  const double expected[12] = {0.000, 0.111, 0.251, 0.274, 0.305, 0.095,
                               0.000, 0.104, 0.357, 0.408, 0.362, 0.110};
  const int n = 21;  // grid over the gripper box, corners included
  for (int k = 0; k < 12; ++k) {
    double worst = 1.0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const Beta beta(g.beta_nom[0] - 0.5 + 1.0 * i / (n - 1),
                        g.beta_nom[1] - 0.5 + 1.0 * j / (n - 1), deg_to_rad(30.0 * k));
        worst = std::min(worst, platform_margin_from_beta(g, beta).inv_cond);
      }
    }
    EXPECT_NEAR(worst, expected[k], 5e-4) << "beta_3 = " << 30 * k << " deg";
  }
}

TEST(PlatformJacobians, SymmetricOpeningMarginsMatchTheGripperTable) {
  const Geometry g = default_geometry();
  const double opening[5] = {0.0, 0.02, 0.04, 0.06, 0.08};
  const double expected[5] = {0.408, 0.578, 0.707, 0.578, 0.409};
  for (int k = 0; k < 5; ++k) {
    const Beta beta = beta_from_gripper(g, opening[k], 0.0, g.beta_nom[2]);
    EXPECT_NEAR(platform_margin_from_beta(g, beta).inv_cond, expected[k], 5e-4)
        << "g = " << opening[k];
  }
}

// Ratio test: the margin is linear in eps and vanishes at eps = 0.
void expect_linear_to_zero(const Geometry& g, const std::function<Beta(double)>& beta_of) {
  const double m0 = platform_margin_from_beta(g, beta_of(0.0)).inv_cond;
  const double m1 = platform_margin_from_beta(g, beta_of(0.003)).inv_cond;
  const double m2 = platform_margin_from_beta(g, beta_of(0.03)).inv_cond;
  EXPECT_LT(m0, 1e-14);
  EXPECT_GT(m1, 1e-4);
  EXPECT_NEAR(m2 / m1, 10.0, 0.1);
}

TEST(PlatformJacobians, ConcurrentLinesDriveTheMarginLinearlyToZero) {
  const Geometry g = default_geometry();
  auto beta_of = [&](double eps) { return Beta(g.psi[0] + eps, g.psi[1] + eps, g.psi[2] + eps); };
  const double eps[4] = {0.3, 0.03, 0.003, 0.0};
  const double expected[4] = {2.7e-1, 2.7e-2, 2.7e-3, 0.0};
  for (int k = 0; k < 4; ++k) {
    const double m = platform_margin_from_beta(g, beta_of(eps[k])).inv_cond;
    EXPECT_NEAR(m, expected[k], 0.06 * expected[k] + 1e-14) << "eps = " << eps[k];
  }
  expect_linear_to_zero(g, beta_of);
  KinematicsState s;
  EXPECT_EQ(solve_ik(g, Pose{g.home_p, Matrix3d::Identity()}, beta_of(0.0), s),
            KinStatus::kPlatformSingular);
  EXPECT_TRUE(s.forward_velocity_map.isZero());
  EXPECT_FALSE(s.valid);
}

TEST(PlatformJacobians, ParallelLinesDriveTheMarginLinearlyToZero) {
  const Geometry g = default_geometry();
  expect_linear_to_zero(g, [](double eps) { return Beta(1.0, 1.0, 1.0 + eps); });
}

TEST(PlatformJacobians, CollinearSCentresDriveTheMarginLinearlyToZero) {
  Geometry g = default_geometry();
  g.l4 = 0.08;  // long enough that all three S centres reach the line x' = 0
  // r_i = d_i + l4 (cos beta_i, sin beta_i) with x'(r_i) = 0.
  const double b1 = std::acos(-g.leg[0].d.x() / g.l4);
  const double b2 = std::acos(-g.leg[1].d.x() / g.l4);
  const double b3 = -std::acos(-g.leg[2].d.x() / g.l4);
  auto beta_of = [&](double eps) { return Beta(b1, b2 + eps, b3); };
  PerLeg3d r;
  s_centres(g, Pose{}, beta_of(0.0), r);
  Vector3d n;
  EXPECT_EQ(platform_normal(r, n), KinStatus::kCollinearSCentres);
  expect_linear_to_zero(g, beta_of);
}

}  // namespace
}  // namespace krhr::kin
