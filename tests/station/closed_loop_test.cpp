// Closed-loop behaviour of the pHRI controller on the simulated robot: every frame goes over
// the simulated CAN buses to simulated CiA 402 drives driving the rigid-body dynamics; the
// clock is stepped, so each test is deterministic and faster than real time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "control/kinematics/angles.hpp"
#include "tests/station/station_fixture.hpp"

namespace {

using krhr::controller::Command;
using krhr::controller::CommandKind;
using krhr::controller::Mode;
using krhr::controller::ParamId;
using krhr::kin::Vector3d;
using krhr::sim::HandInput;
using krhr::test::apply;
using krhr::test::set_mode;

class ClosedLoop : public krhr::test::SimStationTest {
 protected:
  ClosedLoop() { EXPECT_EQ(state().mode, Mode::kHold); }
  Vector3d p() { return sim().dynamics().pose().p; }
  void guide() {
    ASSERT_EQ(apply(station_, set_mode(Mode::kGuide)).status, krhr::controller::CommandStatus::kOk);
  }

  // Mean interaction force while a stiff spring drags the platform at 5 cm/s along x for 1 s.
  double drag_force_N() {
    HandInput h;
    h.kind = HandInput::Kind::kSpring;
    h.k_lin_N_m = 200;  // stiff against the guide impedance, softer than the hold stiffness
    h.d_lin_Ns_m = 5;
    h.k_rot_Nm_rad = 20;
    h.d_rot_Nms_rad = 0.2;
    const krhr::kin::Pose start = sim().dynamics().pose();
    double sum = 0;
    const int n = 1000;
    for (int i = 0; i < n; ++i) {
      h.spring_target = start;
      h.spring_target.p.x() += 0.05 * (i + 1) * 1e-3;
      sim().set_hand(h);
      station_.run_cycles(1);
      sum += sim().last_hand_wrench().force_N.norm();
    }
    release();
    return sum / n;
  }
};

TEST_F(ClosedLoop, GuidingFeelsLightAndHoldingIsAtLeastTenTimesStiffer) {
  guide();
  const double guide_N = drag_force_N();
  station_.run_for(0.5);
  ASSERT_EQ(apply(station_, set_mode(Mode::kHold)).status, krhr::controller::CommandStatus::kOk);
  station_.run_for(0.5);
  const double hold_N = drag_force_N();
  std::printf("mean interaction force at 5 cm/s: guide %.3f N, hold %.3f N (ratio %.1f)\n", guide_N,
              hold_N, hold_N / guide_N);
  EXPECT_LT(guide_N, 2.0);
  EXPECT_GT(hold_N, 10.0 * guide_N);
  EXPECT_NE(state().mode, Mode::kFault) << "fault " << state().fault_code;
}

TEST_F(ClosedLoop, StaysWhereReleasedAfterAPush) {
  guide();
  const Vector3d p0 = p();
  push(Vector3d(-5.0, 0, 0));
  station_.run_for(0.5);
  release();
  const double moved = (p() - p0).norm();
  std::printf("5 N for 0.5 s moved the platform %.1f mm\n", moved * 1e3);
  EXPECT_GT(moved, 0.01);
  station_.run_for(1.0);  // comes to rest
  const Vector3d rest = p();
  const krhr::kin::Matrix3d Q_rest = sim().dynamics().pose().Q;
  double worst_m = 0, worst_rad = 0;
  for (int i = 0; i < 2000; ++i) {
    station_.run_cycles(1);
    worst_m = std::max(worst_m, (p() - rest).norm());
    const Eigen::AngleAxisd d(Q_rest.transpose() * sim().dynamics().pose().Q);
    worst_rad = std::max(worst_rad, std::abs(d.angle()));
  }
  std::printf("after release: drift %.3f mm, %.5f rad over 2 s\n", worst_m * 1e3, worst_rad);
  EXPECT_LT(worst_m, 1e-3);
  EXPECT_LT(worst_rad, 0.01);
  EXPECT_EQ(state().mode, Mode::kGuide);
}

TEST_F(ClosedLoop, StaysWhereReleasedAfterATwistAboutZ) {
  guide();
  const krhr::kin::Matrix3d Q0 = sim().dynamics().pose().Q;
  push(Vector3d::Zero(), Vector3d(0, 0, 0.2));
  station_.run_for(0.5);
  release();
  const double turned = Eigen::AngleAxisd(Q0.transpose() * sim().dynamics().pose().Q).angle();
  std::printf("0.2 N m for 0.5 s turned the platform %.3f rad\n", turned);
  EXPECT_GT(turned, 0.05);
  station_.run_for(1.0);
  const Vector3d rest = p();
  const krhr::kin::Matrix3d Q_rest = sim().dynamics().pose().Q;
  double worst_m = 0, worst_rad = 0;
  for (int i = 0; i < 2000; ++i) {
    station_.run_cycles(1);
    worst_m = std::max(worst_m, (p() - rest).norm());
    worst_rad = std::max(worst_rad,
                         Eigen::AngleAxisd(Q_rest.transpose() * sim().dynamics().pose().Q).angle());
  }
  std::printf("after release: drift %.3f mm, %.5f rad over 2 s\n", worst_m * 1e3, worst_rad);
  EXPECT_LT(worst_m, 1e-3);
  EXPECT_LT(worst_rad, 0.01);
}

TEST_F(ClosedLoop, GuidedWithoutAHandThePlatformDriftsLessThanAMillimetreInFiveSeconds) {
  guide();
  const Vector3d p0 = p();
  double worst = 0;
  for (int i = 0; i < 5000; ++i) {
    station_.run_cycles(1);
    worst = std::max(worst, (p() - p0).norm());
  }
  std::printf("guide, no hand: drift %.4f mm in 5 s\n", worst * 1e3);
  EXPECT_LT(worst, 1e-3);
}

TEST_F(ClosedLoop, Beta3StaysAtItsTargetWhileGuiding) {
  guide();
  double worst = 0;
  HandInput h;
  h.kind = HandInput::Kind::kWrench;
  for (int i = 0; i < 3000; ++i) {
    const double t = i * 1e-3;
    h.wrench.force_N = Vector3d(2.0 * std::sin(2.0 * t), 2.0 * std::cos(1.3 * t), 0.0);
    h.wrench.torque_Nm = Vector3d(0.0, 0.0, 0.1 * std::sin(1.7 * t));
    sim().set_hand(h);
    station_.run_cycles(1);
    const auto s = state();
    worst = std::max(worst, std::abs(krhr::kin::wrap_angle(s.beta[2] - s.beta3_target)));
  }
  std::printf("beta_3 within %.4f rad of its target while guiding\n", worst);
  EXPECT_LT(worst, 0.05);
}

}  // namespace
