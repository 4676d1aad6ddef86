#pragma once

#include "control/controller/beta3_policy.hpp"
#include "control/controller/command.hpp"
#include "control/controller/controller_config.hpp"
#include "control/controller/drive_io.hpp"
#include "control/controller/event_sink.hpp"
#include "control/controller/fault_code.hpp"
#include "control/controller/fault_detail.hpp"
#include "control/controller/mode.hpp"
#include "control/controller/safety_walls.hpp"
#include "control/controller/trajectory/path_runner.hpp"
#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kinematics_state.hpp"

namespace krhr::controller {

// What the controller shows about itself each cycle (published with the state).
struct ControllerStatus {
  Mode mode = Mode::kDisabled;
  FaultCode fault = FaultCode::kNone;
  FaultDetail fault_detail;    // what crossed its limit (while in fault)
  bool enabling = false;       // a motion mode waits for the drives to be enabled
  bool kinematics_ok = false;  // forward kinematics of the measured joints succeeded
  kin::Theta reference = kin::Theta::Zero();
  kin::Theta torque_Nm = kin::Theta::Zero();
  kin::Theta gravity_Nm = kin::Theta::Zero();
  kin::Theta external_torque_Nm = kin::Theta::Zero();  // estimate, low-pass filtered
  kin::Twist twist = kin::Twist::Zero();               // measured platform twist
  double beta3_target = 0;
  double gripper_command_m = 0;    // what the operator asked for
  double gripper_reference_m = 0;  // rate-limited towards the command
  double offset_reference_m = 0;   // jaw offset, rate-limited towards 0
  double worst_margin = 0;
  bool singularity_wall_active = false;
  bool contact = false;
  // Playback (and move_to_start).
  trajectory::RunState playback = trajectory::RunState::kIdle;
  bool to_start = false;       // the path is a move_to_start
  int playback_waypoint = -1;  // waypoint being approached or dwelt at
  double playback_progress = 0;
  double speed_scale = 1.0;
};

// Operator jog: velocities asked for and the velocities reached (ramped at the acceleration
// limits), base frame.
struct JogState {
  kin::Vector3d linear_target_m_s = kin::Vector3d::Zero();
  kin::Vector3d angular_target_rad_s = kin::Vector3d::Zero();
  bool platform_frame = false;
  double gripper_target_m_s = 0;
  kin::Vector3d linear_m_s = kin::Vector3d::Zero();
  kin::Vector3d angular_rad_s = kin::Vector3d::Zero();
  bool stopping = false;  // stop asked (or deadman): ramp to rest, then hold
  bool limited = false;   // the last step was refused by a limit (reported once)
};

// The pHRI controller (paper section V, DESIGN.md section 5): modes, hand-guiding with the
// reference update, redundancy resolution, gravity compensation and the safety supervisor.
// Every member function runs on the control thread and is allocation-free.
class Controller {
 public:
  Controller(const kin::Geometry& geometry, const ControllerConfig& config);

  // Applies one command (between cycles). Every accepted state change is reported to `events`.
  void command(const Command& command, double t_s, CommandResult& result,
               EventSink& events) noexcept;

  // One control period: feedback in, torques and the drive request out.
  void cycle(double t_s, double dt_s, const RobotFeedback& feedback, ControllerOutput& output,
             EventSink& events) noexcept;

  [[nodiscard]] const ControllerStatus& status() const noexcept { return status_; }
  [[nodiscard]] const kin::KinematicsState& measured() const noexcept { return measured_; }
  [[nodiscard]] const ParamSet& params() const noexcept { return params_; }
  // The floors of the parameters that carry the platform, where it is now.
  [[nodiscard]] double support_need_Nm() const noexcept { return support_need_Nm_; }
  [[nodiscard]] const ControllerConfig& config() const noexcept { return config_; }
  [[nodiscard]] const kin::Geometry& geometry() const noexcept { return geometry_; }
  [[nodiscard]] const trajectory::PathRunner& runner() const noexcept { return runner_; }
  [[nodiscard]] const JogState& jog() const noexcept { return jog_; }
  // Where the station copies a planned path before the kPlay / kMoveToStart naming it.
  [[nodiscard]] trajectory::PlannedPath& path_staging() noexcept { return staged_path_; }
  // Where the station copies a parameter update before the kSetParams naming it.
  [[nodiscard]] ParamUpdate& param_update_staging() noexcept { return staged_params_; }

