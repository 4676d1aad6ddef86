#include "control/kinematics/kin_status.hpp"

namespace krhr::kin {

std::string_view to_string(KinStatus status) noexcept {
  switch (status) {
    case KinStatus::kOk:
      return "ok";
    case KinStatus::kNotFinite:
      return "an input or intermediate value is not finite (NaN or infinity)";
    case KinStatus::kNotOrthonormal:
      return "Q is not a rotation matrix (|Q^T Q - I| > 1e-9 or det Q < 0)";
    case KinStatus::kUnreachable:
      return "a leg cannot reach its S centre (acos argument outside [-1, 1])";
    case KinStatus::kOnFirstAxis:
      return "an S centre lies on the first joint axis of its leg (type I singularity)";
    case KinStatus::kCoincidentJoints:
      return "the elbow and the crank end of a five-bar coincide";
    case KinStatus::kCouplerOpen:
      return "the coupler of a five-bar cannot close for these joint angles";
    case KinStatus::kCollinearSCentres:
      return "the three S centres are collinear, so the platform normal is undefined";
    case KinStatus::kNotConverged:
      return "the platform forward kinematics did not converge within 30 Newton updates";
    case KinStatus::kReflectedFrame:
      return "the platform forward kinematics converged to a reflected frame (det Q < 0)";
    case KinStatus::kLegSingular:
      return "a leg Jacobian is singular, so its velocity map is undefined";
    case KinStatus::kPlatformSingular:
      return "the platform Jacobian J is singular (type II), so J^-1 K is undefined";
  }
  return "unknown kinematics status";
}

}  // namespace krhr::kin
