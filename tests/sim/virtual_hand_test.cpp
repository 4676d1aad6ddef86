#include "control/sim/virtual_hand.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace krhr::sim {
namespace {

using kin::Vector3d;

TEST(VirtualHand, SpringPullsTowardsTheTargetAndDampsTheTwist) {
  kin::Pose pose;
  pose.p = Vector3d(0.1, 0.2, 0.3);
  pose.Q = Eigen::AngleAxisd(0.3, Vector3d::UnitX()).toRotationMatrix();
  kin::Pose target;
  target.p = pose.p + Vector3d(0.01, -0.02, 0.0);
  // Target = pose turned a further 0.2 rad about z_B (a base-frame rotation).
  target.Q = Eigen::AngleAxisd(0.2, Vector3d::UnitZ()).toRotationMatrix() * pose.Q;
  kin::Twist t;
  t << 0.1, 0.0, -0.2, 0.0, 0.5, 0.0;

  const HandWrench w = spring_wrench(pose, t, target, 100.0, 2.0, 3.0, 0.4);
  // force = 100 (0.01, -0.02, 0) - 2 (0.1, 0, -0.2); torque = 3 (0, 0, 0.2) - 0.4 (0, 0.5, 0).
  EXPECT_NEAR((w.force_N - Vector3d(0.8, -2.0, 0.4)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((w.torque_Nm - Vector3d(0.0, -0.2, 0.6)).norm(), 0.0, 1e-12);

  const kin::Wrench six = w.as_wrench();
  EXPECT_EQ(six.head<3>(), w.force_N);
  EXPECT_EQ(six.tail<3>(), w.torque_Nm);
}

TEST(VirtualHand, SpringAtTheTargetAndAtRestIsSlack) {
  kin::Pose pose;
  pose.p = Vector3d(0.0, 0.0, 0.25);
  const HandWrench w = spring_wrench(pose, kin::Twist::Zero(), pose, 100.0, 2.0, 3.0, 0.4);
  EXPECT_EQ(w.force_N, Vector3d::Zero());
  EXPECT_NEAR(w.torque_Nm.norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace krhr::sim
