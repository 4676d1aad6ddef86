#include "control/kinematics/platform_kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "control/kinematics/kinematics_state.hpp"
#include "tests/kinematics/kin_test_support.hpp"

namespace krhr::kin {
namespace {

Beta nominal_beta(const Geometry& g) {
  return {g.beta_nom[0], g.beta_nom[1], g.beta_nom[2]};
}

Pose home(const Geometry& g) {
  return Pose{g.home_p, Matrix3d::Identity()};
}

TEST(PlatformKinematics, HomePoseGivesTheSpecifiedSCentresAndJointAngles) {
  const Geometry g = default_geometry();
  KinematicsState s;
  ASSERT_EQ(solve_ik(g, home(g), nominal_beta(g), s), KinStatus::kOk);
  EXPECT_LT((s.legs[0].r - Vector3d(0.06031089, -0.03446152, 0.25)).norm(), 1e-8);
  EXPECT_LT((s.legs[1].r - Vector3d(-0.00031089, 0.06946152, 0.25)).norm(), 1e-8);
  EXPECT_LT((s.legs[2].r - Vector3d(-0.06, -0.035, 0.25)).norm(), 1e-15);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.theta[3 * i + 0], -0.13909594, 5e-9);
    EXPECT_NEAR(s.theta[3 * i + 1], 1.22193054, 5e-9);
    EXPECT_NEAR(s.theta[3 * i + 2], -0.20920769, 5e-9);
  }
  EXPECT_NEAR(s.theta[0] * 180.0 / std::numbers::pi, -7.9696, 5e-5);
  EXPECT_TRUE(s.valid);
  EXPECT_NEAR(s.gripper.opening_m, 0.04, 1e-17);
  EXPECT_NEAR(s.gripper.offset_m, 0.0, 1e-17);
  // Platform joints p + Q d_i lie at R_p from p, l4 from the S centres.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR((s.platform_joints[i] - s.pose.p).norm(), g.R_p, 1e-15);
    EXPECT_NEAR((s.platform_joints[i] - s.legs[i].r).norm(), g.l4, 1e-15);
  }
}

TEST(PlatformKinematics, FkOfIkReturnsThePoseForRandomValidPosesOfBothSets) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    double worst_pose = 0;
    double worst_beta = 0;
    for (const test::PoseSample& x : test::random_valid_poses(g, 200, 21)) {
      KinematicsState ik;
      ASSERT_EQ(solve_ik(g, x.pose, x.beta, ik), KinStatus::kOk);
      KinematicsState fk;
      fk.pose = x.pose;  // exact seed: tracking from the true pose
      fk.tracking = true;
      ASSERT_EQ(update_from_joints(g, ik.theta, fk), KinStatus::kOk);
      worst_pose = std::max({worst_pose, (fk.pose.p - x.pose.p).cwiseAbs().maxCoeff(),
                             (fk.pose.Q - x.pose.Q).cwiseAbs().maxCoeff()});
      for (int i = 0; i < 3; ++i) {
        worst_beta = std::max(worst_beta, std::abs(wrap_angle(fk.beta[i] - x.beta[i])));
      }
      EXPECT_EQ(fk.fk_iterations, 0);
    }
    EXPECT_LE(worst_pose, 1.1e-11);
    EXPECT_LE(worst_beta, 3.1e-11);
  }
}

TEST(PlatformKinematics, IkOfFkReturnsTheJointAngles) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    for (const test::PoseSample& x : test::random_valid_poses(g, 100, 5)) {
      KinematicsState ik;
      ASSERT_EQ(solve_ik(g, x.pose, x.beta, ik), KinStatus::kOk);
      KinematicsState fk;
      ASSERT_EQ(update_from_joints(g, ik.theta, fk), KinStatus::kOk);
      KinematicsState ik2;
      ASSERT_EQ(solve_ik(g, fk.pose, fk.beta, ik2), KinStatus::kOk);
      EXPECT_LT((ik2.theta - ik.theta).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
}

TEST(PlatformKinematics, ColdStartFindsTheTruePoseOfRandomValidPoses) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    int found = 0;
    const auto samples = test::random_valid_poses(g, 400, 99);
    for (const test::PoseSample& x : samples) {
      KinematicsState ik;
      ASSERT_EQ(solve_ik(g, x.pose, x.beta, ik), KinStatus::kOk);
      KinematicsState fk;  // no history: cold start
      ASSERT_EQ(update_from_joints(g, ik.theta, fk), KinStatus::kOk);
      EXPECT_TRUE(fk.fk_cold_start);
      const bool same = (fk.pose.p - x.pose.p).norm() < 1e-10 &&
                        (fk.pose.Q - x.pose.Q).cwiseAbs().maxCoeff() < 1e-10;
      found += same ? 1 : 0;
    }
    EXPECT_EQ(found, static_cast<int>(samples.size()));
  }
}

