#include "control/sim/virtual_hand.hpp"

#include <Eigen/Geometry>

namespace krhr::sim {

HandWrench spring_wrench(const kin::Pose& pose, const kin::Twist& twist, const kin::Pose& target,
                         double k_lin, double d_lin, double k_rot, double d_rot) noexcept {
  const kin::Matrix3d R_error = target.Q * pose.Q.transpose();
  // Through a normalised quaternion: robust to the ~1e-12 non-orthonormality of an FK result.
  const Eigen::AngleAxisd error(Eigen::Quaterniond(R_error).normalized());
  HandWrench w;
  w.force_N = k_lin * (target.p - pose.p) - d_lin * twist.head<3>();
  w.torque_Nm = k_rot * error.angle() * error.axis() - d_rot * twist.tail<3>();
  return w;
}

}  // namespace krhr::sim
