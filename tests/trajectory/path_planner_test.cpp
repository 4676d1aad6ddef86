// The planner against independent expectations: the path passes every waypoint, respects the
// limits when sampled independently (finite differences of its own poses and of the inverse
// kinematics), and refuses what it must, naming the offending segment.
#include "control/controller/trajectory/path_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "control/controller/trajectory/min_jerk.hpp"
#include "tests/trajectory/trajectory_test_support.hpp"

namespace {

using krhr::kin::Vector3d;
using krhr::test::default_checks;
using krhr::test::home_waypoint;
using krhr::test::rotation_deg;
using krhr::test::three_waypoints;
using namespace krhr::trajectory;

class Planner : public ::testing::Test {
 protected:
  PlanResult plan(const std::vector<Waypoint>& w, int from = 0) {
    PlanRequest r;
    r.waypoints = w;
    r.from = from;
    return plan_path(g_, limits_, default_checks(g_), r);
  }
  static double angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
    return a.angularDistance(b);
  }

  krhr::kin::Geometry g_ = krhr::kin::default_geometry();
  PathLimits limits_;
};

TEST_F(Planner, PassesThroughEveryWaypointAtRest) {
  const auto w = three_waypoints(g_);
  const PlanResult r = plan(w);
  ASSERT_TRUE(r.path) << r.error->field << ": " << r.error->message;
  const PlannedPath& path = *r.path;
  ASSERT_EQ(path.segment_count, 2);
  for (int k = 0; k < 2; ++k) {
    const PathSegment& s = path.segments[static_cast<std::size_t>(k)];
    EXPECT_EQ(s.target_waypoint, k + 1);
    const PathPoint at = evaluate(path, s.t_end_s());
    EXPECT_LT((at.pose.p - w[static_cast<std::size_t>(k + 1)].p_m).norm(), 1e-12);
    EXPECT_LT(angle(Eigen::Quaterniond(at.pose.Q), w[static_cast<std::size_t>(k + 1)].q), 1e-9);
    EXPECT_NEAR(at.gripper_m, w[static_cast<std::size_t>(k + 1)].gripper_m, 1e-12);
  }
  const PathPoint start = evaluate(path, 0);
  EXPECT_LT((start.pose.p - w[0].p_m).norm(), 1e-12);
  EXPECT_GT(path.duration_s, 0.2);
}

TEST_F(Planner, SampledIndependentlyTheLimitsHold) {
  const auto w = three_waypoints(g_);
  const PlanResult r = plan(w);
  ASSERT_TRUE(r.path);
  const PlannedPath& path = *r.path;
  const double h = 1e-3;
  krhr::kin::KinematicsState ik;
  Vector3d p_prev = Vector3d::Zero(), v_prev = Vector3d::Zero();
  Eigen::Quaterniond q_prev = Eigen::Quaterniond::Identity();
  krhr::kin::Theta th_prev = krhr::kin::Theta::Zero();
  double v_max = 0, a_max = 0, w_max = 0, jv_max = 0;
  for (int i = 0; i * h <= path.duration_s; ++i) {
    const PathPoint pt = evaluate(path, i * h);
    ASSERT_EQ(krhr::kin::solve_ik_gripper(g_, pt.pose, pt.gripper_m, 0, -1.5707963267948966, ik),
              krhr::kin::KinStatus::kOk);
    const Eigen::Quaterniond q(pt.pose.Q);
    if (i > 0) {
      const Vector3d v = (pt.pose.p - p_prev) / h;
      v_max = std::max(v_max, v.norm());
      w_max = std::max(w_max, q_prev.angularDistance(q) / h);
      jv_max = std::max(jv_max, ((ik.theta - th_prev) / h).cwiseAbs().maxCoeff());
      if (i > 1) a_max = std::max(a_max, (v - v_prev).norm() / h);
      v_prev = v;
    }
    p_prev = pt.pose.p;
    q_prev = q;
    th_prev = ik.theta;
  }
  EXPECT_LE(v_max, limits_.speed_m_s * 1.001);
  EXPECT_LE(w_max, limits_.angular_speed_rad_s * 1.001);
  EXPECT_LE(a_max, kNominalAccelShare * limits_.accel_m_s2 * 1.01);
  EXPECT_LE(jv_max, limits_.joint_speed_rad_s * 1.001);
  // Something is at its limit: the path is not needlessly slow.
  EXPECT_GT(std::max({v_max / limits_.speed_m_s, w_max / limits_.angular_speed_rad_s,
                      a_max / (kNominalAccelShare * limits_.accel_m_s2)}),
            0.9);
}

