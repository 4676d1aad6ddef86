#pragma once

#include <cstdint>
#include <string_view>

namespace krhr::controller {

// Why the controller went to `fault`. Codes are stable (logged, shown in the UI and README).
enum class FaultCode : std::uint16_t {
  kNone = 0,
  kEstop = 1,               // operator pressed stop
  kNonFiniteFeedback = 10,  // NaN/Inf in the measured joints
  kKinematicsFailed = 11,   // forward kinematics failed on the measured joints
  kMarginStop = 12,         // a singularity margin reached the stop level
  kJointLimit = 13,         // a joint passed its limit by more than the soft-wall band
  kVelocityLimit = 14,
  kWorkspace = 15,  // the platform left the workspace box beyond the soft wall
  kTrackingError = 20,
  kCollision = 21,         // estimated external torque above the collision level
  kDriveFault = 30,        // a drive reported fault
  kDriveSilent = 31,       // a drive's feedback missing for more cycles than allowed
  kBusFault = 32,          // bus-off or similar
  kOverrunBudget = 40,     // too many missed control periods
  kNonFiniteCommand = 41,  // a computed torque was not finite
  kPlaybackFailed = 50,    // playback could not continue
};

constexpr std::string_view to_string(FaultCode code) noexcept {
  switch (code) {
    case FaultCode::kNone:
      return "no fault";
    case FaultCode::kEstop:
      return "stop requested (STOP)";
    case FaultCode::kNonFiniteFeedback:
      return "measured joint angle or velocity is not finite";
    case FaultCode::kKinematicsFailed:
      return "forward kinematics failed on the measured joints";
    case FaultCode::kMarginStop:
      return "a singularity margin reached the stop level";
    case FaultCode::kJointLimit:
      return "a joint passed its limit";
    case FaultCode::kVelocityLimit:
      return "a joint exceeded the velocity limit";
    case FaultCode::kWorkspace:
      return "the platform left the workspace box";
    case FaultCode::kTrackingError:
      return "joint tracking error above tracking_error_max";
    case FaultCode::kCollision:
      return "collision: external torque above collision_torque";
    case FaultCode::kDriveFault:
      return "a drive reported a fault";
    case FaultCode::kDriveSilent:
      return "a drive stopped answering";
    case FaultCode::kBusFault:
      return "CAN bus fault";
    case FaultCode::kOverrunBudget:
      return "too many missed control periods";
    case FaultCode::kNonFiniteCommand:
      return "computed torque is not finite";
    case FaultCode::kPlaybackFailed:
      return "playback could not continue";
  }
  return "unknown fault";
}

}  // namespace krhr::controller
