// Jog, teach-and-playback in closed loop on the simulated robot (stepped clock): accuracy at
// the waypoints, limits sampled every cycle, speed scale, pause/resume, heartbeat loss, refusal
// before motion, and a collision.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "control/controller/trajectory/path_planner.hpp"
#include "tests/station/station_fixture.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using krhr::controller::Command;
using krhr::controller::CommandKind;
using krhr::controller::CommandStatus;
using krhr::controller::FaultCode;
using krhr::controller::Mode;
using krhr::controller::ParamId;
using krhr::kin::Vector3d;
using krhr::test::apply;
using namespace krhr::trajectory;

constexpr double kDt = 1e-3;

Eigen::Quaterniond rotation_deg(double deg, const Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()));
}

// What one cycle looked like: the controller's reference and the measured platform.
struct CycleRecord {
  Vector3d p_ref, p;
  Eigen::Quaterniond q_ref, q;
  double gripper = 0;
  int waypoint = -1;
  Mode mode = Mode::kHold;
  RunState run = RunState::kIdle;
};

class Playback : public krhr::test::SimStationTest {
 protected:
  Playback() {
    EXPECT_EQ(state().mode, Mode::kHold);
    station_.run_for(0.5);  // settled in hold
    const auto s = state();
    Waypoint w0;
    w0.p_m = Vector3d(s.p[0], s.p[1], s.p[2]);
    w0.q = Eigen::Quaterniond(s.quat_wxyz[0], s.quat_wxyz[1], s.quat_wxyz[2], s.quat_wxyz[3])
               .normalized();
    w0.gripper_m = s.gripper_opening_m;
    Waypoint w1 = w0;
    w1.p_m += Vector3d(0.03, 0.0, 0.02);
    w1.q = w0.q * rotation_deg(30, Vector3d::UnitZ());
    w1.gripper_m = w0.gripper_m + 0.006;
    w1.dwell_s = 0.3;
    Waypoint w2 = w1;
    w2.p_m += Vector3d(-0.02, 0.03, -0.01);
    w2.q = w1.q * rotation_deg(30, Vector3d::UnitX());
    w2.gripper_m = w0.gripper_m - 0.004;
    program_ = {w0, w1, w2};
  }

