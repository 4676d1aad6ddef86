#pragma once

// A recorded session made up for the benchmarks: the platform moving smoothly about home (a
// slow Lissajous figure, the gripper opening and closing), every sample from the inverse
// kinematics of that pose (so the review's 3D replay of any instant is valid), modes changing
// every minute and events as the station writes them. Stored through the SessionWriter, so the
// rows, the overview buckets and the events are as a real run leaves them.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kinematics_state.hpp"
#include "control/rt/spsc_ring.hpp"
#include "server/store/session_store.hpp"
#include "server/store/session_writer.hpp"

namespace krhr::bench {

struct SyntheticSession {
  std::int64_t id = 0;
  std::size_t rows = 0;
  double duration_s = 0;
};

inline SyntheticSession write_synthetic_session(const std::filesystem::path& file, double seconds,
                                                double rate_hz) {
  const kin::Geometry g = kin::default_geometry();
  store::SessionStore sessions(file);
  SyntheticSession out;
  out.id = sessions.begin_session("bench", "{}", 1000);
  constexpr std::size_t kBatch = 25'000;
  rt::SpscRing<rt::Sample> samples(kBatch + 1);
  rt::SpscRing<rt::Event> events(1024);
  store::SessionWriter writer(file, out.id, samples, events, {.log_hz = 0});
  const auto n = static_cast<std::size_t>(seconds * rate_hz);
  const controller::Mode modes[] = {controller::Mode::kHold, controller::Mode::kGuide,
                                    controller::Mode::kJog, controller::Mode::kPlayback};
  kin::KinematicsState state;
  controller::Mode mode = controller::Mode::kHold;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    kin::Pose pose;
    pose.p = g.home_p + kin::Vector3d(0.04 * std::sin(0.21 * t), 0.03 * std::sin(0.13 * t + 1),
                                      0.02 * std::sin(0.07 * t));
    const double yaw = 0.15 * std::sin(0.05 * t);
    pose.Q << std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1;
    const double opening = g.grip_g0 + 0.3 * (g.grip_max - g.grip_g0) * std::sin(0.3 * t);
    if (kin::solve_ik_gripper(g, pose, opening, 0.0, -1.5707963267948966, state) !=
        kin::KinStatus::kOk) {
      throw std::runtime_error("synthetic session: a pose of the figure is not reachable");
    }
    const controller::Mode now = modes[static_cast<std::size_t>(t / 60.0) % 4];
    if (now != mode) {
      rt::Event e;
      e.t_s = t;
      e.kind = rt::EventKind::kModeChange;
      e.set_name(controller::to_string(now));
      e.set_text("synthetic");
      (void)events.push(e);
      mode = now;
    }
    rt::Sample s;
    s.t_s = t;
    s.seq = static_cast<std::uint64_t>(t * 1000);
    s.mode = mode;
    for (int j = 0; j < 9; ++j) {
      const auto i = static_cast<std::size_t>(j);
      s.theta_rad[i] = state.theta[j];
      s.theta_dot_rad_s[i] = 0.05 * std::cos(0.2 * t + j);
      s.torque_Nm[i] = 0.2 * std::sin(0.4 * t + j);
    }
    for (int a = 0; a < 3; ++a)
      s.p_m[static_cast<std::size_t>(a)] = state.pose.p[a];
    const Eigen::Quaterniond q(state.pose.Q);
    s.quat_wxyz = {q.w(), q.x(), q.y(), q.z()};
    s.gripper_opening_m = state.gripper.opening_m;
    s.gripper_offset_m = state.gripper.offset_m;
    for (int b = 0; b < 3; ++b)
      s.beta_rad[static_cast<std::size_t>(b)] = state.beta[b];
    s.platform_inv_cond = state.platform_margin.inv_cond;
    s.platform_sigma_min = state.platform_margin.sigma_min;
    for (std::size_t l = 0; l < 3; ++l) {
      const auto& m = state.legs[l].margins;
      s.leg_margins[l] = {m.I1, m.I2, m.I3, m.II};
    }
    s.latency_us = 40 + 10 * std::sin(t);
    s.compute_us = 12 + 2 * std::cos(t);
    if (!samples.push(s)) throw std::runtime_error("synthetic session: ring full");
    if (samples.size() >= kBatch) writer.write_batch();
  }
  writer.stop();
  sessions.end_session(out.id, store::EndReason::kStopped);
  out.rows = n;
  out.duration_s = seconds;
  return out;
}

}  // namespace krhr::bench
