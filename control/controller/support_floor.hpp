#pragma once

#include <cstddef>

#include "control/controller/params.hpp"
#include "control/kinematics/types.hpp"

namespace krhr::controller {

// The robot has no brakes: while the drives are enabled the motors carry the platform. The
// live parameters that could let it sink or take its last stiffness away have floors, derived
// from the model: N = the largest gravity-compensation torque of any joint (the configured
// payload: platform, jaws and tool) where the robot is.
//
//   torque_limit      >= kTorqueHeadroom N: carries a payload 10 % heavier than configured
//                        (or a 10 % error of the gravity model) here;
//   torque_rate_limit >= kTorqueHeadroom N / t, t = sqrt(2 kCatchDrop_m / g) = 20 ms: from zero
//                        (enabling) the torque reaches that before a freely falling platform
//                        has dropped 2 mm;
//   hold_stiffness,
//   guide_stiffness   >= (kTorqueHeadroom - 1) N / kSagMax_rad: the 10 % model error is carried
//                        within 0.01 rad of joint deflection (about 2 mm at the platform).
//
// N depends on the pose (0.35 N m at home for the default robot; over the valid workspace it
// reaches more than the motors' 1.03 N m), so the floors are checked where the robot is when a
// parameter changes and when the drives are enabled, and the torque clamp itself never cuts
// into the gravity torque (support_clamp_Nm()): moving on into poses that need more does not
// let the platform sink either.
inline constexpr double kTorqueHeadroom = 1.1;
inline constexpr double kCatchDrop_m = 0.002;
inline constexpr double kSagMax_rad = 0.01;

struct SupportFloors {
  double need_Nm = 0;  // N
  double torque_limit_Nm = 0;
  double torque_rate_Nm_s = 0;
  double stiffness_Nm_rad = 0;
};

// N of a gravity-compensation torque vector (max |g_j|).
[[nodiscard]] double support_need_Nm(const kin::Theta& gravity_Nm) noexcept;
[[nodiscard]] SupportFloors support_floors(double need_Nm) noexcept;

// Whether parameter `id` may take `value` while the drives carry the robot (parameters without
// a floor always may). If not, writes the reason, naming the floor and why, into `message`.
// Allocation-free (the control thread checks commands with it).
[[nodiscard]] bool support_allows(const SupportFloors& floors, ParamId id, double value,
                                  char* message, std::size_t message_size) noexcept;

// The first parameter of `params` below its floor (and the reason in `message`), or kCount.
[[nodiscard]] ParamId first_unsupported(const SupportFloors& floors, const ParamSet& params,
                                        char* message, std::size_t message_size) noexcept;

// The clamp of joint j's torque: the live torque_limit, but never less than kTorqueHeadroom
// times the joint's gravity torque (so the limit never lets the platform sink), and never more
// than the hardware's `ceiling_Nm`.
[[nodiscard]] double support_clamp_Nm(double torque_limit_Nm, double gravity_Nm,
                                      double ceiling_Nm) noexcept;

}  // namespace krhr::controller
