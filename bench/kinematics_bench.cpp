// Kinematics benchmarks: the per-cycle pieces and the whole cycle as the controller calls it.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/leg_kinematics.hpp"
#include "control/kinematics/platform_jacobians.hpp"
#include "control/kinematics/platform_kinematics.hpp"

namespace {

using namespace krhr::kin;

Matrix3d rotation(double angle, const Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// 1 kHz samples of a smooth motion (up to 80 deg, 1.5 rad/s), as IK joint angles.
struct Trajectory {
  std::vector<Pose> poses;
  std::vector<Beta> betas;
  std::vector<Theta> thetas;
};

const Trajectory& trajectory() {
  static const Trajectory t = [] {
    const Geometry g = default_geometry();
    Trajectory out;
    const double amplitude = 80.0 * std::numbers::pi / 180.0;
    const double omega = 1.5 / amplitude;
    KinematicsState s;
    for (int k = 0; k < 6000; ++k) {
      const double time = k * 1e-3;
      const Vector3d axis(std::cos(0.3 * time), std::sin(0.3 * time), 0.5);
      Pose pose{g.home_p + 0.01 * Vector3d(std::cos(time), std::sin(time), 0.0),
                rotation(amplitude * std::sin(omega * time), axis)};
      const Beta beta = beta_from_gripper(g, 0.04 + 0.02 * std::sin(time), 0.0, g.beta_nom[2]);
      if (solve_ik(g, pose, beta, s) != KinStatus::kOk || !s.valid) continue;
      out.poses.push_back(pose);
      out.betas.push_back(beta);
      out.thetas.push_back(s.theta);
    }
    return out;
  }();
  return t;
}

void BM_LegFk(benchmark::State& state) {
  const Geometry g = default_geometry();
  const Theta& theta = trajectory().thetas[100];
  LegState leg;
  for (auto _ : state) {
    benchmark::DoNotOptimize(leg_fk(g, 0, leg_theta(theta, 0), leg));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_LegFk);

void BM_LegIk(benchmark::State& state) {
  const Geometry g = default_geometry();
  KinematicsState s;
  (void)solve_ik(g, trajectory().poses[100], trajectory().betas[100], s);
  const Vector3d r = s.legs[0].r;
  LegState leg;
  for (auto _ : state) {
    benchmark::DoNotOptimize(leg_ik(g, 0, r, leg));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_LegIk);

void BM_PlatformIk(benchmark::State& state) {
  const Geometry g = default_geometry();
  const Trajectory& t = trajectory();
  PerLeg3d r;
  std::array<LegState, 3> legs;
  std::size_t k = 0;
  for (auto _ : state) {
    s_centres(g, t.poses[k], t.betas[k], r);
    for (int i = 0; i < 3; ++i)
      benchmark::DoNotOptimize(leg_ik(g, i, r[i], legs[i]));
    benchmark::ClobberMemory();
    k = (k + 1) % t.poses.size();
  }
}
BENCHMARK(BM_PlatformIk);

// One 1 kHz step of tracking FK: leg FK + Newton seeded by the previous sample.
void BM_PlatformFkTracking(benchmark::State& state) {
  const Geometry g = default_geometry();
  const Trajectory& t = trajectory();
  Pose pose = t.poses[0];
  std::array<LegState, 3> legs;
  std::size_t k = 1;
  int updates = 0;
  for (auto _ : state) {
    PerLeg3d r;
    for (int i = 0; i < 3; ++i) {
      (void)leg_fk(g, i, leg_theta(t.thetas[k], i), legs[i]);
      r[i] = legs[i].r;
    }
    int iterations = 0;
    const Pose seed = pose;
    benchmark::DoNotOptimize(platform_fk_newton(g, r, seed, pose, iterations));
    updates += iterations;
    if (++k == t.thetas.size()) {
      k = 1;
      pose = t.poses[0];
    }
  }
  state.counters["updates/step"] = benchmark::Counter(updates, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_PlatformFkTracking);

void BM_PlatformFkColdStart(benchmark::State& state) {
  const Geometry g = default_geometry();
  const Trajectory& t = trajectory();
  std::array<LegState, 3> legs;
  std::size_t k = 0;
  for (auto _ : state) {
    PerLeg3d r;
    for (int i = 0; i < 3; ++i) {
      (void)leg_fk(g, i, leg_theta(t.thetas[k], i), legs[i]);
      r[i] = legs[i].r;
    }
    Pose seed;
    Pose pose;
    int iterations = 0;
    cold_start_seed(g, r, seed);
    benchmark::DoNotOptimize(platform_fk_newton(g, r, seed, pose, iterations));
    k = (k + 97) % t.thetas.size();
  }
}
BENCHMARK(BM_PlatformFkColdStart);

// Leg matrices + margins, J, K, J_n, platform margin (SVD), J^-1 K.
void BM_JacobiansAndMargins(benchmark::State& state) {
  const Geometry g = default_geometry();
  KinematicsState s;
  (void)solve_ik(g, trajectory().poses[100], trajectory().betas[100], s);
  for (auto _ : state) {
    for (int i = 0; i < 3; ++i)
      benchmark::DoNotOptimize(leg_differential(g, i, s.legs[i]));
    platform_joints(g, s.pose, s.platform_joints);
    platform_jacobians(s.pose, s.platform_joints, s.legs, s.J, s.K);
    normalized_jacobian(g, s.J, s.J_n);
    s.platform_margin = platform_margin(s.J_n);
    benchmark::DoNotOptimize(
        forward_velocity_map(s.J, s.K, s.platform_margin, s.forward_velocity_map));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_JacobiansAndMargins);

// The platform margin alone (singular values of J_n).
void BM_PlatformMargin(benchmark::State& state) {
  const Geometry g = default_geometry();
  KinematicsState s;
  (void)solve_ik(g, trajectory().poses[100], trajectory().betas[100], s);
  for (auto _ : state) {
    benchmark::DoNotOptimize(platform_margin(s.J_n));
  }
}
BENCHMARK(BM_PlatformMargin);

// The controller's cycle: FK tracking of the measured joints (with J, K, margins, validity),
// then the IK of the reference (p, Q, g, o := 0, beta_3 := beta_nom_3) with the same.
void BM_CycleKinematics(benchmark::State& state) {
  const Geometry g = default_geometry();
  const Trajectory& t = trajectory();
  KinematicsState measured;
  KinematicsState reference;
  (void)update_from_joints(g, t.thetas[0], measured);
  std::size_t k = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(update_from_joints(g, t.thetas[k], measured));
    benchmark::DoNotOptimize(solve_ik_gripper(g, measured.pose, measured.gripper.opening_m, 0.0,
                                              g.beta_nom[2], reference));
    benchmark::ClobberMemory();
    if (++k == t.thetas.size()) k = 1;
  }
}
BENCHMARK(BM_CycleKinematics);

}  // namespace
