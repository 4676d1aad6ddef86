// Playback in time: speed scale, pause/resume, stop, step, the start offset, acceleration
// bounds under live changes, and no allocation per cycle.
#include "control/controller/trajectory/path_runner.hpp"

#include <gtest/gtest.h>

#include "tests/support/alloc_counter.hpp"
#include "tests/trajectory/trajectory_test_support.hpp"

namespace {

using krhr::kin::Vector3d;
using namespace krhr::trajectory;

constexpr double kDt = 1e-3;

class Runner : public ::testing::Test {
 protected:
  Runner() {
    w_ = krhr::test::three_waypoints(g_);
    PlanRequest r;
    r.waypoints = w_;
    PlanResult plan = plan_path(g_, limits_, krhr::test::default_checks(g_), r);
    EXPECT_TRUE(plan.path);
    path_ = *plan.path;
  }
  krhr::kin::Pose start_pose() const {
    krhr::kin::Pose p;
    p.p = w_[0].p_m;
    p.Q = w_[0].q.toRotationMatrix();
    return p;
  }
  // Cycles until the runner is no longer active (at most `limit`).
  int run(PathRunner& r, int limit = 200000) {
    int n = 0;
    while (r.active() && n < limit) {
      r.advance(kDt);
      ++n;
    }
    return n;
  }

