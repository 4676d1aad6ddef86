#include "control/controller/safety_walls.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>

namespace krhr::controller {
namespace {

// Spring that starts `band` inside [lo, hi] and pushes back towards the inside.
double limit_wall(double value, double lo, double hi, double band, double stiffness) noexcept {
  if (value > hi - band) return -stiffness * (value - (hi - band));
  if (value < lo + band) return stiffness * ((lo + band) - value);
  return 0.0;
}

bool beyond(double value, double lo, double hi, double tolerance) noexcept {
  return value > hi + tolerance || value < lo - tolerance;
}

// The fault level passed on the side that `value` is on.
double level_passed(double value, double lo, double hi, double tolerance) noexcept {
  return value > hi ? hi + tolerance : lo - tolerance;
}

// Records a violation with its detail; the subject is built from `name` and `index` (>= 1,
// appended; 0: none), e.g. ("theta_", 4) -> "theta_4".
void violate(WallResult& out, FaultCode code, std::string_view name, int index, double value,
             double limit) noexcept {
  out.violation = code;
  char subject[24];
  if (index > 0) {
    std::snprintf(subject, sizeof subject, "%.*s%d", static_cast<int>(name.size()), name.data(),
                  index);
  } else {
    std::snprintf(subject, sizeof subject, "%.*s", static_cast<int>(name.size()), name.data());
  }
  out.violation_detail.set_subject(subject);
  out.violation_detail.value = value;
  out.violation_detail.limit = limit;
}

void joint_walls(const kin::Geometry& g, const ControllerConfig& c, const kin::Theta& theta,
                 WallResult& out) noexcept {
  const double band = c.joint_wall_band_rad;
  const double k = c.joint_wall_stiffness_Nm_rad;
  for (int leg = 0; leg < 3; ++leg) {
    const int j = 3 * leg;
    const kin::Range* lims[3] = {&g.lim_th1, &g.lim_th2, &g.lim_th3};
    for (int a = 0; a < 3; ++a) {
      const double th = theta[j + a];
      out.torque_Nm[j + a] += limit_wall(th, lims[a]->min, lims[a]->max, band, k);
      if (beyond(th, lims[a]->min, lims[a]->max, c.joint_fault_beyond_rad)) {
        violate(out, FaultCode::kJointLimit, "theta_", j + a + 1, th,
                level_passed(th, lims[a]->min, lims[a]->max, c.joint_fault_beyond_rad));
      }
    }
    // Relative limit on th_2 - th_3: the wall acts on both joints, in opposite senses.
    const double rel = theta[j + 1] - theta[j + 2];
    const double w = limit_wall(rel, g.lim_rel.min, g.lim_rel.max, band, k);
    out.torque_Nm[j + 1] += w;
    out.torque_Nm[j + 2] -= w;
    if (beyond(rel, g.lim_rel.min, g.lim_rel.max, c.joint_fault_beyond_rad)) {
      char name[16];
      std::snprintf(name, sizeof name, "leg%d_rel", leg + 1);
      violate(out, FaultCode::kJointLimit, name, 0, rel,
              level_passed(rel, g.lim_rel.min, g.lim_rel.max, c.joint_fault_beyond_rad));
    }
  }
}

void velocity_walls(const ControllerConfig& c, const kin::Theta& theta_dot,
                    WallResult& out) noexcept {
  const double vmax = c.joint_velocity_limit_rad_s;
  for (int j = 0; j < 9; ++j) {
    const double v = theta_dot[j];
    if (std::abs(v) > vmax) {
      out.torque_Nm[j] -= c.velocity_limit_damping_Nms * (v - std::copysign(vmax, v));
    }
    if (std::abs(v) > 1.5 * vmax) {
      violate(out, FaultCode::kVelocityLimit, "theta_dot_", j + 1, v, std::copysign(1.5 * vmax, v));
    }
  }
}

void workspace_walls(const ControllerConfig& c, const kin::KinematicsState& s,
                     WallResult& out) noexcept {
  const WorkspaceBox& box = c.workspace;
  kin::Wrench w = kin::Wrench::Zero();
  for (int a = 0; a < 3; ++a) {
    const double x = s.pose.p[a];
    w[a] = limit_wall(x, box.min_m[a], box.max_m[a], box.band_m, box.stiffness_N_m);
    if (beyond(x, box.min_m[a], box.max_m[a], box.fault_beyond_m)) {
      constexpr const char* kAxes[] = {"p_x", "p_y", "p_z"};
      violate(out, FaultCode::kWorkspace, kAxes[a], 0, x,
              level_passed(x, box.min_m[a], box.max_m[a], box.fault_beyond_m));
    }
  }
  if (!w.isZero()) out.torque_Nm += kin::joint_torques_for_wrench(s, w);
}

void singularity_walls(const kin::Geometry& g, const ControllerConfig& c,
                       const kin::KinematicsState& s, const kin::Theta& theta_dot, double warn,
                       double stop, WallResult& out) noexcept {
  char worst_name[24] = "platform_inv_cond";
  for (int leg = 0; leg < 3; ++leg) {
    const auto& m = s.legs[static_cast<std::size_t>(leg)].margins;
    const double margin = std::min({m.I1, m.I2, m.I3, m.II});
    if (margin < out.worst_margin) {
      const char* which = margin == m.I1   ? "I1"
                          : margin == m.I2 ? "I2"
                          : margin == m.I3 ? "I3"
                                           : "II";
      std::snprintf(worst_name, sizeof worst_name, "leg%d_%s", leg + 1, which);
    }
    out.worst_margin = std::min(out.worst_margin, margin);
    if (margin >= warn) continue;
    out.singularity_wall_active = true;
    // Gradient of the leg's margin with respect to its own joints, by central differences.
    const kin::Vector3d th = kin::leg_theta(s.theta, leg);
    kin::Vector3d grad = kin::Vector3d::Zero();
    constexpr double h = 1e-6;
    for (int a = 0; a < 3; ++a) {
      kin::Vector3d plus = th, minus = th;
      plus[a] += h;
      minus[a] -= h;
      const double mp = leg_min_margin(g, leg, plus);
      const double mm = leg_min_margin(g, leg, minus);
      if (mp < 0 || mm < 0) continue;
      grad[a] = (mp - mm) / (2 * h);
    }
    const double norm = grad.norm();
    if (norm < 1e-9) continue;
    const kin::Vector3d dir = grad / norm;
    const double depth = std::clamp((warn - margin) / (warn - stop), 0.0, 1.5);
    const double approach_rate = grad.dot(kin::leg_theta(theta_dot, leg));  // dm/dt
    const double push = c.singularity_wall_torque_Nm * depth * depth +
                        c.singularity_wall_damping_Nms * std::max(0.0, -approach_rate) / norm;
    // Inside the wall the leg is also damped in every direction, so that a steady push does
    // not slide the platform along the wall: it comes to rest there.
    out.torque_Nm.segment<3>(3 * leg) +=
        push * dir - c.singularity_wall_drag_Nms * depth * kin::leg_theta(theta_dot, leg);
  }
  if (s.platform_margin.inv_cond < out.worst_margin) {
    std::snprintf(worst_name, sizeof worst_name, "platform_inv_cond");
  }
  out.worst_margin = std::min(out.worst_margin, s.platform_margin.inv_cond);
  if (out.worst_margin < stop) {
    violate(out, FaultCode::kMarginStop, worst_name, 0, out.worst_margin, stop);
  }
}

}  // namespace

double leg_min_margin(const kin::Geometry& g, int leg, const kin::Vector3d& theta_leg) noexcept {
  kin::LegState state;
  if (kin::leg_fk(g, leg, theta_leg, state) != kin::KinStatus::kOk) return -1.0;
  (void)kin::leg_differential(g, leg, state);  // margins are written even when M is singular
  const auto& m = state.margins;
  return std::min({m.I1, m.I2, m.I3, m.II});
}

void evaluate_walls(const kin::Geometry& g, const ControllerConfig& config,
                    const kin::KinematicsState& state, const kin::Theta& theta_dot,
                    double margin_warn, double margin_stop, WallResult& result) noexcept {
  result = WallResult{};
  joint_walls(g, config, state.theta, result);
  velocity_walls(config, theta_dot, result);
  workspace_walls(config, state, result);
  singularity_walls(g, config, state, theta_dot, margin_warn, margin_stop, result);
}

}  // namespace krhr::controller