  const krhr::controller::Controller& controller() { return station_.controller(); }
  PathLimits limits() {
    const auto& p = controller().params();
    PathLimits l;
    l.speed_m_s = p[ParamId::kPlaybackSpeedLinear];
    l.angular_speed_rad_s = p[ParamId::kPlaybackSpeedAngular];
    l.accel_m_s2 = p[ParamId::kPlaybackAccelLinear];
    l.angular_accel_rad_s2 = p[ParamId::kPlaybackAccelAngular];
    l.gripper_speed_m_s = p[ParamId::kGripperSpeed];
    l.joint_speed_rad_s = controller().config().playback_joint_speed_rad_s;
    l.joint_accel_rad_s2 = controller().config().playback_joint_accel_rad_s2;
    return l;
  }
  PlanResult plan(int from = 0, bool to_start = false) {
    PlanRequest r;
    r.waypoints = program_;
    r.from = from;
    if (to_start) {
      const auto s = state();
      Waypoint here;
      here.p_m = Vector3d(s.p[0], s.p[1], s.p[2]);
      here.q = Eigen::Quaterniond(s.quat_wxyz[0], s.quat_wxyz[1], s.quat_wxyz[2], s.quat_wxyz[3])
                   .normalized();
      here.gripper_m = s.gripper_opening_m;
      r.start = here;
      r.speed_factor = controller().params()[ParamId::kMoveToStartScale];
    }
    PathChecks c;
    c.beta3_rad = controller().status().beta3_target;
    c.margin_stop = controller().params()[ParamId::kMarginStop];
    const auto& box = controller().config().workspace;
    c.box_min_m = box.min_m.array() + box.band_m;
    c.box_max_m = box.max_m.array() - box.band_m;
    return plan_path(station_.geometry(), limits(), c, r);
  }
  // Stages the path as the server does and sends the command naming it.
  CommandStatus start(PlannedPath path, CommandKind kind, std::uint8_t flags = 0) {
    static std::uint64_t next = 1;
    path.id = next++;
    EXPECT_TRUE(station_.channels().paths.push(path));
    Command c;
    c.kind = kind;
    c.path_id = path.id;
    c.flags = flags;
    return apply(station_, c).status;
  }
  CommandStatus simple(CommandKind kind, double value = 0) {
    Command c;
    c.kind = kind;
    c.value = value;
    return apply(station_, c).status;
  }
  // Queues a command for the next cycle (inside run_playback, which runs the cycles).
  void post(CommandKind kind, double value = 0) {
    Command c;
    c.kind = kind;
    c.value = value;
    station_.post(c);
  }
  CycleRecord record() {
    const auto& st = controller().status();
    const auto& m = controller().measured();
    CycleRecord r;
    r.p = m.pose.p;
    r.q = Eigen::Quaterniond(m.pose.Q);
    r.gripper = m.gripper.opening_m;
    r.mode = st.mode;
    r.run = controller().runner().state();
    r.waypoint =
        controller().runner().active() ? controller().runner().point().target_waypoint : -1;
    r.p_ref = controller().runner().point().pose.p;
    r.q_ref = Eigen::Quaterniond(controller().runner().point().pose.Q);
    return r;
  }
  // Runs until playback ends (or `max_s`); `each` runs before every cycle with its index.
  template <typename F>
  std::vector<CycleRecord> run_playback(double max_s, F each) {
    std::vector<CycleRecord> out;
    for (int i = 0; i < static_cast<int>(max_s / kDt); ++i) {
      each(i);
      station_.run_cycles(1);
      out.push_back(record());
      if (out.back().mode != Mode::kPlayback) break;
    }
    return out;
  }
  std::vector<CycleRecord> run_playback(double max_s) {
    return run_playback(max_s, [](int) {});
  }
  static double angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
    return a.angularDistance(b);
  }

  std::vector<Waypoint> program_;
};

TEST_F(Playback, ReachesEveryWaypointWithinLimitsSampledEveryCycle) {
  const PlanResult plan = this->plan();
  ASSERT_TRUE(plan.path) << plan.error->field << ": " << plan.error->message;
  ASSERT_EQ(start(*plan.path, CommandKind::kPlay), CommandStatus::kOk);
  EXPECT_EQ(state().mode, Mode::kPlayback);
  const auto trace = run_playback(30.0);
  ASSERT_EQ(trace.back().mode, Mode::kHold);
  const PathLimits l = limits();

  // Limits of the reference (what the controller commands), every cycle.
  double v_max = 0, a_max = 0, w_max = 0;
  for (std::size_t i = 2; i + 1 < trace.size(); ++i) {
    if (trace[i + 1].mode != Mode::kPlayback) break;
    const Vector3d v0 = (trace[i].p_ref - trace[i - 1].p_ref) / kDt;
    const Vector3d v1 = (trace[i + 1].p_ref - trace[i].p_ref) / kDt;
    v_max = std::max(v_max, v1.norm());
    a_max = std::max(a_max, (v1 - v0).norm() / kDt);
    w_max = std::max(w_max, angle(trace[i].q_ref, trace[i + 1].q_ref) / kDt);
  }
  EXPECT_LE(v_max, l.speed_m_s * 1.01);
  EXPECT_LE(a_max, l.accel_m_s2 * 1.01);
  EXPECT_LE(w_max, l.angular_speed_rad_s * 1.01);
  // The measured platform, averaged over 10 ms (encoder quantisation), stays within them too.
  double measured_v = 0;
  for (std::size_t i = 10; i < trace.size(); ++i) {
    measured_v = std::max(measured_v, (trace[i].p - trace[i - 10].p).norm() / (10 * kDt));
  }
  EXPECT_LE(measured_v, l.speed_m_s * 1.1);

  // Waypoint 1: at the end of its dwell; waypoint 2: when playback has ended.
  std::optional<CycleRecord> at1;
  for (std::size_t i = 1; i < trace.size(); ++i) {
    if (trace[i - 1].waypoint == 1 && trace[i].waypoint == 2) at1 = trace[i - 1];
  }
  ASSERT_TRUE(at1);
  station_.run_for(0.2);
  const CycleRecord at2 = record();
  const std::array<const CycleRecord*, 2> reached{&*at1, &at2};
  for (int k = 0; k < 2; ++k) {
    const Waypoint& w = program_[static_cast<std::size_t>(k + 1)];
    const CycleRecord& r = *reached[static_cast<std::size_t>(k)];
    EXPECT_LT((r.p - w.p_m).norm(), 1e-3) << "waypoint " << k + 1;
    EXPECT_LT(angle(r.q, w.q), 0.01) << "waypoint " << k + 1;
    EXPECT_LT(std::abs(r.gripper - w.gripper_m), 0.5e-3) << "waypoint " << k + 1;
  }
  bool done = false;
  for (const auto& e : drain_events())
    done = done || e.name_view() == "playback_done";
  EXPECT_TRUE(done);
}

