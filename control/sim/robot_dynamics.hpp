#pragma once

#include <Eigen/Cholesky>
#include <cstdint>
#include <string_view>

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kin_status.hpp"
#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/types.hpp"
#include "control/sim/robot_dynamics_params.hpp"
#include "control/sim/robot_dynamics_terms.hpp"
#include "control/sim/virtual_hand.hpp"

namespace krhr::sim {

// Result of reset() and step(). On anything but kOk the state is left as it was before the call.
enum class DynamicsStatus : std::uint8_t {
  kOk = 0,
  kNotReset,          // step() before a successful reset()
  kInvalidInput,      // dt_s <= 0, or a non-finite time step, torque, wrench or joint value
  kKinematicsFailed,  // FK or the velocity map failed (see last_kin_status())
  kDiscontinuous,     // the pose left its first-order prediction: FK jumped to another
                      // solution, or the motion reached a singularity
  kMassMatrixNotPositive,
  kNotFinite,  // the acceleration came out non-finite
};

[[nodiscard]] std::string_view to_string(DynamicsStatus status) noexcept;

// Rigid-body dynamics of the robot in the nine joint angles (the generalised coordinates),
// integrated with semi-implicit Euler over `params.substeps` fixed sub-steps per step().
// Real-time safe after construction: reset() and step() allocate nothing and never throw.
class RobotDynamics {
 public:
  RobotDynamics(const kin::Geometry& geometry, const RobotDynamicsParams& params);

  // Sets the joint angles and rates; FK from a cold start.
  [[nodiscard]] DynamicsStatus reset(const kin::Theta& theta,
                                     const kin::Theta& theta_dot = kin::Theta::Zero()) noexcept;

  // Advances by dt_s under the motor torques and the hand's wrench on the platform.
  [[nodiscard]] DynamicsStatus step(double dt_s, const kin::Theta& torques_Nm,
                                    const HandWrench& hand) noexcept;

  [[nodiscard]] const kin::Theta& theta() const noexcept { return now_.theta; }
  [[nodiscard]] const kin::Theta& theta_dot() const noexcept { return now_.theta_dot; }
  [[nodiscard]] const kin::Theta& theta_ddot() const noexcept { return now_.theta_ddot; }
  [[nodiscard]] const kin::KinematicsState& kinematics() const noexcept { return now_.kin; }
  [[nodiscard]] const kin::Pose& pose() const noexcept { return now_.kin.pose; }
  [[nodiscard]] const kin::Twist& twist() const noexcept { return now_.twist; }
  [[nodiscard]] const kin::Beta& beta_dot() const noexcept { return now_.beta_dot; }
  [[nodiscard]] const kin::Matrix9d& mass_matrix() const noexcept { return now_.M; }
  [[nodiscard]] const Matrix89d& body_velocity_jacobian() const noexcept { return now_.G; }
  [[nodiscard]] double time_s() const noexcept { return now_.time_s; }
  [[nodiscard]] kin::KinStatus last_kin_status() const noexcept { return last_kin_status_; }

  // 0.5 th_dot^T M th_dot.
  [[nodiscard]] double kinetic_energy() const noexcept;
  // m g z of the rigid body's centre of mass (legs are counterbalanced).
  [[nodiscard]] double potential_energy() const noexcept;

  [[nodiscard]] const kin::Geometry& geometry() const noexcept { return geometry_; }
  [[nodiscard]] const RobotDynamicsParams& params() const noexcept { return params_; }

 private:
  // Everything that changes with the motion; copied whole to undo a refused step.
  struct State {
    kin::Theta theta = kin::Theta::Zero();
    kin::Theta theta_dot = kin::Theta::Zero();
    kin::Theta theta_ddot = kin::Theta::Zero();
    kin::KinematicsState kin;
    kin::Twist twist = kin::Twist::Zero();
    kin::Beta beta_dot = kin::Beta::Zero();
    Matrix89d G = Matrix89d::Zero();
    Matrix8d M_b = Matrix8d::Zero();
    kin::Matrix9d M = kin::Matrix9d::Identity();
    Eigen::LLT<kin::Matrix9d> M_llt;
    double time_s = 0;
  };

  [[nodiscard]] DynamicsStatus substep(double h_s, const kin::Theta& torques_Nm,
                                       const kin::Wrench& w_ext) noexcept;
  [[nodiscard]] DynamicsStatus acceleration(const kin::Theta& torques_Nm, const kin::Wrench& w_ext,
                                            kin::Theta& qdd) noexcept;
  // update_from_joints at now_.theta (margins, validity, FK tracking or cold start).
  [[nodiscard]] DynamicsStatus full_kinematics() noexcept;
  [[nodiscard]] DynamicsStatus refresh_terms() noexcept;
  // G_dot th_dot by a central difference of G(th) th_dot along th_dot.
  [[nodiscard]] DynamicsStatus velocity_product(Vector8d& Gdot_qd) noexcept;

  kin::Geometry geometry_;
  RobotDynamicsParams params_;
  State now_;
  State saved_;
  kin::KinematicsState kin_probe_;  // scratch for the finite difference
  kin::KinStatus last_kin_status_ = kin::KinStatus::kOk;
  bool ready_ = false;
};

}  // namespace krhr::sim
