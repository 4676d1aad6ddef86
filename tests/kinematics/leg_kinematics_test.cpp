#include "control/kinematics/leg_kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/kinematics/angles.hpp"
#include "control/kinematics/geometry.hpp"
#include "tests/kinematics/kin_test_support.hpp"

namespace krhr::kin {
namespace {

const Vector3d kHomeTheta(-0.13909594, 1.22193054, -0.20920769);

// Random joint samples on the working branch (signature of 4.5 holds).
std::vector<Vector3d> branch_samples(const Geometry& g, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u1(g.lim_th1.min, g.lim_th1.max);
  std::uniform_real_distribution<double> u2(g.lim_th2.min, g.lim_th2.max);
  std::uniform_real_distribution<double> u3(g.lim_th3.min, g.lim_th3.max);
  std::vector<Vector3d> out;
  while (static_cast<int>(out.size()) < count) {
    const Vector3d th(u1(rng), u2(rng), u3(rng));
    LegState s;
    if (leg_fk(g, 0, th, s) != KinStatus::kOk) continue;
    (void)leg_differential(g, 0, s);
    if (s.branch.ok && s.margins.I > 0.05 && s.margins.II > 0.05) out.push_back(th);
  }
  return out;
}

// Places plane points of leg `leg` at angle th1 in space (independent of the library code).
void place(const Geometry& g, int leg, double th1, const Vector2d& E, const Vector2d& F,
           const Vector2d& G, const Vector2d& r, LegState& s) {
  const Vector3d e1 = g.leg[leg].e1;
  const Vector3d h = test::rotation(th1, e1) * Vector3d::UnitZ();
  s.theta = Vector3d(th1, std::atan2(E.y(), E.x()), std::atan2(F.y(), F.x()));
  s.E_plane = E;
  s.F_plane = F;
  s.G_plane = G;
  s.r_plane = r;
  s.O = g.leg[leg].O;
  s.e1 = e1;
  s.h = h;
  s.e2 = e1.cross(h);
  auto at = [&](const Vector2d& x) -> Vector3d { return s.O + x.x() * e1 + x.y() * h; };
  s.E = at(E);
  s.F = at(F);
  s.G = at(G);
  s.r = at(r);
}

Vector2d unit(double a) {
  return {std::cos(a), std::sin(a)};
}

// Intersection of circle(c0, r0) and circle(c1, r1) on side `side` (+1 left of c0 -> c1).
Vector2d circle_intersection(const Vector2d& c0, double r0, const Vector2d& c1, double r1,
                             double side) {
  const Vector2d D = c1 - c0;
  const double dd = D.norm();
  const double a = (r0 * r0 - r1 * r1 + dd * dd) / (2 * dd);
  EXPECT_GE(r0 * r0 - a * a, -1e-15) << "test construction: the circles do not meet";
  const double h = std::sqrt(std::max(0.0, r0 * r0 - a * a));
  return c0 + a / dd * D + side * h / dd * Vector2d(-D.y(), D.x());
}

TEST(LegKinematics, HomeJointAnglesReachTheHomeSCentres) {
  const Geometry g = default_geometry();
  const Vector3d r1(0.06031089, -0.03446152, 0.25);
  const Vector3d r2(-0.00031089, 0.06946152, 0.25);
  const Vector3d r3(-0.06, -0.035, 0.25);
  const Vector3d r[3] = {r1, r2, r3};
  for (int i = 0; i < 3; ++i) {
    LegState s;
    ASSERT_EQ(leg_ik(g, i, r[i], s), KinStatus::kOk);
    // r is given to 8 decimals, so the angles agree to a few 1e-8.
    EXPECT_NEAR(s.theta[0], kHomeTheta[0], 5e-8);
    EXPECT_NEAR(s.theta[1], kHomeTheta[1], 5e-8);
    EXPECT_NEAR(s.theta[2], kHomeTheta[2], 5e-8);
    ASSERT_EQ(leg_differential(g, i, s), KinStatus::kOk);
    EXPECT_NEAR(s.margins.I1, 0.5737, 5e-5);
    EXPECT_NEAR(s.margins.I2, 0.9903, 5e-5);
    EXPECT_NEAR(s.margins.I3, 0.9903, 5e-5);
    EXPECT_NEAR(s.margins.II, 0.9903, 5e-5);
    EXPECT_DOUBLE_EQ(s.margins.I, std::min({s.margins.I1, s.margins.I2, s.margins.I3}));
    EXPECT_TRUE(s.branch.ok);
    EXPECT_TRUE(s.limits_ok);
  }
}

TEST(LegKinematics, HomePlanePointsMatchTheSchematic) {
  const Geometry g = default_geometry();
  LegState s;
  ASSERT_EQ(leg_fk(g, 0, kHomeTheta, s), KinStatus::kOk);
  EXPECT_NEAR(s.E_plane.x(), 0.075, 5e-4);
  EXPECT_NEAR(s.E_plane.y(), 0.207, 5e-4);
  EXPECT_NEAR(s.G_plane.x(), 0.134, 5e-4);
  EXPECT_NEAR(s.G_plane.y(), 0.195, 1e-3);  // the schematic rounds loosely
  EXPECT_NEAR(s.F_plane.x(), 0.059, 5e-4);
  EXPECT_NEAR(s.F_plane.y(), -0.012, 5e-4);
  EXPECT_NEAR(s.r_plane.x(), -0.140, 5e-4);
  EXPECT_NEAR(s.r_plane.y(), 0.252, 5e-4);
  // Link lengths hold in space.
  EXPECT_NEAR((s.E - s.O).norm(), g.l2, 1e-15);
  EXPECT_NEAR((s.r - s.E).norm(), g.l3, 1e-15);
  EXPECT_NEAR((s.G - s.F).norm(), g.l5, 1e-15);
  EXPECT_NEAR((s.F - s.O).norm(), g.l6, 1e-15);
  EXPECT_NEAR((s.G - s.E).norm(), g.l7, 1e-15);
  // Unit vectors: right-handed (e1, h, e2), e2 = e1 x h.
  EXPECT_LT((s.e1.cross(s.h) - s.e2).norm(), 1e-15);
  EXPECT_NEAR(s.e2.dot(s.e1), 0.0, 1e-15);
}

TEST(LegKinematics, IkInvertsFkOnTheWorkingBranchForBothParameterSets) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    double worst = 0;
    for (const Vector3d& th : branch_samples(g, 400, 7)) {
      for (int leg = 0; leg < 3; ++leg) {
        LegState fk;
        LegState ik;
        ASSERT_EQ(leg_fk(g, leg, th, fk), KinStatus::kOk);
        ASSERT_EQ(leg_ik(g, leg, fk.r, ik), KinStatus::kOk);
        worst = std::max(worst, (ik.theta - th).cwiseAbs().maxCoeff());
        EXPECT_LT((ik.G - fk.G).norm(), 1e-13);
      }
    }
    EXPECT_LE(worst, 5e-14);
  }
}

