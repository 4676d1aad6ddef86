#include "control/kinematics/workspace.hpp"

#include <gtest/gtest.h>

namespace krhr::kin {
namespace {

TEST(Workspace, OrientationTableMatchesTheReferenceWithinHalfAPercentagePoint) {
  const Geometry g = default_geometry();
  const WorkspaceTable table = orientation_workspace(g);
  EXPECT_EQ(table.points, 729);
  ASSERT_EQ(table.orientations.size(), 7u);
  const char* names[7] = {"identity", "+90x", "-90x", "+90y", "-90y", "+90z", "-90z"};
  const double expected[7] = {1.000, 0.787, 0.962, 0.826, 0.903, 0.802, 0.995};
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(table.orientations[k].name, names[k]);
    EXPECT_NEAR(table.orientations[k].fraction, expected[k], 0.005) << names[k];
    EXPECT_TRUE(table.orientations[k].valid_at_home) << names[k];
  }
  EXPECT_NEAR(table.all_fraction, 0.671, 0.005);
}

TEST(Workspace, QuarterTurnsAreExactRotations) {
  const WorkspaceTable table = orientation_workspace(
      default_geometry(), WorkspaceGrid{Vector3d(0, 0, 0.25), Vector3d(0, 0, 0.25), 1, 0.04});
  EXPECT_EQ(table.points, 1);
  for (const WorkspaceOrientation& o : table.orientations) {
    EXPECT_EQ((o.Q.transpose() * o.Q - Matrix3d::Identity()).norm(), 0.0);
    EXPECT_EQ(o.Q.determinant(), 1.0);
  }
  // +90 deg about x takes y to z.
  EXPECT_EQ(table.orientations[1].Q * Vector3d::UnitY(), Vector3d::UnitZ());
  EXPECT_EQ(table.orientations[3].Q * Vector3d::UnitZ(), Vector3d::UnitX());
  EXPECT_EQ(table.orientations[5].Q * Vector3d::UnitX(), Vector3d::UnitY());
}

TEST(Workspace, PosesOutsideTheReachAreNotValid) {
  const Geometry g = default_geometry();
  const Beta beta(g.beta_nom[0], g.beta_nom[1], g.beta_nom[2]);
  EXPECT_TRUE(pose_valid(g, Pose{g.home_p, Matrix3d::Identity()}, beta));
  EXPECT_FALSE(pose_valid(g, Pose{Vector3d(0, 0, 0.7), Matrix3d::Identity()}, beta));
  EXPECT_FALSE(pose_valid(g, Pose{g.home_p, Matrix3d::Identity()},
                          Beta(g.beta_nom[0] + 0.6, g.beta_nom[1], g.beta_nom[2])));
}

}  // namespace
}  // namespace krhr::kin
