#pragma once

#include <cstdint>
#include <string_view>

namespace krhr::kin {

// Result of every per-cycle kinematics function. kOk is the only success value; the others name
// the first reason the computation could not produce a trustworthy result.
enum class KinStatus : std::uint8_t {
  kOk = 0,
  kNotFinite,          // an input (or an intermediate result) is NaN or infinite
  kNotOrthonormal,     // Q is not a rotation: |Q^T Q - I| > 1e-9 or det Q < 0
  kUnreachable,        // an acos argument of the leg IK is outside [-1, 1]
  kOnFirstAxis,        // the S centre lies on axis 1 (eta = 0, type I singularity)
  kCoincidentJoints,   // leg FK: elbow E and crank end F coincide
  kCouplerOpen,        // leg FK: the coupler cannot close (h^2 < 0)
  kCollinearSCentres,  // platform FK: the three S centres are (nearly) collinear
  kNotConverged,       // platform FK: Newton did not meet 1e-12 m within 30 updates
  kReflectedFrame,     // platform FK: det Q < 0
  kLegSingular,        // a leg matrix (J_i or W_i) is singular: the velocity map is undefined
  kPlatformSingular,   // the platform Jacobian J is singular: J^-1 K is undefined
};

// A human sentence describing the status, e.g. for an error reply or an event log.
[[nodiscard]] std::string_view to_string(KinStatus status) noexcept;

}  // namespace krhr::kin