TEST(LegKinematics, IkOutputIsOnTheBranchItWasAskedFor) {
  const Geometry g = general_geometry();
  for (const Vector3d& th : branch_samples(g, 50, 11)) {
    LegState fk;
    LegState ik;
    ASSERT_EQ(leg_fk(g, 1, th, fk), KinStatus::kOk);
    ASSERT_EQ(leg_ik(g, 1, fk.r, ik), KinStatus::kOk);
    (void)leg_differential(g, 1, ik);
    EXPECT_TRUE(ik.branch.eta_positive);
    EXPECT_EQ(ik.branch.sE, -1);
    EXPECT_EQ(ik.branch.sF, -1);
    EXPECT_EQ(ik.branch.sG, +1);
  }
}

TEST(LegKinematics, VelocityMapMatchesCentralFiniteDifferencesOfTheFk) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    double worst = 0;
    for (const Vector3d& th : branch_samples(g, 100, 3)) {
      for (int leg = 0; leg < 3; ++leg) {
        LegState s;
        ASSERT_EQ(leg_fk(g, leg, th, s), KinStatus::kOk);
        ASSERT_EQ(leg_differential(g, leg, s), KinStatus::kOk);
        Matrix3d fd;
        const double h = 1e-6;
        for (int k = 0; k < 3; ++k) {
          LegState plus;
          LegState minus;
          ASSERT_EQ(leg_fk(g, leg, th + h * Vector3d::Unit(k), plus), KinStatus::kOk);
          ASSERT_EQ(leg_fk(g, leg, th - h * Vector3d::Unit(k), minus), KinStatus::kOk);
          fd.col(k) = (plus.r - minus.r) / (2 * h);
        }
        worst = std::max(worst, test::relative_error(s.M, fd));
        // J_i M_i = W_i by definition.
        EXPECT_LT(test::relative_error(s.J * s.M, s.W), 1e-12);
      }
    }
    EXPECT_LT(worst, 1e-8);
  }
}

