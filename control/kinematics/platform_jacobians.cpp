#include "control/kinematics/platform_jacobians.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "control/kinematics/platform_kinematics.hpp"

namespace krhr::kin {

void platform_jacobian(const Pose& pose, const PerLeg3d& joints, const PerLeg3d& r,
                       Matrix6d& J) noexcept {
  const Vector3d n = pose.Q.col(2);
  for (Eigen::Index i = 0; i < 3; ++i) {
    const Vector3d a = joints[i] - r[i];
    const Vector3d Qd = joints[i] - pose.p;
    const Vector3d c = Qd - a;
    J.block<1, 3>(2 * i, 0) = a.transpose();
    J.block<1, 3>(2 * i, 3) = Qd.cross(a).transpose();
    J.block<1, 3>(2 * i + 1, 0) = n.transpose();
    J.block<1, 3>(2 * i + 1, 3) = c.cross(n).transpose();
  }
}

void platform_jacobians(const Pose& pose, const PerLeg3d& joints,
                        const std::array<LegState, 3>& legs, Matrix6d& J, Matrix69d& K) noexcept {
  const PerLeg3d r{legs[0].r, legs[1].r, legs[2].r};
  platform_jacobian(pose, joints, r, J);
  const Vector3d n = pose.Q.col(2);
  K.setZero();
  for (Eigen::Index i = 0; i < 3; ++i) {
    const Vector3d a = joints[i] - r[i];
    K.block<1, 3>(2 * i, 3 * i) = a.transpose() * legs[i].M;
    K.block<1, 3>(2 * i + 1, 3 * i) = n.transpose() * legs[i].M;
  }
}

void normalized_jacobian(const Geometry& g, const Matrix6d& J, Matrix6d& J_n) noexcept {
  J_n = J;
  for (Eigen::Index i = 0; i < 3; ++i) {
    J_n.row(2 * i) /= g.l4;
  }
  J_n.rightCols<3>() /= g.L_char;
}

namespace {

PlatformMargin from_extremes(double sigma_min, double sigma_max) noexcept {
  PlatformMargin m;
  m.sigma_min = sigma_min;
  m.sigma_max = sigma_max;
  m.inv_cond = sigma_max > 0.0 ? sigma_min / sigma_max : 0.0;
  if (!std::isfinite(m.inv_cond)) m = PlatformMargin{};
  return m;
}

}  // namespace

PlatformMargin platform_margin(const Matrix6d& J_n) noexcept {
  // Fast path: eigenvalues of J_n^T J_n (about 5x cheaper than a 6x6 Jacobi SVD). Their
  // absolute error ~eps sigma_max^2 makes sigma_min inaccurate only near a singularity, so
  // below kExactBelow the margin is recomputed by the Jacobi SVD.
  constexpr double kExactBelow = 1e-3;
  const Matrix6d A = J_n.transpose() * J_n;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(A, Eigen::EigenvaluesOnly);
  if (eig.info() == Eigen::Success) {
    const auto& lambda = eig.eigenvalues();  // ascending
    const PlatformMargin fast =
        from_extremes(std::sqrt(std::max(0.0, lambda[0])), std::sqrt(std::max(0.0, lambda[5])));
    if (fast.inv_cond >= kExactBelow) return fast;
  }
  const Eigen::JacobiSVD<Matrix6d> svd(J_n);
  const auto& s = svd.singularValues();  // descending
  return from_extremes(s[5], s[0]);
}

PlatformMargin platform_margin_from_beta(const Geometry& g, const Beta& beta) noexcept {
  const Pose origin;
  PerLeg3d joints;
  PerLeg3d r;
  platform_joints(g, origin, joints);
  s_centres(g, origin, beta, r);
  Matrix6d J;
  Matrix6d J_n;
  platform_jacobian(origin, joints, r, J);
  normalized_jacobian(g, J, J_n);
  return platform_margin(J_n);
}

KinStatus forward_velocity_map(const Matrix6d& J, const Matrix69d& K, const PlatformMargin& margin,
                               Matrix69d& map) noexcept {
  if (!(margin.inv_cond > kSingularMargin)) {
    map.setZero();
    return KinStatus::kPlatformSingular;
  }
  map = J.partialPivLu().solve(K);
  if (!map.allFinite()) {
    map.setZero();
    return KinStatus::kPlatformSingular;
  }
  return KinStatus::kOk;
}

}  // namespace krhr::kin