TEST_F(Playback, HalfSpeedDoublesTheDurationAndAScaleChangeHasNoAccelerationSpike) {
  program_[1].dwell_s = 0;
  const PlanResult plan = this->plan();
  ASSERT_TRUE(plan.path);
  ASSERT_EQ(start(*plan.path, CommandKind::kPlay), CommandStatus::kOk);
  const double full_s = static_cast<double>(run_playback(30.0).size()) * kDt;

  // Back to the start (hold-to-run), then half speed with a change of scale mid-path.
  const PlanResult back = this->plan(0, true);
  ASSERT_TRUE(back.path) << back.error->message;
  ASSERT_EQ(start(*back.path, CommandKind::kMoveToStart), CommandStatus::kOk);
  run_playback(60.0, [&](int i) {
    if (i % 100 == 0) post(CommandKind::kHeartbeat);
  });
  ASSERT_EQ(state().mode, Mode::kHold);
  station_.run_for(0.3);
  ASSERT_EQ(simple(CommandKind::kSetSpeed, 0.5), CommandStatus::kOk);
  ASSERT_EQ(start(*plan.path, CommandKind::kPlay), CommandStatus::kOk);
  const double half_s = static_cast<double>(run_playback(60.0).size()) * kDt;
  EXPECT_NEAR(half_s / full_s, 2.0, 0.1) << full_s << " s at 100 %, " << half_s << " s at 50 %";

  // Mid-path changes of scale: the reference acceleration stays within its limit.
  ASSERT_EQ(simple(CommandKind::kSetSpeed, 1.0), CommandStatus::kOk);
  const PlanResult back2 = this->plan(0, true);
  ASSERT_TRUE(back2.path);
  ASSERT_EQ(start(*back2.path, CommandKind::kMoveToStart), CommandStatus::kOk);
  run_playback(60.0, [&](int i) {
    if (i % 100 == 0) post(CommandKind::kHeartbeat);
  });
  station_.run_for(0.3);
  ASSERT_EQ(start(*plan.path, CommandKind::kPlay), CommandStatus::kOk);
  const auto trace = run_playback(60.0, [&](int i) {
    if (i == 400) post(CommandKind::kSetSpeed, 0.25);
    if (i == 900) post(CommandKind::kSetSpeed, 1.0);
  });
  double a_max = 0;
  for (std::size_t i = 2; i + 1 < trace.size(); ++i) {
    const Vector3d v0 = (trace[i].p_ref - trace[i - 1].p_ref) / kDt;
    const Vector3d v1 = (trace[i + 1].p_ref - trace[i].p_ref) / kDt;
    a_max = std::max(a_max, (v1 - v0).norm() / kDt);
  }
  EXPECT_LE(a_max, limits().accel_m_s2 * 1.01);
}

