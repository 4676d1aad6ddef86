// BM_TrajectoryStep: one control cycle of playback path evaluation plus the inverse
// kinematics of the reference (what playback adds to a hold cycle). BM_PlanPath: planning and
// checking a three-waypoint path (off the control thread, when play is pressed).
#include <benchmark/benchmark.h>

#include "control/controller/trajectory/path_planner.hpp"
#include "control/controller/trajectory/path_runner.hpp"
#include "control/kinematics/kinematics_state.hpp"

namespace {

using namespace krhr;

std::vector<trajectory::Waypoint> program(const kin::Geometry& g) {
  trajectory::Waypoint w0;
  w0.p_m = g.home_p;
  w0.gripper_m = g.grip_g0;
  trajectory::Waypoint w1 = w0;
  w1.p_m += kin::Vector3d(0.03, 0.0, 0.02);
  w1.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.5236, kin::Vector3d::UnitZ()));
  w1.blend_m = 0.005;
  trajectory::Waypoint w2 = w1;
  w2.p_m += kin::Vector3d(-0.02, 0.03, -0.01);
  w2.q = w1.q * Eigen::Quaterniond(Eigen::AngleAxisd(0.5236, kin::Vector3d::UnitX()));
  return {w0, w1, w2};
}

trajectory::PlanResult plan(const kin::Geometry& g, const std::vector<trajectory::Waypoint>& w) {
  trajectory::PlanRequest r;
  r.waypoints = w;
  trajectory::PathChecks c;
  c.beta3_rad = g.beta_nom[2];
  c.margin_stop = 0.2;
  return trajectory::plan_path(g, trajectory::PathLimits{}, c, r);
}

void BM_TrajectoryStep(benchmark::State& state) {
  const kin::Geometry g = kin::default_geometry();
  const auto w = program(g);
  const trajectory::PlanResult p = plan(g, w);
  if (!p.path) return state.SkipWithError(p.error->message.c_str());
  trajectory::PathRunner runner;
  kin::Pose start;
  start.p = w[0].p_m;
  kin::KinematicsState ik;
  runner.start(*p.path, 1.0, start);
  for (auto _ : state) {
    if (!runner.active()) runner.start(*p.path, 1.0, start);
    const trajectory::PathPoint& pt = runner.advance(1e-3);
    benchmark::DoNotOptimize(
        kin::solve_ik_gripper(g, pt.pose, pt.gripper_m, 0.0, g.beta_nom[2], ik));
    benchmark::DoNotOptimize(ik.theta.data());
  }
}
BENCHMARK(BM_TrajectoryStep);

void BM_PlanPath(benchmark::State& state) {
  const kin::Geometry g = kin::default_geometry();
  const auto w = program(g);
  for (auto _ : state) {
    benchmark::DoNotOptimize(plan(g, w).path.get());
  }
}
BENCHMARK(BM_PlanPath)->Unit(benchmark::kMillisecond);

}  // namespace