TEST(LegKinematics, W11IsTheLeverArmEtaAndTheDeterminantsFactorIntoMargins) {
  const Geometry g = general_geometry();
  for (const Vector3d& th : branch_samples(g, 20, 5)) {
    LegState s;
    ASSERT_EQ(leg_fk(g, 2, th, s), KinStatus::kOk);
    ASSERT_EQ(leg_differential(g, 2, s), KinStatus::kOk);
    EXPECT_NEAR(s.W(0, 0), s.r_plane.y(), 1e-15);
    const double k = g.l7 / g.l3;
    EXPECT_NEAR(std::abs(s.J.determinant()), k * g.l3 * g.l5 * s.margins.II, 1e-15);
    EXPECT_NEAR(
        std::abs(s.W.determinant()),
        (g.l2 + g.l3) * g.l2 * g.l3 * g.l5 * g.l6 * s.margins.I1 * s.margins.I2 * s.margins.I3,
        1e-15);
  }
}

TEST(LegKinematics, ParallelogramHasEqualI2I3AndII) {
  const Geometry g = default_geometry();
  for (const Vector3d& th : branch_samples(g, 50, 9)) {
    LegState s;
    ASSERT_EQ(leg_fk(g, 0, th, s), KinStatus::kOk);
    (void)leg_differential(g, 0, s);
    EXPECT_NEAR(s.margins.I2, s.margins.I3, 1e-12);
    EXPECT_NEAR(s.margins.I2, s.margins.II, 1e-12);
    EXPECT_NEAR(s.margins.I2, std::abs(std::sin(th[1] - th[2])), 1e-12);
    EXPECT_NEAR(s.W(2, 1), 0.0, 1e-15);  // u_i = s_i2
  }
}

TEST(LegKinematics, I1IsProportionalToTheDistanceOfTheSCentreFromAxisOne) {
  const Geometry g = default_geometry();
  const LegFrame& f = g.leg[0];
  for (double eta : {0.1, 0.01, 0.001, 1e-6}) {
    const Vector3d r = f.O - 0.1 * f.e1 + eta * (test::rotation(0.3, f.e1) * Vector3d::UnitZ());
    LegState s;
    ASSERT_EQ(leg_ik(g, 0, r, s), KinStatus::kOk);
    (void)leg_differential(g, 0, s);
    EXPECT_NEAR(s.margins.I1, eta / (g.l2 + g.l3), 1e-15);
    EXPECT_NEAR(s.theta[0], 0.3, 1e-9);
  }
  LegState s;
  EXPECT_EQ(leg_ik(g, 0, f.O - 0.1 * f.e1, s), KinStatus::kOnFirstAxis);
  EXPECT_EQ(leg_ik(g, 0, Vector3d::Zero(), s), KinStatus::kOnFirstAxis);
}

TEST(LegKinematics, I2IsTheSineOfTheAngleBetweenLinksTwoAndThree) {
  for (const Geometry& g : {default_geometry(), general_geometry()}) {
    const double th1 = 0.2;
    const double th2 = 1.0;
    for (double delta : {0.3, 0.03, 0.003, 0.0}) {
      // Link 3 folded back along link 2 (r between O and E for delta = 0), turned by delta.
      const Vector2d E = g.l2 * unit(th2);
      const Vector2d r = E + g.l3 * unit(th2 + std::numbers::pi - delta);
      const Vector2d G = E - (g.l7 / g.l3) * (r - E);
      const Vector2d F = circle_intersection(Vector2d::Zero(), g.l6, G, g.l5, -1.0);
      LegState s;
      place(g, 0, th1, E, F, G, r, s);
      (void)leg_differential(g, 0, s);
      EXPECT_NEAR(s.margins.I2, std::sin(delta), 1e-14);
      if (g.l5 == g.l2) {
        EXPECT_NEAR(s.margins.I3, std::sin(delta), 1e-12);  // parallelogram: together
        EXPECT_NEAR(s.margins.II, std::sin(delta), 1e-12);
      } else {
        EXPECT_GT(s.margins.I3, 0.05);  // isolated for the general set
        EXPECT_GT(s.margins.II, 0.05);
      }
    }
  }
}

