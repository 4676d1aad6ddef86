#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "control/config/drives_config.hpp"

namespace krhr::sim {

// Faults an operator can rehearse on the simulated robot (`--sim-fault SPEC`, the WebSocket
// command `sim_fault`). Each one is a condition the simulated drives and buses model; the
// station then reacts exactly as to the real one (fault code and text, damped stop, black box).
enum class SimFaultKind : std::uint8_t {
  kDriveEmcy,         // the drive reports a continuous overcurrent: EMCY 0x2310, CiA 402 fault
  kSilent,            // the node neither receives nor sends anything (a cut cable)
  kBusOff,            // the bus goes bus-off: nothing is sent or received on it
  kEncoderNoise,      // electrical noise on the encoder lines: spurious counts on the position
  kTorqueSaturation,  // the drive limits its torque far below the command (a derated drive)
};

[[nodiscard]] std::string_view to_string(SimFaultKind kind) noexcept;

// How long each condition lasts before its cause goes away by itself (then reset_fault
// brings the robot back, as after the real fault once its cause is fixed). The EMCY is a
// transient: its CiA 402 fault stays latched in the drive until the fault reset.
inline constexpr double kSilenceDuration_s = 1.0;
inline constexpr double kBusOffDuration_s = 1.0;  // then the bus restarts (as restart-ms does)
inline constexpr double kEncoderNoiseDuration_s = 1.0;
inline constexpr double kTorqueSaturationDuration_s = 2.0;
// Encoder noise: spurious counts, Gaussian with this standard deviation, on every sample
// (the drive's velocity, computed from the counts, sees them too).
inline constexpr double kEncoderNoiseCounts = 24.0;
// Torque saturation: the drive applies at most this, per mille of its rated torque (0.01 N m
// for the EC 90 flat's 513 mN m).
inline constexpr std::int16_t kTorqueSaturationPermille = 20;

// One fault, as parsed: plain data (it crosses to the control thread through a ring).
struct SimFault {
  std::uint64_t id = 0;  // matches the command that carries it (set by the sender)
  SimFaultKind kind = SimFaultKind::kDriveEmcy;
  std::uint8_t bus = 0;          // index of the bus in the drive plan
  std::uint8_t node = 0;         // node id (0 for a bus fault)
  std::int16_t joint = -1;       // index of the drive in the plan (joint order); -1 for the bus
  double at_s = -1;              // session time at which it begins; < 0: at once
  double duration_s = 0;         // how long its cause lasts (0: a transient)
  std::array<char, 40> where{};  // "can1 node 2 (th_22)" or "can2", NUL-terminated

  [[nodiscard]] std::string_view where_view() const noexcept { return where.data(); }
};

// The allowed forms, for messages and --help.
[[nodiscard]] std::string_view sim_fault_forms() noexcept;

// Parses a spec against the drive plan (bus names and node ids as configured):
//   drive:<bus>:<node>:emcy[@<t>]
//   silent:<bus>:<node>[@<t>]
//   busoff:<bus>[@<t>]
//   encoder_noise[:<bus>:<node>][@<t>]        (default: the plan's first drive)
//   torque_saturation[:<bus>:<node>][@<t>]    (default: the plan's second drive)
// t: seconds after the start of the session (0 .. 1e6); without it, at once. Throws
// std::invalid_argument naming the spec, what is wrong and the allowed forms.
[[nodiscard]] SimFault parse_sim_fault(std::string_view spec, const config::DrivesConfig& drives);

// "EMCY 0x2310 (continuous overcurrent, CiA 402 fault) on can1 node 2 (th_22)", into `out`
// (NUL-terminated, cut to fit); returns the length. Allocation-free (the control thread's
// event text). describe() adds the time, if any.
std::size_t describe_into(const SimFault& fault, std::span<char> out) noexcept;
[[nodiscard]] std::string describe(const SimFault& fault);

}  // namespace krhr::sim
