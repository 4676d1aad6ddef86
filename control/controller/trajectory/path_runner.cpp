#include "control/controller/trajectory/path_runner.hpp"

#include <algorithm>
#include <cmath>

#include "control/controller/trajectory/min_jerk.hpp"

namespace krhr::trajectory {

std::string_view to_string(RunState s) noexcept {
  switch (s) {
    case RunState::kIdle:
      return "idle";
    case RunState::kRunning:
      return "running";
    case RunState::kPausing:
      return "pausing";
    case RunState::kPaused:
      return "paused";
    case RunState::kStopping:
      return "stopping";
    case RunState::kFinished:
      return "finished";
  }
  return "unknown";
}

void PathRunner::start(const PlannedPath& path, double speed_scale,
                       const kin::Pose& actual) noexcept {
  path_ = path;
  scale_ = speed_scale;
  // The nominal path starts at rest, so the time scale may start at the speed scale at once.
  sigma_ = speed_scale;
  tau_s_ = 0;
  step_until_s_ = -1;
  stopped_early_ = false;
  state_ = RunState::kRunning;
  const PathPoint start = path_start(path_);
  offset_p_m_ = actual.p - start.pose.p;
  offset_rotation_ =
      shortest_rotation(Eigen::Quaterniond(start.pose.Q), Eigen::Quaterniond(actual.Q));
  update_point();
}

void PathRunner::pause() noexcept {
  if (state_ == RunState::kRunning) state_ = RunState::kPausing;
  step_until_s_ = -1;
}

void PathRunner::resume() noexcept {
  if (state_ == RunState::kPaused || state_ == RunState::kPausing) state_ = RunState::kRunning;
  step_until_s_ = -1;
}

void PathRunner::stop() noexcept {
  if (!active()) return;
  step_until_s_ = -1;
  state_ = RunState::kStopping;
}

void PathRunner::step() noexcept {
  if (!active() || state_ == RunState::kStopping) return;
  step_until_s_ = next_stop_time(path_, tau_s_);
  state_ = RunState::kRunning;
}

const PathPoint& PathRunner::advance(double dt_s) noexcept {
  if (!active()) return point_;
  const double target = state_ == RunState::kRunning ? scale_ : 0.0;
  const double step = path_.sigma_rate_max * dt_s;
  sigma_ += std::clamp(target - sigma_, -step, step);
  // At rest in a dwell the time scale does not matter: dwells pass in real time.
  const bool dwelling = !point_.moving && state_ == RunState::kRunning && scale_ > 0 &&
                        tau_s_ > 0 && tau_s_ < path_.duration_s;
  double tau = tau_s_ + (dwelling ? dt_s : sigma_ * dt_s);
  if (step_until_s_ >= 0 && tau >= step_until_s_) {
    // A rest point of the path: velocity and acceleration are zero there, so the time scale
    // may drop to zero at once.
    tau = step_until_s_;
    step_until_s_ = -1;
    sigma_ = 0;
    state_ = RunState::kPaused;
  }
  tau_s_ = std::min(tau, path_.duration_s);
  if (tau_s_ >= path_.duration_s) {
    state_ = RunState::kFinished;
    sigma_ = 0;
  } else if (sigma_ <= 0 && (state_ == RunState::kPausing || state_ == RunState::kStopping)) {
    stopped_early_ = state_ == RunState::kStopping;
    state_ = state_ == RunState::kStopping ? RunState::kFinished : RunState::kPaused;
  }
  update_point();
  return point_;
}

void PathRunner::update_point() noexcept {
  point_ = evaluate(path_, tau_s_);
  if (path_.segment_count == 0) return;
  const PathSegment& first = path_.segments[0];
  const double fade = 1.0 - MinJerk::position((tau_s_ - first.t_start_s) / first.duration_s);
  if (fade <= 0) return;
  point_.pose.p += fade * offset_p_m_;
  point_.pose.Q =
      (Eigen::Quaterniond(point_.pose.Q) * rotation_from_vector(fade * offset_rotation_))
          .normalized()
          .toRotationMatrix();
}

}  // namespace krhr::trajectory
