#include "control/kinematics/leg_kinematics.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "control/kinematics/angles.hpp"

namespace krhr::kin {
namespace {

double cross2(const Vector2d& a, const Vector2d& b) noexcept {
  return a.x() * b.y() - a.y() * b.x();
}
Vector2d perp(const Vector2d& a) noexcept {
  return {-a.y(), a.x()};
}
int sign_of(double v) noexcept {
  return (v > 0.0) - (v < 0.0);
}

// Unit vectors of the rotated leg plane and the 3-D points from the plane coordinates.
void place_in_space(const Geometry& g, int leg, LegState& s) noexcept {
  const LegFrame& f = g.leg[leg];
  const double c1 = std::cos(s.theta[0]);
  const double s1 = std::sin(s.theta[0]);
  const Vector3d z_L = Vector3d::UnitZ();
  s.e1 = f.e1;
  s.h = c1 * z_L - s1 * f.y_L;
  s.e2 = -c1 * f.y_L - s1 * z_L;
  s.O = f.O;
  auto to_space = [&](const Vector2d& x) -> Vector3d { return f.O + x.x() * s.e1 + x.y() * s.h; };
  s.E = to_space(s.E_plane);
  s.F = to_space(s.F_plane);
  s.G = to_space(s.G_plane);
}

}  // namespace

KinStatus leg_fk(const Geometry& g, int leg, const Vector3d& theta, LegState& s) noexcept {
  if (!theta.allFinite()) return KinStatus::kNotFinite;
  s.theta = theta;
  s.E_plane = g.l2 * Vector2d(std::cos(theta[1]), std::sin(theta[1]));
  s.F_plane = g.l6 * Vector2d(std::cos(theta[2]), std::sin(theta[2]));
  const Vector2d D = s.F_plane - s.E_plane;
  const double dd = D.norm();
  if (dd == 0.0) return KinStatus::kCoincidentJoints;
  const double a = (g.l7 * g.l7 - g.l5 * g.l5 + dd * dd) / (2.0 * dd);
  const double h2 = g.l7 * g.l7 - a * a;
  if (h2 < 0.0) return KinStatus::kCouplerOpen;
  s.G_plane = s.E_plane + (a / dd) * D + g.sigma_G * (std::sqrt(h2) / dd) * perp(D);
  s.r_plane = s.E_plane - (g.l3 / g.l7) * (s.G_plane - s.E_plane);
  place_in_space(g, leg, s);
  s.r = s.O + s.r_plane.x() * s.e1 + s.r_plane.y() * s.h;
  return KinStatus::kOk;
}

KinStatus leg_ik(const Geometry& g, int leg, const Vector3d& r, LegState& s) noexcept {
  if (!r.allFinite()) return KinStatus::kNotFinite;
  const LegFrame& f = g.leg[leg];
  const double ry = r.dot(f.y_L);
  const double rz = r.z();  // r . z_L
  const double th1 = std::atan2(-ry, rz);
  const double xi = r.dot(f.e1) - g.l1;
  const double eta = std::sqrt(ry * ry + rz * rz);
  if (eta <= kOnAxisTolerance_m) return KinStatus::kOnFirstAxis;
  const double d = std::sqrt(xi * xi + eta * eta);
  const double c2 = (g.l2 * g.l2 + d * d - g.l3 * g.l3) / (2.0 * g.l2 * d);
  if (!(std::abs(c2) <= 1.0)) return KinStatus::kUnreachable;
  const double th2 = std::atan2(eta, xi) + g.kappa_E * std::acos(c2);
  const Vector2d r_plane(xi, eta);
  const Vector2d E = g.l2 * Vector2d(std::cos(th2), std::sin(th2));
  const Vector2d G = E - (g.l7 / g.l3) * (r_plane - E);
  const double dG = G.norm();
  if (dG == 0.0) return KinStatus::kUnreachable;
  const double c3 = (g.l6 * g.l6 + dG * dG - g.l5 * g.l5) / (2.0 * g.l6 * dG);
  if (!(std::abs(c3) <= 1.0)) return KinStatus::kUnreachable;
  const double th3 = std::atan2(G.y(), G.x()) + g.kappa_F * std::acos(c3);

  s.theta = Vector3d(wrap_angle(th1), wrap_angle(th2), wrap_angle(th3));
  s.E_plane = E;
  s.F_plane = g.l6 * Vector2d(std::cos(th3), std::sin(th3));
  s.G_plane = G;
  s.r_plane = r_plane;
  place_in_space(g, leg, s);
  s.r = r;
  return KinStatus::kOk;
}

bool leg_limits_ok(const Geometry& g, const Vector3d& theta) noexcept {
  return g.lim_th1.contains(theta[0]) && g.lim_th2.contains(theta[1]) &&
         g.lim_th3.contains(theta[2]) && g.lim_rel.contains(theta[1] - theta[2]);
}

KinStatus leg_differential(const Geometry& g, int /*leg*/, LegState& s) noexcept {
  const double k = g.l7 / g.l3;
  const Vector3d s2 = s.E - s.O;
  const Vector3d v = s.r - s.E;
  const Vector3d s6 = s.F - s.O;
  const Vector3d u = s.G - s.F;
  const Vector3d& e2 = s.e2;

  s.J.row(0) = e2.transpose();
  s.J.row(1) = v.transpose();
  s.J.row(2) = -k * u.transpose();

  const double w11 = (s.r - s.O).dot(e2.cross(s.e1));
  const double w22 = v.dot(e2.cross(s2));
  const double w32 = (1.0 + k) * u.dot(s2.cross(e2));
  const double w33 = u.dot(e2.cross(s6));
  s.W << w11, 0.0, 0.0, 0.0, w22, 0.0, 0.0, w32, w33;

  LegMargins& m = s.margins;
  m.I1 = std::abs(w11) / (g.l2 + g.l3);
  m.I2 = std::abs(w22) / (g.l2 * g.l3);
  m.I3 = std::abs(w33) / (g.l5 * g.l6);
  m.II = std::abs(e2.dot(v.cross(u))) / (g.l3 * g.l5);
  m.I = std::min({m.I1, m.I2, m.I3});

  LegBranch& b = s.branch;
  b.eta_positive = s.r_plane.y() > 0.0;
  b.sE = sign_of(cross2(s.r_plane, s.E_plane));
  b.sF = sign_of(cross2(s.G_plane, s.F_plane));
  b.sG = sign_of(cross2(s.F_plane - s.E_plane, s.G_plane - s.E_plane));
  b.ok = b.eta_positive && b.sE == static_cast<int>(g.kappa_E) &&
         b.sF == static_cast<int>(g.kappa_F) && b.sG == static_cast<int>(g.sigma_G);

  s.limits_ok = leg_limits_ok(g, s.theta);

  if (m.II <= kSingularMargin) {
    s.M.setZero();
    return KinStatus::kLegSingular;
  }
  s.M = s.J.partialPivLu().solve(s.W);
  if (!s.M.allFinite()) {
    s.M.setZero();
    return KinStatus::kLegSingular;
  }
  return KinStatus::kOk;
}

}  // namespace krhr::kin