TEST_F(Playback, PauseStopsOnThePathAndResumeFinishes) {
  const PlanResult plan = this->plan();
  ASSERT_TRUE(plan.path);
  const PlannedPath& path = *plan.path;
  ASSERT_EQ(start(path, CommandKind::kPlay), CommandStatus::kOk);
  const int pause_at = static_cast<int>(0.5 * path.segments[0].duration_s / kDt);
  double sigma0 = 0;
  Vector3d p_pause = Vector3d::Zero();
  run_playback(path.duration_s * 0.6, [&](int i) {
    if (i == pause_at) {
      sigma0 = controller().runner().sigma();
      p_pause = controller().runner().point().pose.p;
      ASSERT_EQ(simple(CommandKind::kPause), CommandStatus::kOk);
    }
  });
  ASSERT_EQ(controller().runner().state(), RunState::kPaused);
  const Vector3d p_stop = controller().runner().point().pose.p;
  const double stopping = path.peak_speed_m_s * sigma0 * sigma0 / path.sigma_rate_max / 2.0;
  EXPECT_LE((p_stop - p_pause).norm(), stopping * 1.05 + 1e-6);
  station_.run_for(0.5);
  // At rest on the path: the robot stands where the path stopped.
  EXPECT_LT((controller().measured().pose.p - p_stop).norm(), 1e-3);
  EXPECT_EQ(state().mode, Mode::kPlayback);
  ASSERT_EQ(simple(CommandKind::kResume), CommandStatus::kOk);
  run_playback(30.0);
  EXPECT_EQ(state().mode, Mode::kHold);
  station_.run_for(0.2);
  EXPECT_LT((controller().measured().pose.p - program_[2].p_m).norm(), 1e-3);
}

TEST_F(Playback, LosingTheHeartbeatStopsJogWithinTheTimeoutAndTheStoppingTime) {
  Command jog;
  jog.kind = CommandKind::kJog;
  jog.vec = {0.02, 0, 0, 0, 0, 0};
  ASSERT_EQ(apply(station_, jog).status, CommandStatus::kOk);
  ASSERT_EQ(state().mode, Mode::kJog);
  for (int i = 0; i < 5; ++i) {
    station_.run_for(0.1);
    ASSERT_EQ(simple(CommandKind::kHeartbeat), CommandStatus::kOk);
  }
  const Vector3d p_last = controller().measured().pose.p;
  EXPECT_GT((p_last - program_[0].p_m).norm(), 0.008);  // it did jog (about 1 cm)
  // No more heartbeats from here.
  int cycles = 0;
  while (state().mode == Mode::kJog && cycles < 2000) {
    station_.run_cycles(1);
    ++cycles;
  }
  const double stopping_s = 0.02 / controller().params()[ParamId::kPlaybackAccelLinear];
  EXPECT_EQ(state().mode, Mode::kHold);
  EXPECT_LE(cycles * kDt, 0.3 + stopping_s + 0.01);
  EXPECT_GE(cycles * kDt, 0.29);
  bool deadman = false;
  for (const auto& e : drain_events())
    deadman = deadman || e.name_view() == "deadman";
  EXPECT_TRUE(deadman);
  station_.run_for(0.3);
  const double speed = controller().status().twist.head<3>().norm();
  EXPECT_LT(speed, 0.002);
}