TEST(PlatformKinematics, NewtonFromASeedOneCentimetreAndFiveDegreesOffConverges) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    std::mt19937 rng(4);
    std::normal_distribution<double> n(0.0, 1.0);
    for (const test::PoseSample& x : test::random_valid_poses(g, 100, 8)) {
      KinematicsState ik;
      ASSERT_EQ(solve_ik(g, x.pose, x.beta, ik), KinStatus::kOk);
      const Vector3d dp = Vector3d(n(rng), n(rng), n(rng)).normalized() * 0.01;
      const Vector3d axis = Vector3d(n(rng), n(rng), n(rng)).normalized();
      Pose seed{x.pose.p + dp, test::rotation(deg_to_rad(5.0), axis) * x.pose.Q};
      PerLeg3d r{ik.legs[0].r, ik.legs[1].r, ik.legs[2].r};
      Pose pose;
      int iterations = -1;
      ASSERT_EQ(platform_fk_newton(g, r, seed, pose, iterations), KinStatus::kOk);
      EXPECT_GE(iterations, 4);  // reference: 4-6
      EXPECT_LE(iterations, 6);
      EXPECT_LT((pose.p - x.pose.p).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_LT((pose.Q - x.pose.Q).cwiseAbs().maxCoeff(), 1e-10);
      Beta beta;
      redundant_angles(g, pose, r, beta);
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(wrap_angle(beta[i] - x.beta[i]), 0.0, 1e-10);
    }
  }
}

TEST(PlatformKinematics, IterationCountIsZeroWhenTheSeedMeetsTheTolerance) {
  const Geometry g = default_geometry();
  PerLeg3d r;
  s_centres(g, home(g), nominal_beta(g), r);
  Pose pose;
  int iterations = -1;
  ASSERT_EQ(platform_fk_newton(g, r, home(g), pose, iterations), KinStatus::kOk);
  EXPECT_EQ(iterations, 0);
}

TEST(PlatformKinematics, NewtonMatrixMatchesFiniteDifferencesOfTheResidual) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    double worst = 0;
    for (const test::PoseSample& x : test::random_valid_poses(g, 30, 2)) {
      PerLeg3d r;
      s_centres(g, x.pose, x.beta, r);
      Vector3d q_z;
      ASSERT_EQ(platform_normal(r, q_z), KinStatus::kOk);
      // Away from the solution, so that every term of F matters.
      Vector9d x0 = newton_unknowns(x.pose) + 0.01 * Vector9d::LinSpaced(-1.0, 1.0);
      Matrix9d F;
      newton_matrix(g, r, q_z, x0, F);
      Matrix9d fd;
      const double h = 1e-6;
      for (int k = 0; k < 9; ++k) {
        Vector9d fp;
        Vector9d fm;
        newton_residual(g, r, q_z, x0 + h * Vector9d::Unit(k), fp);
        newton_residual(g, r, q_z, x0 - h * Vector9d::Unit(k), fm);
        fd.col(k) = (fp - fm) / (2 * h);
      }
      worst = std::max(worst, test::relative_error(F, fd));
    }
    EXPECT_LT(worst, 1e-8);
  }
}

TEST(PlatformKinematics, ResidualVanishesAtTheTruePose) {
  const Geometry g = general_geometry();
  for (const test::PoseSample& x : test::random_valid_poses(g, 20, 3)) {
    PerLeg3d r;
    s_centres(g, x.pose, x.beta, r);
    Vector3d q_z;
    ASSERT_EQ(platform_normal(r, q_z), KinStatus::kOk);
    EXPECT_LT((q_z - x.pose.Q.col(2)).norm(), 1e-14);  // eq. 17 gives +n
    Vector9d f;
    newton_residual(g, r, q_z, newton_unknowns(x.pose), f);
    EXPECT_LT(newton_error_m(g, f), 1e-15);
  }
}

