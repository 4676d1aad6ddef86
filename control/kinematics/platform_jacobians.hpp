#pragma once

#include <array>

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kin_status.hpp"
#include "control/kinematics/leg_kinematics.hpp"
#include "control/kinematics/types.hpp"

namespace krhr::kin {

// Inverse condition number of the normalised platform Jacobian (GEOMETRY.md 5.5).
struct PlatformMargin {
  double inv_cond = 0;  // sigma_min / sigma_max of J_n, in [0, 1]
  double sigma_min = 0;
  double sigma_max = 0;
};

// 5.4: J t = K th_dot. Legs must hold r (and M_i for K) from leg_differential().
void platform_jacobians(const Pose& pose, const PerLeg3d& joints,
                        const std::array<LegState, 3>& legs, Matrix6d& J, Matrix69d& K) noexcept;

// 5.4 J only, from the pose, platform joints p + Q d_i and S centres.
void platform_jacobian(const Pose& pose, const PerLeg3d& joints, const PerLeg3d& r,
                       Matrix6d& J) noexcept;

// 5.5: J_n = diag(1/l4, 1, ...) J diag(1, 1, 1, 1/L, 1/L, 1/L).
void normalized_jacobian(const Geometry& g, const Matrix6d& J, Matrix6d& J_n) noexcept;

// Extreme singular values of J_n: from the eigenvalues of J_n^T J_n, or by a Jacobi SVD when
// the margin is below 1e-3 (where the fast path would lose accuracy). Allocation-free.
[[nodiscard]] PlatformMargin platform_margin(const Matrix6d& J_n) noexcept;

// The margin depends only on beta: evaluated at p = 0, Q = I. Cheap enough to scan beta_3.
[[nodiscard]] PlatformMargin platform_margin_from_beta(const Geometry& g,
                                                       const Beta& beta) noexcept;

// J^-1 K by LU with partial pivoting; kPlatformSingular (and map = 0) if J is singular
// (margin.inv_cond <= kSingularMargin).
[[nodiscard]] KinStatus forward_velocity_map(const Matrix6d& J, const Matrix69d& K,
                                             const PlatformMargin& margin, Matrix69d& map) noexcept;

}  // namespace krhr::kin
