#pragma once

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/types.hpp"

namespace krhr::controller {

// The target of the third redundant angle (GEOMETRY.md 6.1). Constant mode: beta3_target.
// Max-margin mode: a rate-limited hill climb on the platform margin, which depends only on
// beta (so the search costs two 6x6 SVDs a cycle): each cycle the target moves by at most
// rate * dt towards the better neighbour.
class Beta3Policy {
 public:
  // Starts (or restarts) from `beta3` (e.g. the measured value).
  void reset(double beta3) noexcept { target_ = beta3; }

  // beta_1, beta_2: the gripper's angles this cycle. Returns the new target.
  double update(const kin::Geometry& g, bool max_margin, double constant_target, double rate_rad_s,
                double dt_s, double beta1, double beta2) noexcept;

  [[nodiscard]] double target() const noexcept { return target_; }

 private:
  double target_ = 0;
};

}  // namespace krhr::controller
