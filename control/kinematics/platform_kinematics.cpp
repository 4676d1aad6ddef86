#include "control/kinematics/platform_kinematics.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace krhr::kin {

KinStatus check_pose(const Pose& pose, const Beta& beta) noexcept {
  if (!pose.p.allFinite() || !pose.Q.allFinite() || !beta.allFinite()) {
    return KinStatus::kNotFinite;
  }
  const double deviation = (pose.Q.transpose() * pose.Q - Matrix3d::Identity()).norm();
  if (deviation > 1e-9 || pose.Q.determinant() < 0.0) return KinStatus::kNotOrthonormal;
  return KinStatus::kOk;
}

void s_centres(const Geometry& g, const Pose& pose, const Beta& beta, PerLeg3d& r) noexcept {
  for (int i = 0; i < 3; ++i) {
    const Vector3d local = g.leg[i].d + g.l4 * Vector3d(std::cos(beta[i]), std::sin(beta[i]), 0.0);
    r[i] = pose.p + pose.Q * local;
  }
}

void platform_joints(const Geometry& g, const Pose& pose, PerLeg3d& joints) noexcept {
  for (int i = 0; i < 3; ++i)
    joints[i] = pose.p + pose.Q * g.leg[i].d;
}

KinStatus platform_normal(const PerLeg3d& r, Vector3d& q_z) noexcept {
  const Vector3d a = r[1] - r[0];
  const Vector3d b = r[2] - r[0];
  const Vector3d c = a.cross(b);
  const double longest2 = std::max({a.squaredNorm(), b.squaredNorm(), (r[2] - r[1]).squaredNorm()});
  const double n = c.norm();
  if (!std::isfinite(n)) return KinStatus::kNotFinite;
  // |c| is twice the triangle area; relative to the longest side squared it is a sine-like
  // measure of degeneracy that also catches coincident points.
  if (!(n > 1e-10 * longest2)) return KinStatus::kCollinearSCentres;
  q_z = c / n;
  return KinStatus::kOk;
}

Vector9d newton_unknowns(const Pose& pose) noexcept {
  Vector9d x;
  x << pose.Q.col(0), pose.Q.col(1), pose.p;
  return x;
}

void newton_residual(const Geometry& g, const PerLeg3d& r, const Vector3d& q_z, const Vector9d& x,
                     Vector9d& f) noexcept {
  const auto q_x = x.segment<3>(0);
  const auto q_y = x.segment<3>(3);
  const auto p = x.segment<3>(6);
  for (int i = 0; i < 3; ++i) {
    const Vector3d& d = g.leg[i].d;
    const Vector3d a = p + d.x() * q_x + d.y() * q_y - r[i];
    f[i] = a.squaredNorm() - g.l4 * g.l4;
  }
  f[3] = (r[0] - p).dot(q_z);
  f[4] = q_x.squaredNorm() - 1.0;
  f[5] = q_y.squaredNorm() - 1.0;
  f[6] = q_x.dot(q_y);
  f[7] = q_x.dot(q_z);
  f[8] = q_y.dot(q_z);
}

void newton_matrix(const Geometry& g, const PerLeg3d& r, const Vector3d& q_z, const Vector9d& x,
                   Matrix9d& F) noexcept {
  const auto q_x = x.segment<3>(0);
  const auto q_y = x.segment<3>(3);
  const auto p = x.segment<3>(6);
  F.setZero();
  for (int i = 0; i < 3; ++i) {
    const Vector3d& d = g.leg[i].d;
    const Vector3d a = p + d.x() * q_x + d.y() * q_y - r[i];
    F.block<1, 3>(i, 0) = 2.0 * d.x() * a.transpose();
    F.block<1, 3>(i, 3) = 2.0 * d.y() * a.transpose();
    F.block<1, 3>(i, 6) = 2.0 * a.transpose();
  }
  F.block<1, 3>(3, 6) = -q_z.transpose();
  F.block<1, 3>(4, 0) = 2.0 * q_x.transpose();
  F.block<1, 3>(5, 3) = 2.0 * q_y.transpose();
  F.block<1, 3>(6, 0) = q_y.transpose();
  F.block<1, 3>(6, 3) = q_x.transpose();
  F.block<1, 3>(7, 0) = q_z.transpose();
  F.block<1, 3>(8, 3) = q_z.transpose();
}

