#pragma once

#include <array>
#include <cstdint>

#include "control/controller/fault_detail.hpp"
#include "control/controller/mode.hpp"
#include "control/rt/sample.hpp"

namespace krhr::rt {

// Everything the station publishes about one control cycle: the WebSocket `state` message,
// /api/status and /metrics are built from it. Plain arrays (trivially copyable): it crosses
// from the control thread through a SeqLock.
using Vec3 = std::array<double, 3>;

struct LegSnapshot {
  Vec3 O{}, E{}, F{}, G{}, r{};  // bodies for drawing (base frame, m)
  double I1 = 0, I2 = 0, I3 = 0, I = 0, II = 0;
  bool branch_ok = false;
  bool limits_ok = false;
};

struct DriveSnapshot {
  std::uint8_t state = 0;  // CiA 402 state (canopen::Cia402State as an integer)
  bool fresh = false;      // feedback arrived this cycle
  bool fault = false;
  std::uint16_t error_code = 0;  // last EMCY / 0x603F error code
};

struct TimingSnapshot {
  double rate_hz = 0;
  double latency_p99_us = 0;
  double latency_max_us = 0;
  double compute_mean_us = 0;
  double compute_max_us = 0;
  std::uint64_t overruns = 0;
  std::uint64_t cycles = 0;
  double cycle_latency_us = 0;  // wake-up latency of the cycle that published this state
  double cycle_compute_us = 0;  // compute time of the latest finished cycle
};

// Feedback timing of one bus (times from the cycle start, when SYNC was queued).
struct BusTimingSnapshot {
  double feedback_deadline_us = 0;  // the bus plan's deadline for the last TPDO1
  double last_feedback_us = -1;     // latest on-time TPDO1 arrival in the last 100 cycles; -1 none
  double max_feedback_us = -1;      // latest on-time TPDO1 arrival since start; -1 none
  double worst_cycle_us = 0;        // the bus plan's worst cycle
  std::uint64_t late_frames = 0;    // TPDO1 after the deadline since start
};

struct StateSnapshot {
  double t_s = 0;
  std::uint64_t seq = 0;
  controller::Mode mode = controller::Mode::kDisabled;
  std::uint16_t fault_code = 0;
  controller::FaultDetail fault_detail;  // what crossed its limit (in fault)
  bool enabling = false;
  bool kinematics_ok = false;
  bool simulated = true;

  Vec3 p{};
  std::array<double, 4> quat_wxyz{1, 0, 0, 0};
  double gripper_opening_m = 0;
  double gripper_offset_m = 0;
  double gripper_command_m = 0;
  Vec3 beta{};
  double beta3_target = 0;

  double platform_inv_cond = 0;
  double platform_sigma_min = 0;
  double platform_sigma_max = 0;
  std::array<LegSnapshot, 3> legs{};
  std::array<Vec3, 3> platform_joints{};
  double margin_warn = 0;
  double margin_stop = 0;
  double worst_margin = 0;
  bool singularity_wall = false;
  bool contact = false;

  // Playback: trajectory::RunState as an integer, the waypoint approached (-1: none).
  std::uint8_t playback_state = 0;
  bool playback_to_start = false;
  std::int32_t playback_waypoint = -1;
  double playback_progress = 0;
  double speed_scale = 1;

  std::array<double, 9> theta{};
  std::array<double, 9> theta_dot{};
  std::array<double, 9> torque_Nm{};
  std::array<double, 9> reference{};
  std::array<double, 9> external_torque_Nm{};

  // Simulation: the wrench the virtual hand applies to the platform (base frame, at its origin).
  bool hand_active = false;
  Vec3 hand_force_N{};
  Vec3 hand_torque_Nm{};

  TimingSnapshot timing;
  std::array<DriveSnapshot, 9> drives{};
  std::array<double, 4> bus_load{};  // fraction of capacity, per bus (simulated buses only)
  std::uint8_t bus_count = 0;
  std::array<BusTimingSnapshot, 4> bus_timing{};  // per bus of the drive plan, real or simulated
  std::uint8_t bus_timing_count = 0;
  std::uint64_t samples_dropped = 0;  // sample ring overflows
  std::uint64_t events_dropped = 0;
};

// The sample (what the session log records of a cycle) of a published state. Used by the
// control thread to log and by the server's live streams, so both carry the same values.
constexpr Sample sample_of(const StateSnapshot& s) noexcept {
  Sample sample;
  sample.t_s = s.t_s;
  sample.seq = s.seq;
  sample.mode = s.mode;
  sample.theta_rad = s.theta;
  sample.theta_dot_rad_s = s.theta_dot;
  sample.torque_Nm = s.torque_Nm;
  sample.p_m = s.p;
  sample.quat_wxyz = s.quat_wxyz;
  sample.gripper_opening_m = s.gripper_opening_m;
  sample.gripper_offset_m = s.gripper_offset_m;
  sample.beta_rad = s.beta;
  sample.platform_inv_cond = s.platform_inv_cond;
  sample.platform_sigma_min = s.platform_sigma_min;
  for (std::size_t i = 0; i < 3; ++i)
    sample.leg_margins[i] = {s.legs[i].I1, s.legs[i].I2, s.legs[i].I3, s.legs[i].II};
  sample.latency_us = s.timing.cycle_latency_us;
  sample.compute_us = s.timing.cycle_compute_us;
  return sample;
}

}  // namespace krhr::rt