  krhr::kin::Geometry g_ = krhr::kin::default_geometry();
  PathLimits limits_;
  std::vector<Waypoint> w_;
  PlannedPath path_{};
};

TEST_F(Runner, FullSpeedTakesTheNominalDurationAndEndsAtTheLastWaypoint) {
  PathRunner r;
  r.start(path_, 1.0, start_pose());
  const int cycles = run(r);
  EXPECT_NEAR(cycles * kDt, path_.duration_s, 2 * kDt);
  EXPECT_EQ(r.state(), RunState::kFinished);
  EXPECT_FALSE(r.stopped_early());
  EXPECT_LT((r.point().pose.p - w_[2].p_m).norm(), 1e-12);
}

TEST_F(Runner, HalfSpeedDoublesTheDuration) {
  PathRunner full, half;
  full.start(path_, 1.0, start_pose());
  half.start(path_, 0.5, start_pose());
  const double t_full = run(full) * kDt;
  const double t_half = run(half) * kDt;
  EXPECT_NEAR(t_half / t_full, 2.0, 0.01);
}

TEST_F(Runner, DwellsLastTheirRealTimeAtAnySpeed) {
  auto w = w_;
  w[1].dwell_s = 0.5;
  PlanRequest req;
  req.waypoints = w;
  const PlannedPath dwell = *plan_path(g_, limits_, krhr::test::default_checks(g_), req).path;
  PathRunner a, b;
  a.start(dwell, 0.5, start_pose());
  b.start(path_, 0.5, start_pose());
  EXPECT_NEAR((run(a) - run(b)) * kDt, 0.5, 3 * kDt);
}

TEST_F(Runner, AccelerationStaysWithinTheLimitWhenTheSpeedScaleChanges) {
  PathRunner r;
  r.start(path_, 1.0, start_pose());
  Vector3d p_prev = r.point().pose.p, v_prev = Vector3d::Zero();
  Eigen::Quaterniond q_prev(r.point().pose.Q);
  Vector3d w_prev = Vector3d::Zero();
  double a_max = 0, alpha_max = 0;
  for (int i = 0; r.active() && i < 100000; ++i) {
    if (i == 300) r.set_speed_scale(0.2);
    if (i == 900) r.set_speed_scale(1.0);
    if (i == 1300) r.pause();
    if (i == 1700) r.resume();
    const PathPoint& pt = r.advance(kDt);
    const Vector3d v = (pt.pose.p - p_prev) / kDt;
    const Eigen::Quaterniond q(pt.pose.Q);
    const Vector3d w = shortest_rotation(q_prev, q) / kDt;  // body frame: fine for a bound
    if (i > 0) {
      a_max = std::max(a_max, (v - v_prev).norm() / kDt);
      alpha_max = std::max(alpha_max, (w - w_prev).norm() / kDt);
    }
    p_prev = pt.pose.p;
    v_prev = v;
    q_prev = q;
    w_prev = w;
  }
  EXPECT_EQ(r.state(), RunState::kFinished);
  EXPECT_LE(a_max, limits_.accel_m_s2 * 1.02);
  EXPECT_LE(alpha_max, limits_.angular_accel_rad_s2 * 1.02);
  // The test did exercise the limits.
  EXPECT_GT(std::max(a_max / limits_.accel_m_s2, alpha_max / limits_.angular_accel_rad_s2), 0.5);
}

TEST_F(Runner, PauseStopsOnThePathWithinTheStoppingDistanceAndResumeFinishes) {
  PathRunner r;
  r.start(path_, 1.0, start_pose());
  const double t_pause = 0.4 * path_.segments[0].duration_s;
  while (r.tau_s() < t_pause)
    r.advance(kDt);
  const Vector3d at_pause = r.point().pose.p;
  const double sigma0 = r.sigma();
  r.pause();
  double travelled = 0;
  Vector3d prev = at_pause;
  int cycles = 0;
  while (r.state() == RunState::kPausing && cycles < 100000) {
    const Vector3d p = r.advance(kDt).pose.p;
    travelled += (p - prev).norm();
    prev = p;
    ++cycles;
  }
  ASSERT_EQ(r.state(), RunState::kPaused);
  // Stopping distance bound: peak speed times the time to ramp the time scale down, halved.
  const double bound = path_.peak_speed_m_s * sigma0 * (sigma0 / path_.sigma_rate_max) / 2.0;
  EXPECT_LE(travelled, bound * 1.05 + 1e-6);
  EXPECT_GT(travelled, 0);
  EXPECT_NEAR(cycles * kDt, sigma0 / path_.sigma_rate_max, 2 * kDt);
  // At rest on the path.
  const Vector3d paused = r.point().pose.p;
  for (int i = 0; i < 100; ++i)
    r.advance(kDt);
  EXPECT_EQ((r.point().pose.p - paused).norm(), 0.0);
  EXPECT_LT((evaluate(path_, r.tau_s()).pose.p - paused).norm(), 1e-15);
  r.resume();
  run(r);
  EXPECT_EQ(r.state(), RunState::kFinished);
  EXPECT_LT((r.point().pose.p - w_[2].p_m).norm(), 1e-12);
}

TEST_F(Runner, StopEndsEarlyOnThePath) {
  PathRunner r;
  r.start(path_, 1.0, start_pose());
  for (int i = 0; i < 200; ++i)
    r.advance(kDt);
  r.stop();
  run(r);
  EXPECT_EQ(r.state(), RunState::kFinished);
  EXPECT_TRUE(r.stopped_early());
  EXPECT_LT(r.tau_s(), path_.duration_s);
}

TEST_F(Runner, StepStopsExactlyAtTheNextWaypoint) {
  PathRunner r;
  r.start(path_, 1.0, start_pose());
  r.step();
  int n = 0;
  while (r.state() == RunState::kRunning && n++ < 100000)
    r.advance(kDt);
  EXPECT_EQ(r.state(), RunState::kPaused);
  EXPECT_LT((r.point().pose.p - w_[1].p_m).norm(), 1e-12);
  r.step();
  n = 0;
  while (r.state() == RunState::kRunning && n++ < 100000)
    r.advance(kDt);
  EXPECT_LT((r.point().pose.p - w_[2].p_m).norm(), 1e-12);
}

TEST_F(Runner, AStartOffsetFadesOutOverTheFirstSegment) {
  krhr::kin::Pose actual = start_pose();
  actual.p += Vector3d(0.002, -0.001, 0.001);
  PathRunner r;
  r.start(path_, 1.0, actual);
  EXPECT_LT((r.point().pose.p - actual.p).norm(), 1e-12);
  while (r.tau_s() < path_.segments[0].t_end_s())
    r.advance(kDt);
  EXPECT_LT((r.point().pose.p - w_[1].p_m).norm(), 1e-9);
}

TEST_F(Runner, AdvancingDoesNotAllocate) {
  PathRunner r;
  r.start(path_, 1.0, start_pose());
  krhr::test::AllocationCounter counter;
  for (int i = 0; i < 2000; ++i) {
    if (i == 500) r.pause();
    if (i == 900) r.resume();
    if (i == 1200) r.set_speed_scale(0.3);
    r.advance(kDt);
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
