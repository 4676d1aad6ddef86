#pragma once

#include <array>
#include <cstdint>

#include "control/controller/mode.hpp"

namespace krhr::rt {

// One control cycle as it is logged (the `samples` table). Trivially copyable: it crosses from
// the control thread to the logger through a lock-free ring.
struct LegMarginsSample {
  double I1 = 0, I2 = 0, I3 = 0, II = 0;
};

struct Sample {
  double t_s = 0;         // time since the session started
  std::uint64_t seq = 0;  // control cycle number
  controller::Mode mode = controller::Mode::kDisabled;
  std::array<double, 9> theta_rad{};  // th_11, th_12, th_13, th_21, ...
  std::array<double, 9> theta_dot_rad_s{};
  std::array<double, 9> torque_Nm{};  // commanded torque
  std::array<double, 3> p_m{};        // platform position in the base frame
  std::array<double, 4> quat_wxyz{1, 0, 0, 0};
  double gripper_opening_m = 0;
  double gripper_offset_m = 0;
  std::array<double, 3> beta_rad{};
  double platform_inv_cond = 0;
  double platform_sigma_min = 0;
  std::array<LegMarginsSample, 3> leg_margins{};
  double latency_us = 0;  // wake-up latency of this cycle
  double compute_us = 0;  // compute time of this cycle
};

}  // namespace krhr::rt
