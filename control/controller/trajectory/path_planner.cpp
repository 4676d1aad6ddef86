#include "control/controller/trajectory/path_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "control/controller/trajectory/min_jerk.hpp"
#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/worst_margin.hpp"

namespace krhr::trajectory {
namespace {

constexpr double kMinSegmentDuration_s = 0.05;
constexpr int kMaxPasses = 8;

std::string format(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

// One leg of the path before timing: from point i to point i + 1.
struct Move {
  const Waypoint* from = nullptr;
  const Waypoint* to = nullptr;
  int target_index = 0;  // program index of `to`
  double length_m = 0;
  double angle_rad = 0;
  double dgripper_m = 0;
  double duration_s = 0;
  double speed_m_s = 0;
};

// The error field (program indices, from 0) and the words for a person (waypoints from 1).
std::string segment_name(const PlanRequest& r, const Move& m) {
  if (r.start) return "segment start->" + std::to_string(m.target_index);
  return "segment " + std::to_string(m.target_index - 1) + "->" + std::to_string(m.target_index);
}

std::string segment_words(const PlanRequest& r, const Move& m) {
  if (r.start) return "the move to waypoint " + std::to_string(m.target_index + 1);
  return "the segment from waypoint " + std::to_string(m.target_index) + " to " +
         std::to_string(m.target_index + 1);
}

std::optional<PlanError> check_waypoint(const kin::Geometry& g, const Waypoint& w,
                                        const std::string& field) {
  if (!w.p_m.allFinite() || !w.q.coeffs().allFinite() || !std::isfinite(w.gripper_m) ||
      !std::isfinite(w.dwell_s) || !std::isfinite(w.speed_m_s) || !std::isfinite(w.blend_m)) {
    return PlanError{field, "every number of a waypoint must be finite"};
  }
  if (std::abs(w.q.norm() - 1.0) > 1e-6) {
    return PlanError{field, "orientation must be a unit quaternion"};
  }
  if (w.gripper_m < g.grip_min - 1e-9 || w.gripper_m > g.grip_max + 1e-9) {
    return PlanError{field, format("gripper opening %.4f m outside %.4f..%.4f m", w.gripper_m,
                                   g.grip_min, g.grip_max)};
  }
  if (w.dwell_s < 0 || w.speed_m_s < 0 || w.blend_m < 0) {
    return PlanError{field, "dwell, speed and blend must not be negative"};
  }
  if (w.blend_m > 0 && w.dwell_s > 0) {
    return PlanError{field, "a waypoint either blends (blend > 0) or dwells (dwell > 0), not both"};
  }
  return std::nullopt;
}

double profile_duration(double distance, double speed, double accel) {
  if (distance <= 0) return 0;
  return std::max(MinJerk::kPeakVelocity * distance / speed,
                  std::sqrt(MinJerk::kPeakAcceleration * distance / accel));
}

// Segments on the time line from the moves' durations, dwells and blends.
// The first point's dwell is not waited (the path starts there).
void lay_out(const std::vector<Move>& moves, PlannedPath& path) {
  path.segment_count = static_cast<int>(moves.size());
  double t_end_previous = 0;
  for (std::size_t i = 0; i < moves.size(); ++i) {
    const Move& m = moves[i];
    PathSegment& s = path.segments[i];
    const kin::Vector3d dp = m.to->p_m - m.from->p_m;
    const kin::Vector3d rotation = shortest_rotation(m.from->q, m.to->q);
    s.p0_m = {m.from->p_m.x(), m.from->p_m.y(), m.from->p_m.z()};
    s.q0_wxyz = {m.from->q.w(), m.from->q.x(), m.from->q.y(), m.from->q.z()};
    s.gripper0_m = m.from->gripper_m;
    s.dp_m = {dp.x(), dp.y(), dp.z()};
    s.rotation_body = {rotation.x(), rotation.y(), rotation.z()};
    s.dgripper_m = m.dgripper_m;
    s.duration_s = m.duration_s;
    s.target_waypoint = m.target_index;
    s.stops_at_end = true;
    if (i == 0) {
      s.t_start_s = 0;
    } else {
      PathSegment& previous = path.segments[i - 1];
      const double blend = m.from->blend_m;
      if (blend > 0) {
        // Start while the previous segment is still `blend` away from its end.
        const double x = MinJerk::inverse(1.0 - blend / moves[i - 1].length_m);
        s.t_start_s = previous.t_start_s + x * previous.duration_s;
        previous.stops_at_end = false;
      } else {
        s.t_start_s = t_end_previous + m.from->dwell_s;
      }
    }
    t_end_previous = std::max(t_end_previous, s.t_end_s());
  }
  path.final_dwell_s = moves.back().to->dwell_s;
  path.duration_s = t_end_previous + path.final_dwell_s;
}

std::string validity_text(const kin::Validity& v) {
  if (!v.limits_ok) return "a joint limit";
  if (!v.branch_ok) return "another assembly branch of a leg";
  if (!v.leg_margins_ok) return "a leg singularity margin below its validity threshold";
  if (!v.swing_ok) return "a redundant angle beyond its swing range";
  if (!v.platform_ok) return "a platform singularity margin below its validity threshold";
  return "an invalid configuration";
}

// Index into `moves` of the segment in progress at tau (the first not yet finished).
std::size_t active_move(const PlannedPath& path, double tau) {
  std::size_t k = 0;
  while (k + 1 < static_cast<std::size_t>(path.segment_count) &&
         path.segments[k].t_end_s() <= tau) {
    ++k;
  }
  return k;
}

struct Peaks {
  double v = 0, w = 0, a = 0, alpha = 0, jv = 0, ja = 0;
};

}  // namespace

PlanResult plan_path(const kin::Geometry& g, const PathLimits& limits, const PathChecks& checks,
                     const PlanRequest& request) {
  PlanResult result;
  const auto fail = [&](std::string field, std::string message) {
    result.error = PlanError{std::move(field), std::move(message)};
    return std::move(result);
  };
  const int n = static_cast<int>(request.waypoints.size());
  if (n == 0) return fail("program", "the program has no waypoints: record some first");
  if (request.from < 0 || request.from >= n) {
    return fail("from", "there is no waypoint " + std::to_string(request.from + 1) +
                            ": the program has " + std::to_string(n) + " (index " +
                            std::to_string(request.from) + " outside 0.." + std::to_string(n - 1) +
                            ")");
  }
  if (!(request.speed_factor > 0 && request.speed_factor <= 1)) {
    return fail("speed_factor", "speed factor must be in (0, 1]");
  }
  for (int i = 0; i < n; ++i) {
    if (auto e = check_waypoint(g, request.waypoints[static_cast<std::size_t>(i)],
                                "waypoint " + std::to_string(i))) {
      return fail(e->field, "waypoint " + std::to_string(i + 1) + ": " + e->message);
    }
  }
  // The points the path passes: the start (move_to_start) or the program from `from`.
  std::vector<Waypoint> points;
  std::vector<int> indices;
  if (request.start) {
    if (auto e = check_waypoint(g, *request.start, "start")) return fail(e->field, e->message);
    Waypoint start = *request.start;
    start.dwell_s = 0;
    start.blend_m = 0;
    Waypoint goal = request.waypoints[static_cast<std::size_t>(request.from)];
    goal.blend_m = 0;
    goal.dwell_s = 0;
    points = {start, goal};
    indices = {-1, request.from};
  } else {
    for (int i = request.from; i < n; ++i) {
      points.push_back(request.waypoints[static_cast<std::size_t>(i)]);
      indices.push_back(i);
    }
    points.back().blend_m = 0;  // the path ends at rest
  }
  if (points.size() < 2) {
    return fail("from", "waypoint " + std::to_string(request.from + 1) +
                            " is the last one: nothing to play from there");
  }
  if (points.size() - 1 > static_cast<std::size_t>(kMaxPathSegments)) {
    return fail("program",
                "a path has at most " + std::to_string(kMaxPathSegments + 1) + " waypoints");
  }

  const double f = request.speed_factor;
  const double a_lin = kNominalAccelShare * limits.accel_m_s2 * f * f;
  const double a_ang = kNominalAccelShare * limits.angular_accel_rad_s2 * f * f;
  std::vector<Move> moves(points.size() - 1);
  for (std::size_t i = 0; i < moves.size(); ++i) {
    Move& m = moves[i];
    m.from = &points[i];
    m.to = &points[i + 1];
    m.target_index = indices[i + 1];
    m.length_m = (m.to->p_m - m.from->p_m).norm();
    m.angle_rad = shortest_rotation(m.from->q, m.to->q).norm();
    m.dgripper_m = m.to->gripper_m - m.from->gripper_m;
    const double speed =
        m.to->speed_m_s > 0 ? std::min(m.to->speed_m_s, limits.speed_m_s) : limits.speed_m_s;
    m.speed_m_s = speed * f;
    m.duration_s =
        std::max({kMinSegmentDuration_s, profile_duration(m.length_m, m.speed_m_s, a_lin),
                  profile_duration(m.angle_rad, limits.angular_speed_rad_s * f, a_ang),
                  profile_duration(std::abs(m.dgripper_m), limits.gripper_speed_m_s * f, 1e9)});
  }
  for (std::size_t i = 1; i < moves.size(); ++i) {
    const double blend = points[i].blend_m;
    if (blend <= 0) continue;
    const double shorter = std::min(moves[i - 1].length_m, moves[i].length_m);
    if (blend > 0.5 * shorter) {
      return fail("waypoint " + std::to_string(indices[i]),
                  "waypoint " + std::to_string(indices[i] + 1) + ": " +
                      format("blend radius %.4f m exceeds half the shorter adjacent segment "
                             "(%.4f m): at most %.4f m",
                             blend, shorter, 0.5 * shorter));
    }
  }

  auto path = std::make_unique<PlannedPath>();
  path->first_waypoint = request.from;
  path->hold_to_run = request.start.has_value();
  const double h = checks.sample_period_s;
  kin::KinematicsState state;
  for (int pass = 1; pass <= kMaxPasses; ++pass) {
    result.passes = pass;
    lay_out(moves, *path);
    std::vector<double> stretch(moves.size(), 1.0);
    Peaks peaks;
    const int samples = static_cast<int>(std::ceil(path->duration_s / h)) + 1;
    kin::Vector3d p_prev = kin::Vector3d::Zero(), v_prev = kin::Vector3d::Zero();
    kin::Vector3d w_prev = kin::Vector3d::Zero();
    Eigen::Quaterniond q_prev = Eigen::Quaterniond::Identity();
    kin::Theta th_prev = kin::Theta::Zero(), thd_prev = kin::Theta::Zero();
    for (int i = 0; i < samples; ++i) {
      const double tau = std::min(i * h, path->duration_s);
      const PathPoint pt = evaluate(*path, tau);
      const std::size_t k = active_move(*path, tau);
      const std::string where = [&] {
        return segment_words(request, moves[k]) +
               format(" at %.0f %% of its time",
                      100.0 * std::clamp((tau - path->segments[k].t_start_s) /
                                             path->segments[k].duration_s,
                                         0.0, 1.0));
      }();
      if ((pt.pose.p.array() < checks.box_min_m.array()).any() ||
          (pt.pose.p.array() > checks.box_max_m.array()).any()) {
        return fail(segment_name(request, moves[k]),
                    where + " leaves the workspace box: position " +
                        format("[%.3f %.3f ", pt.pose.p.x(), pt.pose.p.y()) +
                        format("%.3f] m", pt.pose.p.z()));
      }
      const kin::KinStatus st =
          kin::solve_ik_gripper(g, pt.pose, pt.gripper_m, 0.0, checks.beta3_rad, state);
      if (st != kin::KinStatus::kOk) {
        return fail(segment_name(request, moves[k]),
                    where + " is not reachable: " + std::string(kin::to_string(st)));
      }
      if (!state.valid) {
        return fail(segment_name(request, moves[k]),
                    where + " leaves the valid workspace: " + validity_text(state.validity));
      }
      const double margin = kin::worst_margin(state);
      if (margin < checks.margin_stop) {
        return fail(segment_name(request, moves[k]),
                    where + format(" passes a singularity: margin %.3f below margin_stop %.3f",
                                   margin, checks.margin_stop));
      }
      const Eigen::Quaterniond q(pt.pose.Q);
      if (i > 0) {
        const kin::Vector3d v = (pt.pose.p - p_prev) / h;
        const kin::Vector3d w = shortest_rotation(q_prev, q) / h;
        const kin::Theta thd = (state.theta - th_prev) / h;
        Peaks here;
        here.v = v.norm();
        here.w = w.norm();
        here.jv = thd.cwiseAbs().maxCoeff();
        if (i > 1) {
          here.a = (v - v_prev).norm() / h;
          here.alpha = (w - w_prev).norm() / h;
          here.ja = ((thd - thd_prev) / h).cwiseAbs().maxCoeff();
        }
        const double ratio = std::max(
            {here.v / (limits.speed_m_s * f), here.w / (limits.angular_speed_rad_s * f),
             here.jv / (limits.joint_speed_rad_s * f), std::sqrt(here.a / a_lin),
             std::sqrt(here.alpha / a_ang),
             std::sqrt(here.ja / (kNominalAccelShare * limits.joint_accel_rad_s2 * f * f))});
        stretch[k] = std::max(stretch[k], ratio);
        peaks.v = std::max(peaks.v, here.v);
        peaks.w = std::max(peaks.w, here.w);
        peaks.a = std::max(peaks.a, here.a);
        peaks.alpha = std::max(peaks.alpha, here.alpha);
        peaks.jv = std::max(peaks.jv, here.jv);
        peaks.ja = std::max(peaks.ja, here.ja);
        v_prev = v;
        w_prev = w;
        thd_prev = thd;
      }
      p_prev = pt.pose.p;
      q_prev = q;
      th_prev = state.theta;
    }
    bool stretched = false;
    for (std::size_t k = 0; k < moves.size(); ++k) {
      if (stretch[k] > 1.001) {
        moves[k].duration_s *= stretch[k] * 1.02;
        stretched = true;
      }
    }
    if (!stretched) {
      path->peak_speed_m_s = peaks.v;
      path->peak_angular_speed_rad_s = peaks.w;
      path->peak_accel_m_s2 = peaks.a;
      path->peak_angular_accel_rad_s2 = peaks.alpha;
      path->peak_joint_speed_rad_s = peaks.jv;
      path->peak_joint_accel_rad_s2 = peaks.ja;
      // The time scale may change only as fast as the other half of each acceleration limit
      // allows at the path's peak speeds: |a| <= a_path * sigma^2 + v_path * sigma_rate.
      const double share = 1.0 - kNominalAccelShare;
      double rate = 1e9;
      if (peaks.v > 0) rate = std::min(rate, share * limits.accel_m_s2 * f * f / peaks.v);
      if (peaks.w > 0) rate = std::min(rate, share * limits.angular_accel_rad_s2 * f * f / peaks.w);
      if (peaks.jv > 0) rate = std::min(rate, share * limits.joint_accel_rad_s2 * f * f / peaks.jv);
      path->sigma_rate_max = std::min(rate, 50.0);
      result.path = std::move(path);
      return result;
    }
  }
  return fail("program", "the path could not be timed within the joint limits");
}

}  // namespace krhr::trajectory