TEST(LegKinematics, I3VanishesWhenOFAndGAreCollinear) {
  const Geometry g = general_geometry();
  const double phi = 0.6;
  // F behind O: O, F and G on one line with |G - F| = l5.
  const Vector2d G = (g.l5 - g.l6) * unit(phi);
  const Vector2d F = -g.l6 * unit(phi);
  const Vector2d E = circle_intersection(Vector2d::Zero(), g.l2, G, g.l7, +1.0);
  const Vector2d r = E - (g.l3 / g.l7) * (G - E);
  LegState s;
  place(g, 1, -0.1, E, F, G, r, s);
  (void)leg_differential(g, 1, s);
  EXPECT_LT(s.margins.I3, 1e-14);
  EXPECT_GT(s.margins.I2, 0.05);
  EXPECT_GT(s.margins.II, 0.05);
  EXPECT_EQ(s.margins.I, s.margins.I3);
}

TEST(LegKinematics, LegTypeTwoMarginVanishesWhenEFAndGAreCollinear) {
  const Geometry g = general_geometry();
  const Vector2d F = g.l6 * unit(-0.4);
  const Vector2d E = circle_intersection(Vector2d::Zero(), g.l2, F, g.l5 - g.l7, +1.0);
  const Vector2d G = F + g.l5 * (E - F).normalized();
  const Vector2d r = E - (g.l3 / g.l7) * (G - E);
  LegState s;
  place(g, 2, 0.1, E, F, G, r, s);
  EXPECT_EQ(leg_differential(g, 2, s), KinStatus::kLegSingular);
  EXPECT_LT(s.margins.II, 1e-14);
  EXPECT_GT(s.margins.I2, 0.05);
  EXPECT_GT(s.margins.I3, 0.05);
}

TEST(LegKinematics, FlatParallelogramZeroesI2I3AndIITogether) {
  const Geometry g = default_geometry();
  const double phi = 0.8;
  const Vector2d E = g.l2 * unit(phi);
  const Vector2d F = g.l6 * unit(phi);
  const Vector2d G = E + g.l7 * unit(phi);
  const Vector2d r = E - g.l3 * unit(phi);
  LegState s;
  place(g, 0, 0.0, E, F, G, r, s);
  EXPECT_EQ(leg_differential(g, 0, s), KinStatus::kLegSingular);
  EXPECT_LT(s.margins.I2, 1e-15);
  EXPECT_LT(s.margins.I3, 1e-15);
  EXPECT_LT(s.margins.II, 1e-15);
  EXPECT_TRUE(s.M.isZero());
}

TEST(LegKinematics, FkReportsACouplerThatCannotClose) {
  const Geometry g = general_geometry();
  LegState s;
  // th2 = th3: |F - E| = l2 - l6 = 0.165 < l5 - l7 = 0.17.
  EXPECT_EQ(leg_fk(g, 0, Vector3d(0.0, 1.0, 1.0), s), KinStatus::kCouplerOpen);
  EXPECT_EQ(leg_fk(g, 0, Vector3d(0.0, std::nan(""), 0.0), s), KinStatus::kNotFinite);
}

TEST(LegKinematics, IkReportsAnUnreachableSCentre) {
  const Geometry g = default_geometry();
  LegState s;
  const LegFrame& f = g.leg[1];
  EXPECT_EQ(leg_ik(g, 1, f.O + Vector3d(0, 0, g.l2 + g.l3 + 0.01), s), KinStatus::kUnreachable);
  EXPECT_EQ(leg_ik(g, 1, Vector3d(0, std::numeric_limits<double>::infinity(), 0), s),
            KinStatus::kNotFinite);
}

TEST(LegKinematics, IkWrapsAnglesAndLimitsUseTheWrappedValues) {
  const Geometry g = default_geometry();
  EXPECT_TRUE(leg_limits_ok(g, kHomeTheta));
  EXPECT_FALSE(leg_limits_ok(g, Vector3d(deg_to_rad(61), 1.2, -0.2)));
  EXPECT_FALSE(leg_limits_ok(g, Vector3d(0.0, 1.2, 1.2 - deg_to_rad(24))));  // lim_rel
  EXPECT_FALSE(leg_limits_ok(g, Vector3d(0.0, deg_to_rad(151), 1.0)));
  EXPECT_FALSE(leg_limits_ok(g, Vector3d(0.0, 0.5, deg_to_rad(-91))));
  EXPECT_DOUBLE_EQ(wrap_angle(std::numbers::pi), std::numbers::pi);
  EXPECT_DOUBLE_EQ(wrap_angle(-std::numbers::pi), std::numbers::pi);
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi / 2), -std::numbers::pi / 2, 1e-15);
  EXPECT_EQ(wrap_angle(0.3), 0.3);
}

}  // namespace
}  // namespace krhr::kin