TEST(PlatformKinematics, IkRejectsNonFiniteInputAndNonOrthonormalQ) {
  const Geometry g = default_geometry();
  KinematicsState s;
  Pose pose = home(g);
  pose.p.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solve_ik(g, pose, nominal_beta(g), s), KinStatus::kNotFinite);
  EXPECT_FALSE(s.valid);
  Beta beta = nominal_beta(g);
  beta[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(solve_ik(g, home(g), beta, s), KinStatus::kNotFinite);
  pose = home(g);
  pose.Q(0, 1) = 1e-6;
  EXPECT_EQ(solve_ik(g, pose, nominal_beta(g), s), KinStatus::kNotOrthonormal);
  pose.Q = -Matrix3d::Identity();  // orthogonal but a reflection
  EXPECT_EQ(solve_ik(g, pose, nominal_beta(g), s), KinStatus::kNotOrthonormal);
  pose.Q = Matrix3d::Identity();
  pose.Q(0, 0) = 1.0 + 1e-11;  // within the tolerance
  EXPECT_EQ(solve_ik(g, pose, nominal_beta(g), s), KinStatus::kOk);
  EXPECT_FALSE(to_string(KinStatus::kNotOrthonormal).empty());
}

TEST(PlatformKinematics, IkReportsAnUnreachablePose) {
  const Geometry g = default_geometry();
  KinematicsState s;
  EXPECT_EQ(solve_ik(g, Pose{Vector3d(0, 0, 0.6), Matrix3d::Identity()}, nominal_beta(g), s),
            KinStatus::kUnreachable);
  EXPECT_FALSE(s.valid);
  EXPECT_NE(to_string(KinStatus::kUnreachable).find("acos"), std::string_view::npos);
}

TEST(PlatformKinematics, FkReportsCollinearSCentres) {
  PerLeg3d r{Vector3d(0, 0, 0.2), Vector3d(0.05, 0.01, 0.2), Vector3d(0.1, 0.02, 0.2)};
  Vector3d n;
  EXPECT_EQ(platform_normal(r, n), KinStatus::kCollinearSCentres);
  r[2] = r[1];
  EXPECT_EQ(platform_normal(r, n), KinStatus::kCollinearSCentres);
  const Geometry g = default_geometry();
  Pose pose;
  int it = 0;
  EXPECT_EQ(platform_fk_newton(g, r, home(g), pose, it), KinStatus::kCollinearSCentres);
}

TEST(PlatformKinematics, NewtonGivesUpAfterThirtyUpdates) {
  const Geometry g = default_geometry();
  // S centres too far apart for any platform: the residual cannot vanish.
  PerLeg3d r{Vector3d(0.3, 0, 0.2), Vector3d(-0.15, 0.26, 0.2), Vector3d(-0.15, -0.26, 0.2)};
  Pose pose;
  int it = 0;
  EXPECT_EQ(platform_fk_newton(g, r, home(g), pose, it), KinStatus::kNotConverged);
  EXPECT_EQ(it, kNewtonMaxUpdates);
}

TEST(PlatformKinematics, FkFailureIsReportedAndStopsTracking) {
  const Geometry g = default_geometry();
  KinematicsState s;
  Theta theta = Theta::Zero();
  theta[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(update_from_joints(g, theta, s), KinStatus::kNotFinite);
  EXPECT_FALSE(s.tracking);
  EXPECT_FALSE(s.valid);
}

TEST(PlatformKinematics, QuaternionHasNonNegativeScalarPart) {
  const Matrix3d Q = test::rotation(3.0, Vector3d(1, 2, 3));
  const Eigen::Vector4d q = quat_wxyz(Q);
  EXPECT_GE(q[0], 0.0);
  const Eigen::Quaterniond back(q[0], q[1], q[2], q[3]);
  EXPECT_LT((back.toRotationMatrix() - Q).norm(), 1e-14);
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
}

}  // namespace
}  // namespace krhr::kin
