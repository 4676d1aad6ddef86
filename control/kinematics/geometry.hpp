#pragma once

#include <array>

#include "control/kinematics/types.hpp"

namespace krhr::kin {

// A closed interval [min, max].
struct Range {
  double min = 0.0;
  double max = 0.0;
  [[nodiscard]] constexpr bool contains(double v) const noexcept { return v >= min && v <= max; }
};

// Constants of one leg, derived from the parameters by derive_constants().
struct LegFrame {
  Vector3d e1 = Vector3d::UnitX();   // e_i1 = x_L: axis of the first joint, radially outward
  Vector3d y_L = Vector3d::UnitY();  // z_B x e_i1
  Vector3d O = Vector3d::Zero();     // five-bar base joint O_i = l1 e_i1 (base frame)
  Vector3d d = Vector3d::Zero();     // platform attachment d_i (platform frame, z = 0)
};

// The robot model: every parameter of GEOMETRY.md section 3 (metres, radians) and the derived
// per-leg constants. Loaded once and then read-only; call derive_constants() after changing
// alpha, psi, l1 or R_p.
struct Geometry {
  std::array<double, 3> alpha{};     // azimuth of axis e_i1 in the base frame
  std::array<double, 3> psi{};       // polar angle of d_i in the platform frame
  double R_p = 0;                    // platform joint circle radius |d_i|
  double l1 = 0;                     // base origin -> O_i along e_i1
  double l2 = 0;                     // proximal link O_i -> E_i
  double l3 = 0;                     // link 3, E_i -> S centre r_i
  double l4 = 0;                     // redundant link, platform joint -> S centre
  double l5 = 0;                     // coupler F_i -> G_i
  double l6 = 0;                     // crank O_i -> F_i
  double l7 = 0;                     // lever E_i -> G_i
  double kappa_E = -1;               // elbow branch of the leg IK (+1 or -1)
  double kappa_F = -1;               // crank branch of the leg IK (+1 or -1)
  double sigma_G = +1;               // five-bar FK assembly mode (+1 or -1)
  std::array<double, 3> beta_nom{};  // nominal redundant angles
  double beta_swing = 0;             // max |beta_j - beta_nom_j|, j = 1, 2
  double grip_rho = 0;               // jaw travel per radian of beta_j [m/rad]
  double grip_g0 = 0;                // opening at beta_1,2 = beta_nom [m]
  double grip_min = 0;               // opening range [m]
  double grip_max = 0;
  double L_char = 0;      // characteristic length of the platform margin [m]
  Range lim_th1;          // th_i1 range
  Range lim_th2;          // th_i2 range
  Range lim_th3;          // th_i3 range
  Range lim_rel;          // th_i2 - th_i3 range
  double thr_leg_I1 = 0;  // validity thresholds (GEOMETRY.md section 8)
  double thr_leg_I23 = 0;
  double thr_leg_II = 0;
  double thr_plat_II = 0;
  Vector3d home_p = Vector3d::Zero();  // home position of p (with Q = I)

  std::array<LegFrame, 3> leg{};  // derived
};

// Recomputes Geometry::leg from alpha, psi, l1 and R_p.
void derive_constants(Geometry& geometry) noexcept;

// The "default" parameter set of GEOMETRY.md section 3 (the one to run).
[[nodiscard]] Geometry default_geometry();

// The "general" set (non-parallelogram five-bar), used to exercise the general formulas.
[[nodiscard]] Geometry general_geometry();

}  // namespace krhr::kin
