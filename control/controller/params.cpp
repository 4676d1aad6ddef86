#include "control/controller/params.hpp"

#include <cmath>

namespace krhr::controller {
namespace {

constexpr std::array<ParamInfo, kParamCount> kTable{{
    {ParamId::kGuideDampingLinear, "guide_damping_linear", "N s/m", 0.0, 60.0, 6.0, false,
     "Translational damping felt while guiding the platform by hand"},
    {ParamId::kGuideDampingAngular, "guide_damping_angular", "N m s/rad", 0.0, 2.0, 0.12, false,
     "Rotational damping felt while guiding the platform by hand"},
    {ParamId::kGuideJointDamping, "guide_joint_damping", "N m s/rad", 0.0, 0.2, 0.004, false,
     "Small joint damping added in guide"},
    {ParamId::kGuideSpeedLimit, "guide_speed_limit", "m/s", 0.02, 1.0, 0.12, true,
     "Hand-guiding speed above which the damping grows steeply (soft speed limit)"},
    {ParamId::kGuideAngularSpeedLimit, "guide_angular_speed_limit", "rad/s", 0.1, 10.0, 1.2, true,
     "Hand-guiding angular speed above which the damping grows steeply"},
    {ParamId::kGuideStiffness, "guide_stiffness", "N m/rad", 0.0, 60.0, 12.0, true,
     "Joint stiffness towards the guide reference (redundancy pull and rest hold)"},
    {ParamId::kRedundancyDamping, "redundancy_damping", "N m s/rad", 0.0, 1.0, 0.15, false,
     "Joint damping of the redundant motions only (beta_3, jaws): the operator does not feel it"},
    {ParamId::kVelocityThreshold, "velocity_threshold", "rad/s", 0.001, 1.0, 0.03, false,
     "Reference update: the reference follows a joint moving faster than this"},
    {ParamId::kPositionThreshold, "position_threshold", "rad", 0.0, 0.1, 0.004, false,
     "Reference update: at rest, an offset larger than this is adopted as the new reference"},
    {ParamId::kHoldStiffness, "hold_stiffness", "N m/rad", 0.0, 120.0, 60.0, true,
     "Joint stiffness in hold, jog and playback"},
    {ParamId::kHoldDamping, "hold_damping", "N m s/rad", 0.0, 2.0, 0.25, true,
     "Joint damping in hold, jog and playback"},
    {ParamId::kTorqueLimit, "torque_limit", "N m", 0.0, 1.03, 1.0, true,
     "Largest torque commanded to any motor (EC 90 flat peak about 1.03 N m)"},
    {ParamId::kTorqueRateLimit, "torque_rate_limit", "N m/s", 1.0, 1000.0, 150.0, true,
     "Largest change of commanded torque per second"},
    {ParamId::kBeta3Mode, "beta3_mode", "", 0.0, 1.0, 0.0, false,
     "0: beta_3 held at beta3_target; 1: beta_3 driven to the value maximising the margin"},
    {ParamId::kBeta3Target, "beta3_target", "rad", -3.14159265358979, 3.14159265358979,
     -1.5707963267948966, false, "Constant beta_3 (GEOMETRY.md 6.1: 270 deg)"},
    {ParamId::kBeta3Rate, "beta3_rate", "rad/s", 0.01, 2.0, 0.3, false,
     "Rate limit of the beta_3 target in max-margin mode"},
    {ParamId::kMarginWarn, "margin_warn", "", 0.05, 1.0, 0.30, true,
     "Below this singularity margin a virtual wall resists further approach"},
    {ParamId::kMarginStop, "margin_stop", "", 0.02, 1.0, 0.20, true,
     "Singularity margin (leg I1, I2, I3, II and platform) that is never crossed"},
    {ParamId::kContactTorque, "contact_torque", "N m", 0.01, 1.0, 0.25, false,
     "Estimated external joint torque reported as a contact"},
    {ParamId::kCollisionTorque, "collision_torque", "N m", 0.02, 2.0, 0.6, true,
     "Estimated external joint torque that stops the robot (jog, playback)"},
    {ParamId::kTrackingErrorMax, "tracking_error_max", "rad", 0.005, 1.0, 0.15, true,
     "Joint tracking error that stops the robot (hold, jog, playback)"},
    {ParamId::kGripperSpeed, "gripper_speed", "m/s", 0.001, 0.2, 0.04, false,
     "Speed limit of commanded gripper motions"},
    {ParamId::kJogSpeedLinear, "jog_speed_linear", "m/s", 0.001, 0.25, 0.05, true,
     "Largest jog speed of the platform"},
    {ParamId::kJogSpeedAngular, "jog_speed_angular", "rad/s", 0.01, 1.5, 0.3, true,
     "Largest jog angular speed of the platform"},
    {ParamId::kPlaybackSpeedLinear, "playback_speed_linear", "m/s", 0.005, 0.5, 0.1, true,
     "Playback speed of the platform at speed scale 100 % (a waypoint's speed may only lower it)"},
    {ParamId::kPlaybackSpeedAngular, "playback_speed_angular", "rad/s", 0.05, 3.0, 0.6, true,
     "Playback angular speed of the platform at speed scale 100 %"},
    {ParamId::kPlaybackAccelLinear, "playback_accel_linear", "m/s^2", 0.05, 5.0, 0.5, true,
     "Acceleration limit of the platform in playback and jog"},
    {ParamId::kPlaybackAccelAngular, "playback_accel_angular", "rad/s^2", 0.1, 30.0, 3.0, true,
     "Angular acceleration limit of the platform in playback and jog"},
    {ParamId::kMoveToStartScale, "move_to_start_scale", "", 0.05, 1.0, 0.25, false,
     "Share of the playback speed limits used by move-to-start (hold-to-run)"},
}};

constexpr bool table_in_id_order() {
  for (std::size_t i = 0; i < kTable.size(); ++i) {
    if (static_cast<std::size_t>(kTable[i].id) != i) return false;
  }
  return true;
}
static_assert(table_in_id_order(), "kTable must list the parameters in ParamId order");

}  // namespace

const std::array<ParamInfo, kParamCount>& param_table() noexcept {
  return kTable;
}

const ParamInfo& param_info(ParamId id) noexcept {
  return kTable[static_cast<std::size_t>(id)];
}

std::optional<ParamId> param_from_name(std::string_view name) noexcept {
  for (const auto& p : kTable) {
    if (p.name == name) return p.id;
  }
  return std::nullopt;
}

ParamSet default_params() noexcept {
  ParamSet set;
  for (const auto& p : kTable)
    set[p.id] = p.default_value;
  return set;
}

ParamCheck check_param(const ParamSet& current, ParamId id, double value) noexcept {
  if (!std::isfinite(value)) return ParamCheck::kNotFinite;
  const ParamInfo& info = param_info(id);
  if (value < info.min || value > info.max) return ParamCheck::kOutOfRange;
  if (id == ParamId::kBeta3Mode && value != std::floor(value)) return ParamCheck::kNotAnInteger;
  if (id == ParamId::kMarginStop && value >= current[ParamId::kMarginWarn]) {
    return ParamCheck::kInconsistent;
  }
  if (id == ParamId::kMarginWarn && value <= current[ParamId::kMarginStop]) {
    return ParamCheck::kInconsistent;
  }
  if (id == ParamId::kContactTorque && value >= current[ParamId::kCollisionTorque]) {
    return ParamCheck::kInconsistent;
  }
  if (id == ParamId::kCollisionTorque && value <= current[ParamId::kContactTorque]) {
    return ParamCheck::kInconsistent;
  }
  return ParamCheck::kOk;
}

std::string_view to_string(ParamCheck check) noexcept {
  switch (check) {
    case ParamCheck::kOk:
      return "ok";
    case ParamCheck::kNotFinite:
      return "value is not a finite number";
    case ParamCheck::kOutOfRange:
      return "value is outside the allowed range";
    case ParamCheck::kNotAnInteger:
      return "value must be 0 or 1";
    case ParamCheck::kInconsistent:
      return "value conflicts with its partner (margin_stop < margin_warn, contact_torque < "
             "collision_torque)";
  }
  return "unknown";
}

}  // namespace krhr::controller
