#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/statics.hpp"
#include "control/sim/robot_dynamics.hpp"
#include "control/sim/virtual_hand.hpp"
#include "tests/support/alloc_counter.hpp"

namespace krhr::sim {
namespace {

using kin::Matrix3d;
using kin::Theta;
using kin::Vector3d;

constexpr double kDt_s = 1e-3;  // the control period: 1 kHz

// CPU time of this thread (the machine may be shared: wall time would measure the neighbours).
double thread_cpu_time_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Home {
  kin::Geometry g = kin::default_geometry();
  kin::KinematicsState state;
  Home() {
    const kin::Pose pose{g.home_p, Matrix3d::Identity()};
    const kin::Beta beta(g.beta_nom[0], g.beta_nom[1], g.beta_nom[2]);
    EXPECT_EQ(kin::solve_ik(g, pose, beta, state), kin::KinStatus::kOk);
  }
};

RobotDynamicsParams frictionless(RobotDynamicsParams p = {}) {
  p.viscous_Nms = 0.0;
  p.coulomb_Nm = 0.0;
  return p;
}

// Rotation vector of R (|phi| <= pi).
Vector3d rotation_vector(const Matrix3d& R) {
  const Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  return aa.angle() * aa.axis();
}

// FK at theta seeded by a nearby solution.
kin::KinematicsState fk_near(const kin::Geometry& g, const kin::KinematicsState& near,
                             const Theta& theta) {
  kin::KinematicsState s = near;
  s.tracking = true;
  EXPECT_EQ(kin::update_from_joints(g, theta, s), kin::KinStatus::kOk);
  return s;
}

// Joint rates that move the platform with twist t and the redundant angles with beta_dot.
Theta joint_rates_for(const kin::Geometry& g, const kin::KinematicsState& s, const kin::Twist& t,
                      const kin::Beta& beta_dot) {
  Theta qd;
  EXPECT_EQ(kin::inverse_velocity(g, s, t, beta_dot, qd), kin::KinStatus::kOk);
  return qd;
}

kin::Twist twist(double vx, double vy, double vz, double wx, double wy, double wz) {
  kin::Twist t;
  t << vx, vy, vz, wx, wy, wz;
  return t;
}

TEST(Statics, JointTorquesEqualTheVirtualWorkOfAJointStep) {
  const Home home;
  kin::KinematicsState at = fk_near(home.g, home.state, home.state.theta);
  // Also away from the symmetric home pose.
  const Theta theta_2 = at.theta + 0.02 * Theta::LinSpaced(9, -1.0, 1.0);
  for (const Theta& theta : {at.theta, theta_2}) {
    const kin::KinematicsState s = fk_near(home.g, at, theta);
    kin::Wrench w;
    w << 3.0, -2.0, 5.0, 0.4, -0.3, 0.2;
    const Theta tau = kin::joint_torques_for_wrench(s, w);
    constexpr double h = 1e-6;
    for (int k = 0; k < 9; ++k) {
      const kin::KinematicsState plus = fk_near(home.g, s, theta + h * Theta::Unit(k));
      const kin::KinematicsState minus = fk_near(home.g, s, theta - h * Theta::Unit(k));
      kin::Twist dX;
      dX << (plus.pose.p - minus.pose.p) / (2 * h),
          rotation_vector(plus.pose.Q * minus.pose.Q.transpose()) / (2 * h);
      EXPECT_NEAR(tau[k], w.dot(dX), 1e-7 * w.norm()) << "joint " << k;
    }
  }
}

TEST(Statics, GravityWrenchPullsDownThroughTheRotatedCentreOfMass) {
  kin::Pose pose;
  pose.p = Vector3d(0.3, -0.2, 0.5);  // the moment is about p, so p itself does not matter
  pose.Q = Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ()).toRotationMatrix();
  const kin::Payload payload{2.0, Vector3d(0.1, 0.0, 0.0), 9.81};
  const kin::Wrench w = kin::gravity_wrench(pose, payload);
  // c = Q (0.1, 0, 0) = (0, 0.1, 0); F = (0, 0, -19.62); c x F = (0.1 * -19.62, 0, 0).
  EXPECT_NEAR(w[0], 0.0, 1e-15);
  EXPECT_NEAR(w[1], 0.0, 1e-15);
  EXPECT_NEAR(w[2], -19.62, 1e-12);
  EXPECT_NEAR(w[3], -1.962, 1e-12);
  EXPECT_NEAR(w[4], 0.0, 1e-15);
  EXPECT_NEAR(w[5], 0.0, 1e-15);
}

TEST(RobotDynamics, MassMatrixIsSymmetricPositiveDefiniteAndGivesTheBodyKineticEnergy) {
  const Home home;
  const RobotDynamicsParams p;
  RobotDynamics dyn(home.g, p);
  const Theta qd = joint_rates_for(home.g, home.state, twist(0.03, -0.02, 0.04, 0.3, -0.5, 0.4),
                                   kin::Beta(0.7, -0.4, 0.2));
  ASSERT_EQ(dyn.reset(home.state.theta, qd), DynamicsStatus::kOk);

  const kin::Matrix9d& M = dyn.mass_matrix();
  EXPECT_LE((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-15 * M.cwiseAbs().maxCoeff());
  const Eigen::SelfAdjointEigenSolver<kin::Matrix9d> eig(M);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  // No direction is lighter than the lightest joint alone.
  EXPECT_GE(eig.eigenvalues().minCoeff(), p.rotor_inertia_kgm2 + p.link_inertia_kgm2[2] - 1e-12);

  // Directly: rigid body from its COM velocity, jaws sliding, rotors and links spinning.
  kin::Twist t;
  kin::Beta beta_dot;
  kin::forward_velocity(home.g, dyn.kinematics(), qd, t, beta_dot);
  const Matrix3d& Q = dyn.pose().Q;
  const Vector3d omega = t.tail<3>();
  const Vector3d v_com = t.head<3>() + omega.cross(Q * p.platform_com_m);
  const Matrix3d I_c = Q * p.platform_inertia_kgm2.asDiagonal() * Q.transpose();
  double T = 0.5 * p.rigid_mass_kg() * v_com.squaredNorm() + 0.5 * omega.dot(I_c * omega);
  const double rho = home.g.grip_rho;
  T += 0.5 * p.jaw_mass_kg * rho * rho * (beta_dot[0] * beta_dot[0] + beta_dot[1] * beta_dot[1]);
  for (int k = 0; k < 9; ++k)
    T += 0.5 * p.joint_inertia_kgm2(k) * qd[k] * qd[k];
  EXPECT_NEAR(dyn.kinetic_energy(), T, 1e-12 * T);
  EXPECT_NEAR(0.5 * qd.dot(M * qd), T, 1e-12 * T);
}

TEST(RobotDynamics, PlatformFallsLikeABodyOfTheReflectedInertiaWithoutTorque) {
  const Home home;
  RobotDynamics dyn(home.g, RobotDynamicsParams{});
  ASSERT_EQ(dyn.reset(home.state.theta), DynamicsStatus::kOk);
  const Vector3d p0 = dyn.pose().p;

  // At rest the platform acceleration is G_t M^-1 G^T w_grav (operational-space inverse inertia).
  const Matrix89d& G = dyn.body_velocity_jacobian();
  Vector8d w = Vector8d::Zero();
  w.head<6>() = kin::gravity_wrench(dyn.pose(), dyn.params().rigid_payload());
  const Vector8d a0 = G * dyn.mass_matrix().ldlt().solve(G.transpose() * w);
  ASSERT_LT(a0[2], 0.0);

  const Theta zero = Theta::Zero();
  constexpr int kShortSteps = 10;
  for (int i = 0; i < kShortSteps; ++i)
    ASSERT_EQ(dyn.step(kDt_s, zero, {}), DynamicsStatus::kOk);
  const double t_short = kShortSteps * kDt_s;
  const double dz_short = dyn.pose().p.z() - p0.z();
  EXPECT_NEAR(dz_short, 0.5 * a0[2] * t_short * t_short,
              0.05 * std::abs(0.5 * a0[2] * t_short * t_short));

  double z_previous = dyn.pose().p.z();
  for (int i = kShortSteps; i < 200; ++i) {
    ASSERT_EQ(dyn.step(kDt_s, zero, {}), DynamicsStatus::kOk) << "step " << i;
    EXPECT_LT(dyn.pose().p.z(), z_previous);
    z_previous = dyn.pose().p.z();
  }
  const double drop_m = p0.z() - dyn.pose().p.z();
  std::printf("fall: a_z(0) = %.3f m/s^2, drop in 0.2 s = %.2f mm (free fall %.2f mm)\n", a0[2],
              1e3 * drop_m, 1e3 * 0.5 * 9.81 * 0.04);
  EXPECT_GT(drop_m, 1e-3);
}

// Holds with the statics' compensating torques, computed every cycle as the controller does:
// from its own FK of the measured joints (not the simulation's kinematics state).
struct Hold {
  double drift_m = 0;      // largest |p - p0| over the second
  double final_speed = 0;  // |p_dot| at the end, m/s
};

Hold hold(const kin::Geometry& g, const Theta& theta, const Theta& theta_dot,
          const RobotDynamicsParams& params) {
  RobotDynamics dyn(g, params);
  EXPECT_EQ(dyn.reset(theta, theta_dot), DynamicsStatus::kOk);
  const Vector3d p0 = dyn.pose().p;
  kin::KinematicsState controller;
  double drift_m = 0.0;
  for (int i = 0; i < 1000; ++i) {
    EXPECT_EQ(kin::update_from_joints(g, dyn.theta(), controller), kin::KinStatus::kOk);
    const Theta tau = kin::gravity_compensation_torques(controller, params.rigid_payload());
    EXPECT_EQ(dyn.step(kDt_s, tau, {}), DynamicsStatus::kOk);
    drift_m = std::max(drift_m, (dyn.pose().p - p0).norm());
  }
  return {drift_m, dyn.twist().head<3>().norm()};
}

TEST(RobotDynamics, GravityCompensationHoldsThePlatformWithAndWithoutFriction) {
  const Home home;
  // Also off-centre, tilted and with the gripper half closed.
  kin::KinematicsState tilted;
  const kin::Pose pose{home.g.home_p + Vector3d(0.03, -0.02, 0.02),
                       Eigen::AngleAxisd(0.3, Vector3d(1, 2, 0).normalized()).toRotationMatrix()};
  ASSERT_EQ(kin::solve_ik_gripper(home.g, pose, 0.02, 0.003, home.g.beta_nom[2] + 0.1, tilted),
            kin::KinStatus::kOk);
  ASSERT_TRUE(tilted.valid);
  const Theta rest = Theta::Zero();
  // A small disturbance (joint rates up to 1e-3 rad/s, platform ~0.2 mm/s) so that the
  // configuration really changes: friction brings it to rest and gravity does not sag it.
  const Theta nudge = 1e-3 * Theta::LinSpaced(9, -1.0, 1.0);
  for (const Theta& theta : {home.state.theta, tilted.theta}) {
    const Hold with_friction = hold(home.g, theta, rest, RobotDynamicsParams{});
    const Hold without_friction = hold(home.g, theta, rest, frictionless());
    const Hold nudged = hold(home.g, theta, nudge, RobotDynamicsParams{});
    std::printf(
        "hold drift over 1 s: %.3g m (friction), %.3g m (frictionless), %.3g m "
        "(nudged, final speed %.2g m/s)\n",
        with_friction.drift_m, without_friction.drift_m, nudged.drift_m, nudged.final_speed);
    EXPECT_LT(with_friction.drift_m, 1e-4);
    EXPECT_LT(without_friction.drift_m, 1e-4);
    EXPECT_LT(nudged.drift_m, 1e-4);
    EXPECT_LT(nudged.final_speed, 1e-6);
  }
}

TEST(RobotDynamics, ConstantPushAcceleratesThePlatformAlongThePush) {
  const Home home;
  const RobotDynamicsParams params;
  RobotDynamics dyn(home.g, params);
  ASSERT_EQ(dyn.reset(home.state.theta), DynamicsStatus::kOk);
  const Vector3d p0 = dyn.pose().p;
  HandWrench push;
  // Nothing holds the redundant angles here (gravity compensation only), so the push is kept
  // small enough that they stay far from a type II singularity for the 0.1 s.
  push.force_N = Vector3d(2.0, 0.0, 0.0);
  double vx_previous = 0.0;
  for (int i = 0; i < 100; ++i) {
    const Theta tau = kin::gravity_compensation_torques(dyn.kinematics(), params.rigid_payload());
    ASSERT_EQ(dyn.step(kDt_s, tau, push), DynamicsStatus::kOk) << "step " << i;
    EXPECT_GT(dyn.twist()[0], vx_previous) << "step " << i;
    vx_previous = dyn.twist()[0];
  }
  const Vector3d d = dyn.pose().p - p0;
  std::printf("push 2 N for 0.1 s: dx = %.2f mm, dy = %.3f mm, dz = %.3f mm\n", 1e3 * d.x(),
              1e3 * d.y(), 1e3 * d.z());
  EXPECT_GT(d.x(), 1e-3);
  EXPECT_LT(std::abs(d.y()), 0.2 * d.x());
  EXPECT_LT(std::abs(d.z()), 0.2 * d.x());
}

TEST(RobotDynamics, KineticEnergyIsConservedWithoutFrictionAndGravity) {
  const Home home;
  RobotDynamicsParams params = frictionless();
  params.gravity_m_s2 = 0.0;
  RobotDynamics dyn(home.g, params);
  const Theta qd = joint_rates_for(home.g, home.state, twist(0.03, -0.02, 0.02, 0.4, -0.3, 0.5),
                                   kin::Beta(0.5, -0.3, 0.2));
  ASSERT_EQ(dyn.reset(home.state.theta, qd), DynamicsStatus::kOk);
  const double T0 = dyn.kinetic_energy();
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(dyn.step(kDt_s, Theta::Zero(), {}), DynamicsStatus::kOk) << "step " << i;
    worst = std::max(worst, std::abs(dyn.kinetic_energy() - T0) / T0);
  }
  std::printf("energy: T0 = %.4g J, worst relative error over 1 s = %.3g, platform moved %.1f mm\n",
              T0, worst, 1e3 * (dyn.pose().p - home.g.home_p).norm());
  EXPECT_LT(worst, 0.01);
}

TEST(RobotDynamics, TotalEnergyIsConservedUnderGravityWithoutFriction) {
  const Home home;
  RobotDynamics dyn(home.g, frictionless());
  ASSERT_EQ(dyn.reset(home.state.theta), DynamicsStatus::kOk);
  const double E0 = dyn.kinetic_energy() + dyn.potential_energy();
  double worst_J = 0.0;
  double max_T = 0.0;
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(dyn.step(kDt_s, Theta::Zero(), {}), DynamicsStatus::kOk);
    worst_J = std::max(worst_J, std::abs(dyn.kinetic_energy() + dyn.potential_energy() - E0));
    max_T = std::max(max_T, dyn.kinetic_energy());
  }
  EXPECT_GT(max_T, 0.0);
  EXPECT_LT(worst_J, 0.01 * max_T);
}

