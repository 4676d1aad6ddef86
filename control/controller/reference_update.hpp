#pragma once

#include <cmath>

#include "control/kinematics/types.hpp"

namespace krhr::controller {

// The paper's per-joint "reference update" with a double threshold (section V, Fig. 6):
// - a joint moving faster than `velocity_threshold` has its reference follow the candidate
//   (the joint configuration IK gives for where the operator has put the platform), so the
//   operator feels no stiffness, only damping;
// - a joint at rest keeps its reference (position control, stays where it was let go) unless the
//   candidate is more than `position_threshold` away, in which case the rest position is
//   adopted (the operator pushed it there slowly; do not spring back).
// Returns the number of joints whose reference moved.
inline int update_reference(const kin::Theta& candidate, const kin::Theta& theta_dot,
                            double velocity_threshold, double position_threshold,
                            kin::Theta& reference) noexcept {
  int moved = 0;
  for (int j = 0; j < 9; ++j) {
    const bool moving = std::abs(theta_dot[j]) > velocity_threshold;
    const bool displaced = std::abs(candidate[j] - reference[j]) > position_threshold;
    if (moving || displaced) {
      reference[j] = candidate[j];
      ++moved;
    }
  }
  return moved;
}

}  // namespace krhr::controller
