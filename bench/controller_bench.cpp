// BM_ControllerCycle: one full guide-mode cycle of the controller (FK tracking, IK of the
// candidate, reference update, Jacobians, margins, walls, gravity, redundancy), no I/O.
#include <benchmark/benchmark.h>

#include "control/controller/controller.hpp"
#include "control/kinematics/kinematics_state.hpp"

namespace {

using namespace krhr;

class NullSink final : public controller::EventSink {
 public:
  void emit(const rt::Event&) noexcept override {}
};

void BM_ControllerCycle(benchmark::State& state) {
  const kin::Geometry g = kin::default_geometry();
  kin::KinematicsState home;
  kin::Pose pose;
  pose.p = g.home_p;
  (void)kin::solve_ik_gripper(g, pose, g.grip_g0, 0.0, g.beta_nom[2], home);
  controller::Controller c(g, controller::ControllerConfig{});
  controller::RobotFeedback fb;
  fb.theta = home.theta;
  fb.enabled.fill(true);
  fb.fresh.fill(true);
  NullSink sink;
  controller::ControllerOutput out;
  controller::CommandResult r;
  controller::Command hold;
  hold.kind = controller::CommandKind::kSetMode;
  hold.mode = controller::Mode::kHold;
  c.command(hold, 0.0, r, sink);
  c.cycle(0.0, 1e-3, fb, out, sink);
  controller::Command guide = hold;
  guide.mode = controller::Mode::kGuide;
  c.command(guide, 0.001, r, sink);
  double t = 0.002;
  // A slow sway so that FK tracking and the reference update do real work every cycle.
  for (auto _ : state) {
    const double s = std::sin(t);
    for (int j = 0; j < 9; ++j) {
      fb.theta[j] = home.theta[j] + 0.01 * s;
      fb.theta_dot[j] = 0.01 * std::cos(t);
    }
    c.cycle(t, 1e-3, fb, out, sink);
    benchmark::DoNotOptimize(out.torque_Nm.data());
    t += 1e-3;
  }
  if (c.status().mode != controller::Mode::kGuide) state.SkipWithError("left guide mode");
}
BENCHMARK(BM_ControllerCycle);

}  // namespace
