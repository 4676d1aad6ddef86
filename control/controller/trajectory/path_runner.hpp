#pragma once

#include <cstdint>
#include <string_view>

#include "control/controller/trajectory/planned_path.hpp"

namespace krhr::trajectory {

enum class RunState : std::uint8_t {
  kIdle,      // no path
  kRunning,   // moving along the path (or dwelling) at the speed scale
  kPausing,   // slowing down on the path; then kPaused
  kPaused,    // at rest on the path
  kStopping,  // slowing down on the path; then kFinished
  kFinished,  // at the end of the path, or stopped on it
};

[[nodiscard]] std::string_view to_string(RunState s) noexcept;

// Plays a PlannedPath on the control thread: nominal path time tau advances at the time scale
// sigma, which follows the speed scale (0 while pausing or stopping) changing at most by the
// path's sigma_rate_max per second, so that speed-scale changes and pauses stay within the
// acceleration limits. Dwells last their real time. Allocation-free.
class PathRunner {
 public:
  // Starts at the beginning of `path` (copied). The robot may be slightly off the start: the
  // offset fades out over the first segment.
  void start(const PlannedPath& path, double speed_scale, const kin::Pose& actual) noexcept;
  void clear() noexcept { state_ = RunState::kIdle; }

  void pause() noexcept;
  void resume() noexcept;
  void stop() noexcept;
  // Runs (again) until the next rest point of the path, then pauses there.
  void step() noexcept;
  void set_speed_scale(double scale) noexcept { scale_ = scale; }

  // One control period: the reference for this cycle.
  const PathPoint& advance(double dt_s) noexcept;

  [[nodiscard]] RunState state() const noexcept { return state_; }
  [[nodiscard]] bool active() const noexcept {
    return state_ != RunState::kIdle && state_ != RunState::kFinished;
  }
  [[nodiscard]] const PlannedPath& path() const noexcept { return path_; }
  [[nodiscard]] const PathPoint& point() const noexcept { return point_; }
  [[nodiscard]] double tau_s() const noexcept { return tau_s_; }
  [[nodiscard]] double sigma() const noexcept { return sigma_; }
  [[nodiscard]] double progress() const noexcept {
    return path_.duration_s > 0 ? tau_s_ / path_.duration_s : 1.0;
  }
  // True when the runner finished because stop() was asked (not at the path's end).
  [[nodiscard]] bool stopped_early() const noexcept { return stopped_early_; }

 private:
  void update_point() noexcept;

  PlannedPath path_{};
  PathPoint point_;
  RunState state_ = RunState::kIdle;
  double tau_s_ = 0;
  double sigma_ = 0;
  double scale_ = 1;
  double step_until_s_ = -1;  // < 0: not stepping
  bool stopped_early_ = false;
  kin::Vector3d offset_p_m_ = kin::Vector3d::Zero();
  kin::Vector3d offset_rotation_ = kin::Vector3d::Zero();  // body frame of the path's pose
};

}  // namespace krhr::trajectory