TEST_F(Playback, LosingTheHeartbeatStopsMoveToStart) {
  // Away from the start first, by a jog.
  Command jog;
  jog.kind = CommandKind::kJog;
  jog.vec = {0, 0.03, 0, 0, 0, 0};
  ASSERT_EQ(apply(station_, jog).status, CommandStatus::kOk);
  for (int i = 0; i < 10; ++i) {
    station_.run_for(0.1);
    simple(CommandKind::kHeartbeat);
  }
  ASSERT_EQ(simple(CommandKind::kStopMotion), CommandStatus::kOk);
  station_.run_for(0.3);
  ASSERT_EQ(state().mode, Mode::kHold);
  const PlanResult back = this->plan(0, true);
  ASSERT_TRUE(back.path);
  ASSERT_EQ(start(*back.path, CommandKind::kMoveToStart), CommandStatus::kOk);
  station_.run_for(0.2);
  simple(CommandKind::kHeartbeat);
  int cycles = 0;
  while (state().mode == Mode::kPlayback && cycles < 3000) {
    station_.run_cycles(1);
    ++cycles;
  }
  EXPECT_EQ(state().mode, Mode::kHold);
  const PlannedPath& path = *back.path;
  const double stopping_s = 1.0 / path.sigma_rate_max;
  EXPECT_LE(cycles * kDt, 0.3 + stopping_s + 0.01);
  // Stopped short of the start: nothing moves on by itself.
  EXPECT_GT((controller().measured().pose.p - program_[0].p_m).norm(), 0.005);
}

TEST_F(Playback, APathThroughAnInvalidRegionIsRefusedBeforeAnyMotion) {
  program_[2].p_m = program_[1].p_m + Vector3d(0.0, 0.0, 0.3);
  const PlanResult plan = this->plan();
  ASSERT_FALSE(plan.path);
  EXPECT_EQ(plan.error->field, "segment 1->2");
  // Nothing was sent: the robot holds where it is.
  station_.run_for(0.2);
  EXPECT_EQ(state().mode, Mode::kHold);
  EXPECT_LT((controller().measured().pose.p - program_[0].p_m).norm(), 2e-4);
}

TEST_F(Playback, PlayIsRefusedAwayFromTheFirstWaypoint) {
  const PlanResult plan = this->plan(1);
  ASSERT_TRUE(plan.path);
  const auto r = [&] {
    static std::uint64_t id = 1000;
    PlannedPath p = *plan.path;
    p.id = id++;
    station_.channels().paths.push(p);
    Command c;
    c.kind = CommandKind::kPlay;
    c.path_id = p.id;
    return apply(station_, c);
  }();
  EXPECT_EQ(r.status, CommandStatus::kRefused);
  EXPECT_NE(std::string(r.message_view()).find("move to the start"), std::string::npos)
      << r.message_view();
  EXPECT_EQ(state().mode, Mode::kHold);
}

TEST_F(Playback, ACollisionStopsTheRobotWithAFaultNamingTheWaypoint) {
  const PlanResult plan = this->plan();
  ASSERT_TRUE(plan.path);
  ASSERT_EQ(start(*plan.path, CommandKind::kPlay), CommandStatus::kOk);
  station_.run_for(0.3);
  // The hand pushes hard against the motion.
  const Vector3d direction = (program_[1].p_m - program_[0].p_m).normalized();
  push(-40.0 * direction);
  int cycles = 0;
  while (state().mode == Mode::kPlayback && cycles < 3000) {
    station_.run_cycles(1);
    ++cycles;
  }
  release();
  EXPECT_EQ(state().mode, Mode::kFault);
  const auto fault = static_cast<FaultCode>(state().fault_code);
  EXPECT_TRUE(fault == FaultCode::kCollision || fault == FaultCode::kTrackingError)
      << to_string(fault);
  std::optional<krhr::rt::Event> event;
  for (const auto& e : drain_events()) {
    if (e.kind == krhr::rt::EventKind::kFault) event = e;
  }
  ASSERT_TRUE(event);
  EXPECT_EQ(event->detail, 1u);
  // Waypoints are numbered from 1 for people: index 1 is "waypoint 2".
  EXPECT_NE(event->text_view().find("towards waypoint 2"), std::string_view::npos)
      << event->text_view();
  // No resume by itself after the fault reset. The reset comes once the damped stop has come
  // to rest, as an operator's would: reset while the platform still coasts (about 0.1 m/s here),
  // hold starts from a moving pose and may pass the margin floor set at that instant.
  station_.run_for(0.5);
  ASSERT_EQ(simple(CommandKind::kResetFault), CommandStatus::kOk);
  station_.run_for(1.0);
  EXPECT_EQ(state().mode, Mode::kHold)
      << "fault " << state().fault_code << " " << state().fault_detail.subject_view() << " "
      << state().fault_detail.value << " / " << state().fault_detail.limit;
  EXPECT_EQ(controller().runner().state(), RunState::kIdle);
}

