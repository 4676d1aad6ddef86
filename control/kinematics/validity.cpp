#include "control/kinematics/validity.hpp"

#include <algorithm>
#include <cmath>

#include "control/kinematics/angles.hpp"

namespace krhr::kin {

Validity evaluate_validity(const Geometry& g, const std::array<LegState, 3>& legs, const Beta& beta,
                           const PlatformMargin& margin) noexcept {
  Validity v;
  v.limits_ok = true;
  v.branch_ok = true;
  v.leg_margins_ok = true;
  for (const LegState& leg : legs) {
    v.limits_ok = v.limits_ok && leg.limits_ok;
    v.branch_ok = v.branch_ok && leg.branch.ok;
    const LegMargins& m = leg.margins;
    v.leg_margins_ok = v.leg_margins_ok && m.I1 >= g.thr_leg_I1 &&
                       std::min(m.I2, m.I3) >= g.thr_leg_I23 && m.II >= g.thr_leg_II;
  }
  v.swing_ok = true;
  for (int j = 0; j < 2; ++j) {
    v.swing_ok = v.swing_ok && std::abs(wrap_angle(beta[j] - g.beta_nom[j])) <= g.beta_swing;
  }
  v.platform_ok = margin.inv_cond >= g.thr_plat_II;
  return v;
}

}  // namespace krhr::kin
