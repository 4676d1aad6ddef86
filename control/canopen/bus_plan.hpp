#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/config/drives_config.hpp"

namespace krhr::canopen {

// The worst cycle of every bus of a drive plan (DESIGN section 3), computed with classic CAN
// worst-case response-time reasoning over one control period, per cycle slot:
//
//   t = 0     the host queues SYNC (with a 1-byte counter when TPDO2 is staggered);
//             blocking: the longest lower-priority frame that can be on the wire then;
//   SYNC end + drive latency (sync_response_us): every drive queues TPDO1 (and TPDO2 in its
//             slot); the last TPDO1 arrives after blocking by one lower-priority frame, the
//             interference of EMCY frames (plan_emcy_per_cycle) and every TPDO1 ahead of it;
//   deadline  = the latest such arrival over the cycle slots + feedback_margin_us (the host
//             waits this long at most: the margin covers its own receive latency);
//   + compute_window_us: the host queues the command PDOs (RPDO1); they wait for the frame on
//             the wire (a TPDO2, the host heartbeat) and go out in identifier order;
//   end       when the last frame of the cycle (including lower-priority TPDO2 and heartbeat
//             traffic queued in it) has left the wire; slack = period - end.
// Every frame costs its worst case (can/frame_timing.hpp): frames with fixed content (SYNC,
// heartbeats) their exact bits, PDOs their exact header plus worst-case stuffing of data and
// CRC (at most 55 + 10 n bits).
//
// Staggering: TPDO2 of the i-th drive of a bus starts at SYNC counter 1 + i mod N (SYNC start
// value, 0x1801:06; counter overflow N = tpdo2_every) so no cycle carries more than
// ceil(drives / N) of them; the host heartbeat goes in the cycles with the fewest TPDO2s, in
// the compute window. Asynchronous frames that cannot be phased: EMCY (counted as interference,
// plan_emcy_per_cycle per cycle) and the drives' heartbeats when they run during operation
// (drive_heartbeats_in_operation: counted as blocking at every release).
inline constexpr double kMaxBusLoad = 0.90;  // the worst cycle may use at most this of the period
inline constexpr int kMaxSyncCounter = 240;

// What the plan assumes besides the drive configuration.
struct PlanAssumptions {
  std::chrono::nanoseconds drive_latency{std::chrono::microseconds(40)};
  std::chrono::nanoseconds compute_window{std::chrono::microseconds(100)};
  std::chrono::nanoseconds feedback_margin{std::chrono::microseconds(20)};
  int emcy_per_cycle = 0;
  bool drive_heartbeats = false;
  bool stagger = true;  // false: every TPDO2 on the same SYNC, heartbeats anywhere (the old plan)
  // Round trip of a tunnel between host and wire (tunnel_delay_us): moves the host's feedback
  // deadline, not the frames on the wire.
  std::chrono::nanoseconds tunnel_delay{0};
};
// From the `drives` section (sync_response_us, compute_window_us, ...).
[[nodiscard]] PlanAssumptions plan_assumptions(const config::DrivesConfig& config);

// The SYNC counter overflow value (0x1019) of the plan: tpdo2_every when TPDO2 is staggered
// (>= 2), else 0 (SYNC without counter).
[[nodiscard]] std::uint8_t sync_counter_overflow(const config::DrivesConfig& config);
// The SYNC start value (0x1801:06) of the `index`-th drive of a bus; 0 when not staggered.
[[nodiscard]] std::uint8_t tpdo2_sync_start(const config::DrivesConfig& config, std::size_t index);

// One frame (or gap) of a cycle's worst-case timeline.
struct TimelineEntry {
  enum class Kind : std::uint8_t {
    kBlocking,
    kSync,
    kLatency,
    kFeedback,  // TPDO1
    kStatus,    // TPDO2
    kEmcy,
    kCompute,
    kCommand,  // RPDO1
    kHeartbeat,
  };
  Kind kind = Kind::kSync;
  std::string label;  // "TPDO1 node 3"
  double start_us = 0;
  double end_us = 0;
};

// The worst case of one cycle slot on one bus (times from the host's SYNC, microseconds).
struct CycleSlot {
  int slot = 0;              // cycle index modulo the slot count
  std::uint8_t counter = 0;  // SYNC counter value (0: none)
  int tpdo2_frames = 0;
  bool host_heartbeat = false;
  double last_feedback_us = 0;  // worst-case end of the last TPDO1
  double deadline_us = 0;       // the bus's: the latest last_feedback_us of its slots + margin
  double commands_end_us = 0;   // end of the last RPDO1
  double end_us = 0;            // end of the cycle's last frame
  std::vector<TimelineEntry> timeline;
};

struct BusSchedule {
  std::string name;
  std::uint32_t bitrate_bit_s = 0;
  std::size_t drives = 0;
  std::vector<CycleSlot> slots;
  std::size_t worst_slot = 0;
  double worst_cycle_us = 0;        // max end over the slots
  double feedback_deadline_us = 0;  // the deadline the host waits for TPDO1 (max over slots)
  double mean_load = 0;             // average bits per second / bitrate, heartbeats amortised
  // What would fit (computed with the same model, for a bus above the limit only; 0 else): the
  // highest rate, the most drives on this bus at the configured rate, the largest compute
  // window (-1: none).
  double max_rate_hz = 0;
  std::size_t max_drives = 0;
  double max_compute_window_us = 0;

  [[nodiscard]] double worst_fraction(double period_us) const noexcept {
    return worst_cycle_us / period_us;
  }
};

struct BusPlan {
  double rate_hz = 0;
  double period_us = 0;
  int tpdo2_every = 1;
  int heartbeat_ms = 0;
  std::uint8_t sync_overflow = 0;
  PlanAssumptions assumptions;
  // Cycle slots (by cycle index modulo the slot count) in which the host sends its heartbeat.
  std::vector<bool> host_heartbeat_slots;
  std::vector<BusSchedule> buses;

  [[nodiscard]] bool acceptable() const noexcept;
  [[nodiscard]] int slot_count() const noexcept {
    return static_cast<int>(host_heartbeat_slots.size());
  }
};

// What the cycle (DriveSet) takes from the plan.
struct CycleSchedule {
  std::uint8_t sync_overflow = 0;  // SYNC counter 1..overflow; 0: SYNC without counter
  // Per bus, from the SYNC's queueing: the plan's deadline plus the tunnel delay.
  std::vector<std::chrono::nanoseconds> feedback_deadline;
  std::vector<bool> host_heartbeat_slots;  // by cycle index modulo their count
  bool drive_heartbeats = false;           // the drives keep producing heartbeats while cycling
};
[[nodiscard]] CycleSchedule cycle_schedule(const BusPlan& plan);

[[nodiscard]] BusPlan compute_bus_plan(const config::DrivesConfig& config,
                                       const PlanAssumptions& assumptions);
[[nodiscard]] BusPlan compute_bus_plan(const config::DrivesConfig& config);

// What `krhr bus-plan` and the station print: the assumptions, one summary line per bus, the
// worst cycle's timeline of each bus and the cycle-slot summary.
[[nodiscard]] std::string format_bus_plan(const BusPlan& plan);

class BusPlanRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws BusPlanRefused for the first bus whose worst cycle exceeds kMaxBusLoad of the period,
// naming the bus, its worst cycle and what would fit (a lower rate, fewer drives per bus, a
// shorter compute window), or whose feedback deadline with the tunnel delay is not within the
// period (naming the longest tunnel delay that is).
void check_bus_plan(const BusPlan& plan);

}  // namespace krhr::canopen