TEST_F(Planner, OrientationFollowsTheShortestArc) {
  Waypoint a = home_waypoint(g_);
  Waypoint b = a;
  b.q = rotation_deg(30, Vector3d::UnitZ());
  b.q.coeffs() = -b.q.coeffs();  // the same rotation, the other sign
  const PlanResult r = plan({a, b});
  ASSERT_TRUE(r.path);
  const PathSegment& s = r.path->segments[0];
  const PathPoint mid = evaluate(*r.path, s.t_start_s + 0.5 * s.duration_s);
  EXPECT_NEAR(angle(Eigen::Quaterniond(mid.pose.Q), a.q), 15.0 * M_PI / 180.0, 1e-9);
  EXPECT_NEAR(Vector3d(s.rotation_body[0], s.rotation_body[1], s.rotation_body[2]).norm(),
              30.0 * M_PI / 180.0, 1e-12);
}

TEST_F(Planner, AWaypointSpeedSlowsItsSegmentOnly) {
  auto w = three_waypoints(g_);
  const PlanResult fast = plan(w);
  w[2].speed_m_s = 0.01;
  const PlanResult slow = plan(w);
  ASSERT_TRUE(fast.path && slow.path);
  EXPECT_NEAR(slow.path->segments[0].duration_s, fast.path->segments[0].duration_s, 1e-9);
  const double length = (w[2].p_m - w[1].p_m).norm();
  EXPECT_GE(slow.path->segments[1].duration_s, MinJerk::kPeakVelocity * length / 0.01 - 1e-9);
}

TEST_F(Planner, DwellsWaitAtRest) {
  auto w = three_waypoints(g_);
  const PlanResult plain = plan(w);
  w[1].dwell_s = 0.7;
  const PlanResult dwell = plan(w);
  ASSERT_TRUE(plain.path && dwell.path);
  EXPECT_NEAR(dwell.path->duration_s - plain.path->duration_s, 0.7, 1e-9);
  const double t1 = dwell.path->segments[0].t_end_s();
  const PathPoint a = evaluate(*dwell.path, t1 + 0.01);
  const PathPoint b = evaluate(*dwell.path, t1 + 0.69);
  EXPECT_FALSE(a.moving);
  EXPECT_LT((a.pose.p - b.pose.p).norm(), 1e-15);
  EXPECT_EQ(a.target_waypoint, 1);
}

TEST_F(Planner, ABlendPassesNearTheWaypointWithoutStopping) {
  auto w = three_waypoints(g_);
  w[1].blend_m = 0.008;
  const PlanResult blended = plan(w);
  const PlanResult stopped = plan(three_waypoints(g_));
  ASSERT_TRUE(blended.path) << blended.error->message;
  ASSERT_TRUE(stopped.path);
  EXPECT_LT(blended.path->duration_s, stopped.path->duration_s);
  EXPECT_FALSE(blended.path->segments[0].stops_at_end);
  // Closest approach to waypoint 1 and the speed there.
  double closest = 1e9, t_closest = 0;
  for (double t = 0; t < blended.path->duration_s; t += 1e-3) {
    const double d = (evaluate(*blended.path, t).pose.p - w[1].p_m).norm();
    if (d < closest) {
      closest = d;
      t_closest = t;
    }
  }
  EXPECT_LT(closest, 0.008);
  const double speed =
      (evaluate(*blended.path, t_closest + 1e-3).pose.p - evaluate(*blended.path, t_closest).pose.p)
          .norm() /
      1e-3;
  EXPECT_GT(speed, 0.005);
  // Still ends exactly at the last waypoint.
  EXPECT_LT((path_end(*blended.path).pose.p - w[2].p_m).norm(), 1e-12);
}

TEST_F(Planner, RefusesABlendLargerThanHalfASegment) {
  auto w = three_waypoints(g_);
  w[1].blend_m = 0.03;
  const PlanResult r = plan(w);
  ASSERT_FALSE(r.path);
  EXPECT_EQ(r.error->field, "waypoint 1");
  EXPECT_NE(r.error->message.find("exceeds half"), std::string::npos) << r.error->message;
}

