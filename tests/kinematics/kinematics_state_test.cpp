#include "control/kinematics/kinematics_state.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "control/kinematics/platform_kinematics.hpp"
#include "tests/kinematics/kin_test_support.hpp"
#include "tests/support/alloc_counter.hpp"

namespace krhr::kin {
namespace {

// The smooth test trajectory: about x, then y, then z, each A sin(w t) with A = 80 deg and
// A w = 1.5 rad/s, a slow 1 cm circle in position and a breathing gripper.
struct Trajectory {
  double amplitude = deg_to_rad(80.0);
  double omega = 1.5 / deg_to_rad(80.0);
  [[nodiscard]] double segment_s() const { return 2 * std::numbers::pi / omega; }
  [[nodiscard]] double duration_s() const { return 3 * segment_s(); }

  void at(const Geometry& g, double t, Pose& pose, Beta& beta) const {
    const int axis = std::min(2, static_cast<int>(t / segment_s()));
    const double local = t - axis * segment_s();
    pose.Q = test::rotation(amplitude * std::sin(omega * local), Vector3d::Unit(axis));
    pose.p = g.home_p + 0.01 * Vector3d(std::cos(0.5 * t), std::sin(0.5 * t), 0.0);
    beta = beta_from_gripper(g, 0.04 + 0.03 * std::sin(0.7 * t), 0.0, g.beta_nom[2]);
  }
};

void track(const Geometry& g, double rate_hz, int& worst, int& total, int& samples) {
  const Trajectory traj;
  KinematicsState fk;
  KinematicsState ik;
  worst = 0;
  total = 0;
  samples = 0;
  const int n = static_cast<int>(traj.duration_s() * rate_hz);
  for (int k = 0; k <= n; ++k) {
    Pose pose;
    Beta beta;
    traj.at(g, k / rate_hz, pose, beta);
    ASSERT_EQ(solve_ik(g, pose, beta, ik), KinStatus::kOk);
    ASSERT_TRUE(ik.valid) << "t = " << k / rate_hz;
    ASSERT_EQ(update_from_joints(g, ik.theta, fk), KinStatus::kOk);
    ASSERT_LT((fk.pose.p - pose.p).norm(), 1e-10);
    ASSERT_LT((fk.pose.Q - pose.Q).cwiseAbs().maxCoeff(), 1e-10);
    if (k == 0) {
      EXPECT_TRUE(fk.fk_cold_start);
      continue;
    }
    EXPECT_FALSE(fk.fk_cold_start);
    worst = std::max(worst, fk.fk_iterations);
    total += fk.fk_iterations;
    ++samples;
  }
}

TEST(KinematicsState, TrackingFkNeedsAtMostTwoUpdatesPerSampleAtOneKilohertz) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    int worst = 0;
    int total = 0;
    int samples = 0;
    track(g, 1000.0, worst, total, samples);
    EXPECT_LE(worst, 2);  // design limit: 4
    EXPECT_GT(samples, 17000);
  }
}

TEST(KinematicsState, TrackingFkNeedsAtMostThreeUpdatesPerSampleAtOneHundredHertz) {
  int worst = 0;
  int total = 0;
  int samples = 0;
  track(default_geometry(), 100.0, worst, total, samples);
  EXPECT_LE(worst, 3);
}

TEST(KinematicsState, AWrongTrackingSeedIsReplacedByTheColdStart) {
  const Geometry g = default_geometry();
  for (const test::PoseSample& x : test::random_valid_poses(g, 30, 41)) {
    KinematicsState ik;
    ASSERT_EQ(solve_ik(g, x.pose, x.beta, ik), KinStatus::kOk);
    KinematicsState fk;
    // Platform turned upside down about x': Newton either fails or lands on another solution.
    fk.pose = Pose{x.pose.p, x.pose.Q * test::rotation(std::numbers::pi, Vector3d::UnitX())};
    fk.tracking = true;
    ASSERT_EQ(update_from_joints(g, ik.theta, fk), KinStatus::kOk);
    EXPECT_TRUE(fk.fk_cold_start);
    EXPECT_TRUE(fk.valid);
    EXPECT_LT((fk.pose.p - x.pose.p).norm(), 1e-10);
    EXPECT_LT((fk.pose.Q - x.pose.Q).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(KinematicsState, FkFillsBodiesBetaAndGripperConsistentlyWithTheIk) {
  const Geometry g = general_geometry();
  for (const test::PoseSample& x : test::random_valid_poses(g, 20, 42)) {
    KinematicsState ik;
    ASSERT_EQ(solve_ik(g, x.pose, x.beta, ik), KinStatus::kOk);
    KinematicsState fk;
    ASSERT_EQ(update_from_joints(g, ik.theta, fk), KinStatus::kOk);
    EXPECT_TRUE(fk.valid);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT((fk.legs[i].E - ik.legs[i].E).norm(), 1e-12);
      EXPECT_LT((fk.legs[i].F - ik.legs[i].F).norm(), 1e-12);
      EXPECT_LT((fk.legs[i].G - ik.legs[i].G).norm(), 1e-12);
      EXPECT_LT((fk.legs[i].r - ik.legs[i].r).norm(), 1e-12);
      EXPECT_LT((fk.platform_joints[i] - ik.platform_joints[i]).norm(), 1e-10);
      EXPECT_NEAR(fk.legs[i].margins.I, ik.legs[i].margins.I, 1e-10);
    }
    EXPECT_NEAR(fk.gripper.opening_m, ik.gripper.opening_m, 1e-11);
    EXPECT_NEAR(fk.gripper.offset_m, ik.gripper.offset_m, 1e-11);
    EXPECT_NEAR(fk.platform_margin.inv_cond, ik.platform_margin.inv_cond, 1e-9);
    EXPECT_LT(test::relative_error(fk.J, ik.J), 1e-9);
    EXPECT_LT(test::relative_error(fk.K, ik.K), 1e-9);
  }
}

TEST(KinematicsState, WarmedUpCyclePathMakesNoHeapAllocation) {
  const Geometry g = default_geometry();
  const Trajectory traj;
  KinematicsState measured;
  KinematicsState reference;
  auto cycle = [&](int k) {
    Pose pose;
    Beta beta;
    traj.at(g, k * 1e-3, pose, beta);
    // Stand-in for the measured joints: the IK of the trajectory.
    (void)solve_ik(g, pose, beta, reference);
    const Theta theta = reference.theta;
    // The controller's cycle: FK tracking, then IK with o := 0, beta_3 := beta_nom_3.
    (void)update_from_joints(g, theta, measured);
    (void)solve_ik_gripper(g, measured.pose, measured.gripper.opening_m, 0.0, g.beta_nom[2],
                           reference);
    Twist t;
    Beta beta_dot;
    forward_velocity(g, measured, Theta::Constant(0.1), t, beta_dot);
    Theta theta_dot;
    (void)inverse_velocity(g, reference, t, beta_dot, theta_dot);
    const PlatformMargin m = platform_margin_from_beta(g, measured.beta);
    return m.inv_cond + theta_dot.sum();
  };
  double sink = 0;
  for (int k = 0; k < 100; ++k)
    sink += cycle(k);
  krhr::test::AllocationCounter counter;
  for (int k = 100; k < 10100; ++k)
    sink += cycle(k);
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_TRUE(measured.tracking);
  EXPECT_FALSE(measured.fk_cold_start);
}

}  // namespace
}  // namespace krhr::kin