TEST_F(Playback, JogStopsAtTheWorkspaceBoxWithoutAFault) {
  Command jog;
  jog.kind = CommandKind::kJog;
  jog.vec = {0, 0, 0.05, 0, 0, 0};
  const auto& box = controller().config().workspace;
  for (int i = 0; i < 40; ++i) {  // 4 s upwards: far more than the box allows
    ASSERT_EQ(apply(station_, jog).status, CommandStatus::kOk);
    station_.run_for(0.1);
  }
  EXPECT_EQ(state().mode, Mode::kJog);
  const double z = controller().measured().pose.p.z();
  EXPECT_LT(z, box.max_m.z() - box.band_m + 1e-3);
  EXPECT_GT(z, box.max_m.z() - box.band_m - 5e-3);
  bool limited = false;
  for (const auto& e : drain_events())
    limited = limited || e.name_view() == "jog_limit";
  EXPECT_TRUE(limited);
  // Jogging back down is allowed at once.
  jog.vec = {0, 0, -0.02, 0, 0, 0};
  ASSERT_EQ(apply(station_, jog).status, CommandStatus::kOk);
  station_.run_for(0.2);
  EXPECT_LT(controller().measured().pose.p.z(), z - 1e-3);
}

TEST_F(Playback, JogInThePlatformFrameMovesAlongThePlatformAxes) {
  // Turn the platform 90 degrees about z, then jog along its own x: the base sees y.
  Command turn;
  turn.kind = CommandKind::kJog;
  turn.vec = {0, 0, 0, 0, 0, 0.3};
  const double turn_s = (M_PI / 2) / 0.3;
  for (int i = 0; i * 0.05 < turn_s; ++i) {
    apply(station_, turn);
    station_.run_for(0.05);
  }
  ASSERT_EQ(simple(CommandKind::kStopMotion), CommandStatus::kOk);
  station_.run_for(0.5);
  const Eigen::Matrix3d Q = controller().measured().pose.Q;
  const Vector3d start = controller().measured().pose.p;
  Command jog;
  jog.kind = CommandKind::kJog;
  jog.flags = krhr::controller::kJogPlatformFrame;
  jog.vec = {0.02, 0, 0, 0, 0, 0};
  for (int i = 0; i < 10; ++i) {
    apply(station_, jog);
    station_.run_for(0.05);
  }
  const Vector3d moved = controller().measured().pose.p - start;
  ASSERT_GT(moved.norm(), 0.005);
  EXPECT_GT(moved.normalized().dot(Q.col(0)), 0.99);
}

TEST_F(Playback, PlaybackAndJogCyclesDoNotAllocate) {
  const PlanResult plan = this->plan();
  ASSERT_TRUE(plan.path);
  // Paths are staged before the counter: planning allocates, playing does not.
  PlannedPath path = *plan.path;
  path.id = 77;
  ASSERT_TRUE(station_.channels().paths.push(path));
  Command play;
  play.kind = CommandKind::kPlay;
  play.path_id = 77;
  Command pause;
  pause.kind = CommandKind::kPause;
  Command resume;
  resume.kind = CommandKind::kResume;
  Command speed;
  speed.kind = CommandKind::kSetSpeed;
  speed.value = 0.7;
  Command jog;
  jog.kind = CommandKind::kJog;
  jog.vec = {0.01, 0, 0, 0, 0, 0.1};
  krhr::test::AllocationCounter counter;
  station_.post(play);
  station_.run_cycles(500);
  station_.post(pause);
  station_.run_cycles(500);
  station_.post(speed);
  station_.post(resume);
  station_.run_cycles(8000);
  station_.post(jog);
  station_.run_cycles(1000);
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(state().mode, Mode::kHold);  // played to the end, jogged, deadman -> hold
}

}  // namespace