TEST_F(Planner, RefusesLeavingTheBoxNamingTheSegment) {
  auto w = three_waypoints(g_);
  w[2].p_m.z() = 0.45;
  const PlanResult r = plan(w);
  ASSERT_FALSE(r.path);
  EXPECT_EQ(r.error->field, "segment 1->2");
  EXPECT_NE(r.error->message.find("workspace box"), std::string::npos) << r.error->message;
}

TEST_F(Planner, RefusesAPathThroughAnInvalidRegionNamingTheSegment) {
  // Inside a (widened) box, but beyond the legs' reach: x = 0.25 m at the home height is not
  // reachable (the valid workspace ends near 0.2 m).
  auto w = three_waypoints(g_);
  w[2].p_m = Vector3d(0.3, 0.0, g_.home_p.z());
  PlanRequest req;
  req.waypoints = w;
  auto checks = default_checks(g_);
  checks.box_min_m = Vector3d::Constant(-1);
  checks.box_max_m = Vector3d::Constant(1);
  const PlanResult r = plan_path(g_, limits_, checks, req);
  ASSERT_FALSE(r.path);
  EXPECT_EQ(r.error->field, "segment 1->2") << r.error->message;
  const bool named = r.error->message.find("not reachable") != std::string::npos ||
                     r.error->message.find("valid workspace") != std::string::npos;
  EXPECT_TRUE(named) << r.error->message;
}

TEST_F(Planner, RefusesASingularityMarginBelowTheStopLevel) {
  const auto w = three_waypoints(g_);
  PlanRequest req;
  req.waypoints = w;
  auto checks = default_checks(g_);
  checks.margin_stop = 0.99;  // nothing is that far from every singularity
  const PlanResult r = plan_path(g_, limits_, checks, req);
  ASSERT_FALSE(r.path);
  EXPECT_EQ(r.error->field, "segment 0->1");
  EXPECT_NE(r.error->message.find("margin"), std::string::npos) << r.error->message;
}

TEST_F(Planner, RefusesBadRequestsNamingTheField) {
  auto w = three_waypoints(g_);
  EXPECT_EQ(plan({}).error->field, "program");
  EXPECT_EQ(plan(w, 3).error->field, "from");
  EXPECT_EQ(plan(w, 2).error->field, "from");  // the last waypoint: nothing to play
  auto bad = w;
  bad[1].gripper_m = 1.0;
  EXPECT_EQ(plan(bad).error->field, "waypoint 1");
  bad = w;
  bad[1].dwell_s = 1;
  bad[1].blend_m = 0.001;
  EXPECT_EQ(plan(bad).error->field, "waypoint 1");
  bad = w;
  bad[2].p_m.x() = std::nan("");
  EXPECT_EQ(plan(bad).error->field, "waypoint 2");
}

TEST_F(Planner, MoveToStartGoesFromTheGivenPoseAtTheReducedSpeed) {
  const auto w = three_waypoints(g_);
  PlanRequest req;
  req.waypoints = w;
  req.from = 1;
  Waypoint here = w[0];
  req.start = here;
  req.speed_factor = 0.25;
  const PlanResult r = plan_path(g_, limits_, default_checks(g_), req);
  ASSERT_TRUE(r.path);
  EXPECT_TRUE(r.path->hold_to_run);
  EXPECT_EQ(r.path->segment_count, 1);
  EXPECT_EQ(r.path->first_waypoint, 1);
  EXPECT_LE(r.path->peak_speed_m_s, 0.25 * limits_.speed_m_s * 1.001);
  EXPECT_LT((path_end(*r.path).pose.p - w[1].p_m).norm(), 1e-12);
}

TEST_F(Planner, SlowsSegmentsDownToTheJointLimits) {
  const auto w = three_waypoints(g_);
  limits_.joint_speed_rad_s = 0.15;
  const PlanResult r = plan(w);
  ASSERT_TRUE(r.path);
  EXPECT_GT(r.passes, 1);
  EXPECT_LE(r.path->peak_joint_speed_rad_s, 0.15 * 1.001);
}

}  // namespace
