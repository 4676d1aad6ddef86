#include "control/kinematics/geometry.hpp"

#include <cmath>

#include "control/kinematics/angles.hpp"

namespace krhr::kin {

void derive_constants(Geometry& geometry) noexcept {
  for (int i = 0; i < 3; ++i) {
    LegFrame& f = geometry.leg[i];
    const double ca = std::cos(geometry.alpha[i]);
    const double sa = std::sin(geometry.alpha[i]);
    f.e1 = Vector3d(ca, sa, 0.0);
    f.y_L = Vector3d(-sa, ca, 0.0);
    f.O = geometry.l1 * f.e1;
    f.d = geometry.R_p * Vector3d(std::cos(geometry.psi[i]), std::sin(geometry.psi[i]), 0.0);
  }
}

Geometry default_geometry() {
  Geometry g;
  g.alpha = {deg_to_rad(-60.0), deg_to_rad(60.0), deg_to_rad(180.0)};
  g.psi = {deg_to_rad(-60.0), deg_to_rad(60.0), deg_to_rad(180.0)};
  g.R_p = 0.060;
  g.l1 = 0.200;
  g.l2 = 0.220;
  g.l3 = 0.220;
  g.l4 = 0.035;
  g.l5 = 0.220;
  g.l6 = 0.060;
  g.l7 = 0.060;
  g.kappa_E = -1.0;
  g.kappa_F = -1.0;
  g.sigma_G = +1.0;
  g.beta_nom = {deg_to_rad(30.0), deg_to_rad(150.0), deg_to_rad(270.0)};
  g.beta_swing = 0.5;
  g.grip_rho = 0.040;
  g.grip_g0 = 0.040;
  g.grip_min = 0.000;
  g.grip_max = 0.080;
  g.L_char = 0.060;
  g.lim_th1 = {deg_to_rad(-60.0), deg_to_rad(60.0)};
  g.lim_th2 = {deg_to_rad(0.0), deg_to_rad(150.0)};
  g.lim_th3 = {deg_to_rad(-90.0), deg_to_rad(60.0)};
  g.lim_rel = {deg_to_rad(25.0), deg_to_rad(155.0)};
  g.thr_leg_I1 = 0.15;
  g.thr_leg_I23 = 0.25;
  g.thr_leg_II = 0.25;
  g.thr_plat_II = 0.25;
  g.home_p = Vector3d(0.0, 0.0, 0.25);
  derive_constants(g);
  return g;
}

Geometry general_geometry() {
  Geometry g = default_geometry();
  g.l3 = 0.200;
  g.l5 = 0.240;
  g.l6 = 0.055;
  g.l7 = 0.070;
  g.lim_th3 = {deg_to_rad(-120.0), deg_to_rad(60.0)};
  g.lim_rel = {deg_to_rad(20.0), deg_to_rad(200.0)};
  derive_constants(g);
  return g;
}

}  // namespace krhr::kin
