#pragma once

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kin_status.hpp"
#include "control/kinematics/types.hpp"

// Position-level platform kinematics (GEOMETRY.md 5.1-5.3). The per-cycle bundle that chains
// these with the legs, Jacobians and margins is in kinematics_state.hpp.
namespace krhr::kin {

// Input check of the IK: finite p, Q, beta; Q a rotation (|Q^T Q - I| <= 1e-9, det Q > 0).
[[nodiscard]] KinStatus check_pose(const Pose& pose, const Beta& beta) noexcept;

// 5.1: r_i = p + Q (d_i + l4 [cos beta_i, sin beta_i, 0]).
void s_centres(const Geometry& g, const Pose& pose, const Beta& beta, PerLeg3d& r) noexcept;

// Platform joints p + Q d_i (base frame).
void platform_joints(const Geometry& g, const Pose& pose, PerLeg3d& joints) noexcept;

// 5.3 step 2 (eq. 17): unit normal of the S-centre triangle. kCollinearSCentres when the
// triangle is degenerate (sine of its largest angle below 1e-10).
[[nodiscard]] KinStatus platform_normal(const PerLeg3d& r, Vector3d& q_z) noexcept;

// Newton unknowns x = [q_x; q_y; p] (5.3 step 3).
[[nodiscard]] Vector9d newton_unknowns(const Pose& pose) noexcept;

// Residual f_1..9 of 5.3 step 3, in this exact order.
void newton_residual(const Geometry& g, const PerLeg3d& r, const Vector3d& q_z, const Vector9d& x,
                     Vector9d& f) noexcept;

// Newton matrix F = df/dx of 5.3 step 4 (q_z constant).
void newton_matrix(const Geometry& g, const PerLeg3d& r, const Vector3d& q_z, const Vector9d& x,
                   Matrix9d& F) noexcept;

// max |e| of 5.3 step 5: the residual converted to metres.
[[nodiscard]] double newton_error_m(const Geometry& g, const Vector9d& f) noexcept;

// Stopping tolerance on newton_error_m() and the update budget.
inline constexpr double kNewtonTolerance_m = 1e-12;
inline constexpr int kNewtonMaxUpdates = 30;

// Newton-Raphson from `seed` (its p and first two columns of Q are used). On kOk, `pose` holds
// p and Q = [q_x, q_y, q_z] (not re-orthonormalised). `iterations` = number of updates made.
[[nodiscard]] KinStatus platform_fk_newton(const Geometry& g, const PerLeg3d& r, const Pose& seed,
                                           Pose& pose, int& iterations) noexcept;

// The cold-start seed of 5.3: 30 rounds of Kabsch fit + redundant-angle update from beta_nom.
void cold_start_seed(const Geometry& g, const PerLeg3d& r, Pose& seed) noexcept;

// 5.3 step 7: beta_i = atan2 of Q^T (r_i - p) - d_i.
void redundant_angles(const Geometry& g, const Pose& pose, const PerLeg3d& r, Beta& beta) noexcept;

// Unit quaternion [w, x, y, z] with w >= 0 of a rotation matrix.
[[nodiscard]] Eigen::Vector4d quat_wxyz(const Matrix3d& Q) noexcept;

}  // namespace krhr::kin
