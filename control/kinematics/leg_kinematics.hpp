#pragma once

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kin_status.hpp"
#include "control/kinematics/types.hpp"

namespace krhr::kin {

// Singularity margins of one leg (GEOMETRY.md 4.7): dimensionless, 0 = singular.
struct LegMargins {
  double I1 = 0;  // |eta| / (l2 + l3): S centre on axis 1
  double I2 = 0;  // |sin angle(v_i, s_i2)|
  double I3 = 0;  // |sin angle(u_i, s_i6)|
  double I = 0;   // min(I1, I2, I3)
  double II = 0;  // |sin angle(v_i, u_i)| (leg type II)
};

// Branch signature (GEOMETRY.md 4.5). Signs are -1, 0 or +1.
struct LegBranch {
  bool eta_positive = false;  // S centre on the +h side of axis 1
  int sE = 0;                 // sign cross2(r - O, E - O), must equal kappa_E
  int sF = 0;                 // sign cross2(G - O, F - O), must equal kappa_F
  int sG = 0;                 // sign cross2(F - E, G - E), must equal sigma_G
  bool ok = false;            // the whole signature matches the working branch
};

// Everything known about one leg in one configuration. Written by leg_fk() or leg_ik()
// (angles and points) and then leg_differential() (matrices, margins, branch, limits).
struct LegState {
  Vector3d theta = Vector3d::Zero();  // th_i1, th_i2, th_i3 (wrapped to (-pi, pi])
  // Leg-plane coordinates (xi, eta) with origin O_i.
  Vector2d E_plane = Vector2d::Zero();
  Vector2d F_plane = Vector2d::Zero();
  Vector2d G_plane = Vector2d::Zero();
  Vector2d r_plane = Vector2d::Zero();
  // Base frame.
  Vector3d O = Vector3d::Zero();   // five-bar base joint (on axis 1)
  Vector3d E = Vector3d::Zero();   // elbow
  Vector3d F = Vector3d::Zero();   // crank end
  Vector3d G = Vector3d::Zero();   // lever end = coupler joint
  Vector3d r = Vector3d::Zero();   // S centre
  Vector3d e1 = Vector3d::Zero();  // axis 1
  Vector3d e2 = Vector3d::Zero();  // five-bar joint axis (= e3)
  Vector3d h = Vector3d::Zero();   // in-plane unit vector perpendicular to e1
  Matrix3d J = Matrix3d::Zero();   // J_i of J_i r_dot = W_i th_dot
  Matrix3d W = Matrix3d::Zero();   // W_i
  Matrix3d M = Matrix3d::Zero();   // M_i = J_i^-1 W_i: r_dot = M_i th_dot
  LegMargins margins;
  LegBranch branch;
  bool limits_ok = false;  // GEOMETRY.md 4.8
};

// Below this distance from axis 1 (metres) the leg IK reports kOnFirstAxis: th_i1 is undefined.
inline constexpr double kOnAxisTolerance_m = 1e-12;

// A margin at or below this value counts as exactly singular: the matrix it normalises is not
// inverted (kLegSingular / kPlatformSingular) instead of producing ~1e12 entries.
inline constexpr double kSingularMargin = 1e-12;

// Leg FK (4.3): angles -> points (O, E, F, G, r, unit vectors) of leg `leg` (0-based).
[[nodiscard]] KinStatus leg_fk(const Geometry& g, int leg, const Vector3d& theta,
                               LegState& state) noexcept;

// Leg IK (4.4): S centre r (base frame) -> wrapped angles, and the same points as leg_fk.
[[nodiscard]] KinStatus leg_ik(const Geometry& g, int leg, const Vector3d& r,
                               LegState& state) noexcept;

// From the points of `state`: J_i, W_i, M_i (4.6), margins (4.7), branch (4.5), limits (4.8).
// Margins, branch and limits are always written; kLegSingular (II <= kSingularMargin) means
// M_i is undefined (set to 0).
[[nodiscard]] KinStatus leg_differential(const Geometry& g, int leg, LegState& state) noexcept;

// Joint limits of 4.8 on wrapped angles.
[[nodiscard]] bool leg_limits_ok(const Geometry& g, const Vector3d& theta) noexcept;

}  // namespace krhr::kin
