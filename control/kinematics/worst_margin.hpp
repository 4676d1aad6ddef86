#pragma once

#include <algorithm>

#include "control/kinematics/kinematics_state.hpp"

namespace krhr::kin {

// The lowest singularity margin of a configuration: the platform's inv_cond and every leg's
// I1, I2, I3 and II (the levels margin_warn and margin_stop apply to all of them).
[[nodiscard]] inline double worst_margin(const KinematicsState& s) noexcept {
  double m = s.platform_margin.inv_cond;
  for (const auto& leg : s.legs) {
    m = std::min({m, leg.margins.I1, leg.margins.I2, leg.margins.I3, leg.margins.II});
  }
  return m;
}

}  // namespace krhr::kin