TEST(RobotDynamics, SpringHandDragsThePlatformToTheTarget) {
  const Home home;
  const RobotDynamicsParams params;
  RobotDynamics dyn(home.g, params);
  ASSERT_EQ(dyn.reset(home.state.theta), DynamicsStatus::kOk);
  kin::Pose target = dyn.pose();
  target.p += Vector3d(0.01, -0.01, 0.01);
  target.Q = Eigen::AngleAxisd(0.1, Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  for (int i = 0; i < 1500; ++i) {
    const Theta tau = kin::gravity_compensation_torques(dyn.kinematics(), params.rigid_payload());
    const HandWrench hand = spring_wrench(dyn.pose(), dyn.twist(), target, 200.0, 10.0, 2.0, 0.1);
    ASSERT_EQ(dyn.step(kDt_s, tau, hand), DynamicsStatus::kOk) << "step " << i;
  }
  EXPECT_LT((dyn.pose().p - target.p).norm(), 1e-3);
  EXPECT_LT(rotation_vector(target.Q * dyn.pose().Q.transpose()).norm(), 0.02);
}

TEST(RobotDynamics, RefusesBadInputAndKeepsItsState) {
  const Home home;
  RobotDynamics dyn(home.g, RobotDynamicsParams{});
  EXPECT_EQ(dyn.step(kDt_s, Theta::Zero(), {}), DynamicsStatus::kNotReset);
  Theta nan = home.state.theta;
  nan[4] = std::nan("");
  EXPECT_EQ(dyn.reset(nan), DynamicsStatus::kInvalidInput);
  // Leg 1 turned far away: the platform cannot be closed.
  Theta torn = home.state.theta;
  torn[0] += 1.0;
  EXPECT_EQ(dyn.reset(torn), DynamicsStatus::kKinematicsFailed);
  EXPECT_NE(dyn.last_kin_status(), kin::KinStatus::kOk);
  EXPECT_EQ(dyn.step(kDt_s, Theta::Zero(), {}), DynamicsStatus::kNotReset);

  ASSERT_EQ(dyn.reset(home.state.theta), DynamicsStatus::kOk);
  EXPECT_EQ(dyn.step(0.0, Theta::Zero(), {}), DynamicsStatus::kInvalidInput);
  EXPECT_EQ(dyn.step(kDt_s, nan, {}), DynamicsStatus::kInvalidInput);
  HandWrench bad;
  bad.torque_Nm[1] = INFINITY;
  EXPECT_EQ(dyn.step(kDt_s, Theta::Zero(), bad), DynamicsStatus::kInvalidInput);
  EXPECT_EQ(dyn.theta(), home.state.theta);
}

TEST(RobotDynamics, RefusesToStepThroughAFailureOfTheKinematics) {
  const Home home;
  RobotDynamics dyn(home.g, frictionless());
  ASSERT_EQ(dyn.reset(home.state.theta), DynamicsStatus::kOk);
  // Drive the first joint of leg 1 hard until the mechanism cannot follow.
  const Theta tau = 2.0 * Theta::Unit(0);
  DynamicsStatus status = DynamicsStatus::kOk;
  int steps = 0;
  Theta before;
  Theta before_dot;
  for (; steps < 5000 && status == DynamicsStatus::kOk; ++steps) {
    before = dyn.theta();
    before_dot = dyn.theta_dot();
    status = dyn.step(kDt_s, tau, {});
  }
  std::printf("refused after %d steps: %s (kinematics: %s)\n", steps,
              std::string(to_string(status)).c_str(),
              std::string(kin::to_string(dyn.last_kin_status())).c_str());
  ASSERT_NE(status, DynamicsStatus::kOk);
  EXPECT_EQ(dyn.theta(), before);
  EXPECT_EQ(dyn.theta_dot(), before_dot);
  EXPECT_TRUE(dyn.theta().allFinite());
  EXPECT_TRUE(dyn.pose().p.allFinite());
  EXPECT_TRUE(std::isfinite(dyn.kinetic_energy()));
}

TEST(RobotDynamics, StepAllocatesNothingAfterWarmUp) {
  const Home home;
  const RobotDynamicsParams params;
  RobotDynamics dyn(home.g, params);
  ASSERT_EQ(dyn.reset(home.state.theta), DynamicsStatus::kOk);
  kin::Pose target = dyn.pose();
  target.p += Vector3d(0.005, 0.0, -0.005);
  const auto cycle = [&] {
    const Theta tau = kin::gravity_compensation_torques(dyn.kinematics(), params.rigid_payload());
    const HandWrench hand = spring_wrench(dyn.pose(), dyn.twist(), target, 200.0, 10.0, 2.0, 0.1);
    return dyn.step(kDt_s, tau, hand);
  };
  for (int i = 0; i < 10; ++i)
    ASSERT_EQ(cycle(), DynamicsStatus::kOk);

  constexpr int kCycles = 500;
  int failures = 0;
  const test::AllocationCounter counter;
  const double start_s = thread_cpu_time_s();
  for (int i = 0; i < kCycles; ++i)
    failures += cycle() == DynamicsStatus::kOk ? 0 : 1;
  const double elapsed_s = thread_cpu_time_s() - start_s;
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(failures, 0);
  std::printf("step (%d sub-steps) + statics + hand: %.1f us CPU per call\n", params.substeps,
              1e6 * elapsed_s / kCycles);
}

}  // namespace
}  // namespace krhr::sim