 private:
  void set_mode(Mode mode, double t_s, EventSink& events) noexcept;
  void raise_fault(FaultCode code, double t_s, EventSink& events,
                   const FaultDetail& detail = {}) noexcept;
  // Fault 30, naming the first faulted joint and its latest EMCY.
  void raise_drive_fault(const RobotFeedback& fb, double t_s, EventSink& events) noexcept;
  // Whether `value` may be given to `id` when the other values are `set` (both set_param and
  // a whole parameter update go through it).
  [[nodiscard]] ParamCheck check_param_change(const ParamSet& set, ParamId id,
                                              double value) const noexcept;
  void set_params(const Command& command, double t_s, CommandResult& result,
                  EventSink& events) noexcept;
  void apply_param(ParamId id, double value, double t_s, EventSink& events) noexcept;
  void begin_motion(const RobotFeedback& feedback) noexcept;
  // `candidate_solved`: candidate_ already holds the IK of hold_pose_ with this cycle's gripper
  // and beta_3 references (the jog checked its step with it), so it is not solved again.
  void hold_law(double dt_s, const RobotFeedback& feedback, kin::Theta& torque,
                bool candidate_solved = false) noexcept;
  void motion_command(const Command& command, double t_s, CommandResult& result,
                      EventSink& events) noexcept;
  void start_path(const Command& command, double t_s, CommandResult& result,
                  EventSink& events) noexcept;
  void jog_law(double t_s, double dt_s, const RobotFeedback& feedback, kin::Theta& torque,
               EventSink& events) noexcept;
  void playback_law(double t_s, double dt_s, const RobotFeedback& feedback, kin::Theta& torque,
                    EventSink& events) noexcept;
  // Solves `next` into candidate_ and says whether the jog may go there.
  [[nodiscard]] bool jog_step_allowed(const kin::Pose& next) noexcept;
  void publish_playback() noexcept;
  void operator_event(double t_s, std::string_view name, std::string_view text,
                      EventSink& events) noexcept;
  void guide_law(const RobotFeedback& feedback, kin::Theta& torque) noexcept;
  void stop_law(const RobotFeedback& feedback, kin::Theta& torque) noexcept;
  [[nodiscard]] kin::Theta redundancy_damping(const RobotFeedback& feedback,
                                              double gain_Nms) noexcept;
  void supervise(double t_s, double dt_s, const RobotFeedback& feedback,
                 EventSink& events) noexcept;
  void finish_torque(double dt_s, const kin::Theta& wanted, bool stopping,
                     ControllerOutput& output) noexcept;
  void ramp_gripper(double dt_s) noexcept;
  [[nodiscard]] bool all_enabled(const RobotFeedback& feedback) const noexcept;

  const kin::Geometry geometry_;
  const ControllerConfig config_;
  ParamSet params_;
  ControllerStatus status_;
  kin::KinematicsState measured_;
  kin::KinematicsState candidate_;
  kin::Pose hold_pose_;
  Beta3Policy beta3_;
  WallResult walls_;
  double enabling_since_s_ = 0;
  std::uint64_t overruns_window_start_ = 0;
  double overrun_window_t_s_ = 0;
  bool fault_reset_pending_ = false;
  // Largest gravity torque where the robot is (support_floor.hpp); the floors follow from it.
  // Until the first cycle nothing is measured: the configuration's own check (at the start
  // pose) stands for it, so the start mode is not refused.
  double support_need_Nm_ = 0;
  double margin_floor_ = 0;  // margin that faults (margin_stop, or lower after a start below it)
  double fault_reset_since_s_ = 0;
  bool last_positions_known_ = true;
  bool shutting_down_ = false;
  double shutdown_since_s_ = 0;
  // Jog and playback.
  JogState jog_;
  trajectory::PathRunner runner_;
  trajectory::PlannedPath staged_path_{};
  ParamUpdate staged_params_{};
  double heartbeat_t_s_ = -1e9;
  bool deadman_reported_ = false;
  bool feedforward_valid_ = false;  // the previous reference belongs to the same motion
};

}  // namespace krhr::controller
