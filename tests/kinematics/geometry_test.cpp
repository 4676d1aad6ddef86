#include "control/kinematics/geometry.hpp"

#include <gtest/gtest.h>

#include "control/kinematics/angles.hpp"
#include "control/kinematics/gripper.hpp"

namespace krhr::kin {
namespace {

TEST(Geometry, LegFramesAreRadialAndRightHanded) {
  const Geometry g = default_geometry();
  for (int i = 0; i < 3; ++i) {
    const LegFrame& f = g.leg[i];
    EXPECT_NEAR(f.e1.norm(), 1.0, 1e-15);
    EXPECT_NEAR(f.e1.z(), 0.0, 0.0);
    EXPECT_LT((Vector3d::UnitZ().cross(f.e1) - f.y_L).norm(), 1e-15);
    EXPECT_LT((f.O - g.l1 * f.e1).norm(), 1e-17);
    EXPECT_NEAR(f.d.norm(), g.R_p, 1e-17);
    EXPECT_EQ(f.d.z(), 0.0);
  }
  // Leg 3 on the negative x side; legs 1 and 2 mirror images about the x-z plane.
  EXPECT_NEAR(g.leg[2].e1.x(), -1.0, 1e-15);
  EXPECT_NEAR(g.leg[0].e1.x(), g.leg[1].e1.x(), 1e-15);
  EXPECT_NEAR(g.leg[0].e1.y(), -g.leg[1].e1.y(), 1e-15);
  // d_1 -> d_2 -> d_3 counter-clockwise about +z'.
  EXPECT_GT(g.leg[0].d.cross(g.leg[1].d).z(), 0.0);
  EXPECT_GT(g.leg[1].d.cross(g.leg[2].d).z(), 0.0);
}

TEST(Geometry, GeneralSetDiffersOnlyInTheFiveBarAndItsLimits) {
  const Geometry d = default_geometry();
  const Geometry g = general_geometry();
  EXPECT_EQ(g.l2, d.l2);
  EXPECT_EQ(g.l3, 0.200);
  EXPECT_EQ(g.l5, 0.240);
  EXPECT_EQ(g.l6, 0.055);
  EXPECT_EQ(g.l7, 0.070);
  EXPECT_EQ(g.lim_th3.min, deg_to_rad(-120.0));
  EXPECT_EQ(g.lim_rel.max, deg_to_rad(200.0));
  EXPECT_EQ(g.beta_nom, d.beta_nom);
  EXPECT_EQ(d.l5, d.l2);  // the default five-bar is a parallelogram
  EXPECT_EQ(d.l6, d.l7);
}

TEST(Gripper, NominalBetaIsTheNominalOpeningAndTheMapInverts) {
  const Geometry g = default_geometry();
  const Beta nominal(g.beta_nom[0], g.beta_nom[1], g.beta_nom[2]);
  const GripperState s = gripper_from_beta(g, nominal);
  EXPECT_EQ(s.opening_m, g.grip_g0);
  EXPECT_EQ(s.offset_m, 0.0);
  // Full opening range at o = 0 uses exactly the +/-0.5 rad swing.
  const Beta open = beta_from_gripper(g, g.grip_max, 0.0, 1.0);
  EXPECT_NEAR(open[0] - g.beta_nom[0], 0.5, 1e-15);
  EXPECT_NEAR(open[1] - g.beta_nom[1], -0.5, 1e-15);
  EXPECT_EQ(open[2], 1.0);
  const Beta closed = beta_from_gripper(g, g.grip_min, 0.0, 1.0);
  EXPECT_NEAR(closed[0] - g.beta_nom[0], -0.5, 1e-15);
  const Beta b = beta_from_gripper(g, 0.031, -0.004, 4.0);
  const GripperState back = gripper_from_beta(g, b);
  EXPECT_NEAR(back.opening_m, 0.031, 1e-16);
  EXPECT_NEAR(back.offset_m, -0.004, 1e-16);
  // Offset moves jaw 1 outward and jaw 2 inward: beta_1 and beta_2 both increase.
  const Beta shifted = beta_from_gripper(g, g.grip_g0, 0.01, 0.0);
  EXPECT_GT(shifted[0], g.beta_nom[0]);
  EXPECT_GT(shifted[1], g.beta_nom[1]);
}

}  // namespace
}  // namespace krhr::kin