double newton_error_m(const Geometry& g, const Vector9d& f) noexcept {
  const double L = g.L_char;
  const double e[9] = {f[0] / (2.0 * g.l4),
                       f[1] / (2.0 * g.l4),
                       f[2] / (2.0 * g.l4),
                       f[3],
                       0.5 * L * f[4],
                       0.5 * L * f[5],
                       L * f[6],
                       L * f[7],
                       L * f[8]};
  double m = 0.0;
  for (double v : e) {
    if (!std::isfinite(v)) return v;
    m = std::max(m, std::abs(v));
  }
  return m;
}

KinStatus platform_fk_newton(const Geometry& g, const PerLeg3d& r, const Pose& seed, Pose& pose,
                             int& iterations) noexcept {
  iterations = 0;
  Vector3d q_z;
  const KinStatus normal = platform_normal(r, q_z);
  if (normal != KinStatus::kOk) return normal;
  Vector9d x = newton_unknowns(seed);
  Vector9d f;
  Matrix9d F;
  Eigen::PartialPivLU<Matrix9d> lu;
  for (;;) {
    newton_residual(g, r, q_z, x, f);
    const double err = newton_error_m(g, f);
    if (!std::isfinite(err)) return KinStatus::kNotConverged;
    if (err <= kNewtonTolerance_m) break;
    if (iterations == kNewtonMaxUpdates) return KinStatus::kNotConverged;
    newton_matrix(g, r, q_z, x, F);
    lu.compute(F);
    x += lu.solve(-f);
    ++iterations;
  }
  pose.p = x.segment<3>(6);
  pose.Q.col(0) = x.segment<3>(0);
  pose.Q.col(1) = x.segment<3>(3);
  pose.Q.col(2) = q_z;
  if (pose.Q.determinant() < 0.0) return KinStatus::kReflectedFrame;
  return KinStatus::kOk;
}

void redundant_angles(const Geometry& g, const Pose& pose, const PerLeg3d& r, Beta& beta) noexcept {
  for (int i = 0; i < 3; ++i) {
    const Vector3d b = pose.Q.transpose() * (r[i] - pose.p) - g.leg[i].d;
    beta[i] = std::atan2(b.y(), b.x());
  }
}

void cold_start_seed(const Geometry& g, const PerLeg3d& r, Pose& seed) noexcept {
  Beta beta(g.beta_nom[0], g.beta_nom[1], g.beta_nom[2]);
  const Vector3d r_bar = (r[0] + r[1] + r[2]) / 3.0;
  Eigen::JacobiSVD<Matrix3d> svd;
  for (int round = 0; round < 30; ++round) {
    PerLeg3d C;
    for (int i = 0; i < 3; ++i) {
      C[i] = g.leg[i].d + g.l4 * Vector3d(std::cos(beta[i]), std::sin(beta[i]), 0.0);
    }
    const Vector3d c_bar = (C[0] + C[1] + C[2]) / 3.0;
    Matrix3d H = Matrix3d::Zero();
    for (int i = 0; i < 3; ++i)
      H += (C[i] - c_bar) * (r[i] - r_bar).transpose();
    svd.compute(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Matrix3d& U = svd.matrixU();
    const Matrix3d& V = svd.matrixV();
    const double s = (V * U.transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    seed.Q = V * Vector3d(1.0, 1.0, s).asDiagonal() * U.transpose();
    seed.p = r_bar - seed.Q * c_bar;
    redundant_angles(g, seed, r, beta);
  }
}

Eigen::Vector4d quat_wxyz(const Matrix3d& Q) noexcept {
  Eigen::Quaterniond q(Q);
  q.normalize();
  Eigen::Vector4d w(q.w(), q.x(), q.y(), q.z());
  if (w[0] < 0.0) w = -w;
  return w;
}

}  // namespace krhr::kin
