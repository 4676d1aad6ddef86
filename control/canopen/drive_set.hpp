#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <span>

#include "control/can/can_bus.hpp"
#include "control/canopen/bus_plan.hpp"
#include "control/canopen/cia402_drive.hpp"
#include "control/canopen/clock.hpp"
#include "control/canopen/drive_event.hpp"
#include "control/canopen/heartbeat.hpp"
#include "control/canopen/nmt.hpp"
#include "control/canopen/sync_producer.hpp"
#include "control/canopen/units.hpp"
#include "control/config/drives_config.hpp"

namespace krhr::canopen {

// The latest feedback of one drive. Values are held when a cycle brings no PDO.
struct DriveFeedback {
  double position_rad = 0;  // joint angle (referenced: parking pose or homing; else raw counts)
  double velocity_rad_s = 0;
  double torque_Nm = 0;  // torque actual (TPDO2, slower)
  std::int32_t position_counts = 0;
  std::int32_t velocity_raw = 0;  // 0.001 rpm
  std::int16_t torque_permille = 0;
  std::uint16_t statusword = 0;
  std::uint16_t emcy_code = 0;  // the latest EMCY's error code (0x0000: error reset, none)
  Cia402State state = Cia402State::kUnknown;
  NmtState nmt = NmtState::kUnknown;

  bool fresh = false;               // TPDO1 of this cycle's SYNC arrived before the deadline
  bool status_fresh = false;        // TPDO2 arrived this cycle
  bool received = false;            // any TPDO1 since start
  std::uint32_t missed_cycles = 0;  // consecutive cycles without TPDO1
  std::uint32_t cycles_since_status = 0;

  // Host-side faults, latched until fault_reset().
  bool feedback_lost = false;  // missed_cycles > max_missed_cycles
  bool status_lost = false;
  bool heartbeat_lost = false;
  bool rebooted = false;  // boot-up seen while running: configuration lost, bring up again

  std::uint64_t fresh_cycles = 0;
  std::uint64_t stale_cycles = 0;
  // TPDO1 that arrived after its cycle's deadline. Its values are taken as the held feedback
  // (not fresh), so the next cycle holds the newest position; the cycle it belonged to still
  // counts as missed.
  std::uint64_t late_frames = 0;

  [[nodiscard]] bool host_fault() const noexcept {
    return feedback_lost || status_lost || heartbeat_lost || rebooted;
  }
  [[nodiscard]] bool drive_fault() const noexcept {
    return state == Cia402State::kFault || state == Cia402State::kFaultReactionActive;
  }
  [[nodiscard]] bool enabled() const noexcept { return state == Cia402State::kOperationEnabled; }
};

// The feedback timing of one bus, measured by the host (times from the cycle start, when the
// SYNC was queued). A frame's arrival is the instant its last bit left the wire when the bus
// can tell (the simulated bus can), else when the host read it.
struct BusFeedbackTiming {
  std::chrono::nanoseconds deadline{0};       // from the bus plan
  std::chrono::nanoseconds last_arrival{-1};  // of the last on-time TPDO1 this cycle; -1: none
  std::chrono::nanoseconds max_arrival{-1};   // the latest such arrival since start
  std::uint64_t complete_cycles = 0;          // every drive's TPDO1 on time
  std::uint64_t late_frames = 0;              // TPDO1 after the deadline, this bus
};

enum class CollectResult : std::uint8_t {
  kAllFresh,  // every drive's TPDO1 of this cycle arrived
  kHolding,   // some are missing; their last feedback is held (within max_missed_cycles)
  kFault,     // a drive has a host-side fault or is in fault (see feedback())
};

// What send_commands() did with the torques of one cycle.
enum class SendResult : std::uint8_t {
  kOk,
  kBadInput,    // wrong span sizes (nothing sent) or a non-finite torque (sent as 0)
  kSendFailed,  // at least one RPDO was not sent (events tell which)
};

enum class EnableResult : std::uint8_t {
  kOk,
  kPositionsUnknown,  // joint positions are not referenced (parking pose or homing)
  kFaultPending,      // a host-side fault is latched: fault_reset() first
};

// The per-cycle exchange with N drives on M buses (DESIGN section 3), timed by the bus plan:
//   begin_cycle()        SYNC on every bus, with the counter 1..overflow that staggers TPDO2;
//   collect_feedback()   TPDOs until every drive answered or the bus's deadline passed (the
//                        plan's worst-case arrival of its last TPDO1 plus a margin); EMCY,
//                        heartbeat, boot-up and bus conditions -> events; then the host
//                        heartbeat when due, in the cycle slots the plan keeps for it;
//   send_commands()      one RPDO1 per drive (controlword + target torque).
// Late feedback (a TPDO1 after its deadline) is counted and used as the held value of the next
// cycle; the cycle it belonged to counts as missed (max_missed_cycles in a row: fault).
// Everything after construction is noexcept and allocation-free; the clock and the buses are
// injected. enable()/disable()/quick_stop()/fault_reset() are requests that the cycle turns
// into controlwords (controlwords()), one CiA 402 transition at a time.
class DriveSet {
 public:
  static constexpr std::size_t kMaxBuses = 8;
  static constexpr std::size_t kMaxDrives = 32;
  static constexpr std::size_t kMaxEvents = 64;
  using EventList = FixedEventList<kMaxEvents>;

  // `buses[i]` is config.buses[i] (names must match). Throws std::invalid_argument. Without a
  // schedule, the one of compute_bus_plan(config).
  DriveSet(std::span<can::CanBus* const> buses, const config::DrivesConfig& config, Clock& clock);
  DriveSet(std::span<can::CanBus* const> buses, const config::DrivesConfig& config, Clock& clock,
           const CycleSchedule& schedule);

  [[nodiscard]] std::size_t size() const noexcept { return count_; }

  void begin_cycle() noexcept;
  // Each bus waits until its deadline from the schedule.
  [[nodiscard]] CollectResult collect_feedback() noexcept;
  [[nodiscard]] SendResult send_commands(std::span<const double> torques_Nm,
                                         std::span<const std::uint16_t> controlwords) noexcept;
  // With the controlwords of the CiA 402 proxies.
  [[nodiscard]] SendResult send_commands(std::span<const double> torques_Nm) noexcept;

  [[nodiscard]] std::span<const DriveFeedback> feedback() const noexcept {
    return {feedback_.data(), count_};
  }
  [[nodiscard]] const DriveFeedback& feedback(std::size_t drive) const noexcept {
    return feedback_[drive];
  }
  // This cycle's controlwords (updated by collect_feedback from the latest statusword).
  [[nodiscard]] std::span<const std::uint16_t> controlwords() const noexcept {
    return {controlwords_.data(), count_};
  }
  // Events since begin_cycle().
  [[nodiscard]] const EventList& events() const noexcept { return events_; }

  [[nodiscard]] EnableResult enable() noexcept;
  void disable() noexcept;
  void quick_stop() noexcept;
  // Clears the host-side faults and resets drive faults (0x80 edge); enable() again after.
  void fault_reset() noexcept;

  // Joint angle references. At the parking pose: the current counts are the configured parking
  // angles (false when a drive has sent no position yet).
  [[nodiscard]] bool reference_at_parking_pose() noexcept;
  void set_position_reference(std::size_t drive, std::int32_t counts, double angle_rad) noexcept;
  [[nodiscard]] bool positions_referenced() const noexcept;

  [[nodiscard]] bool bus_fault() const noexcept;  // a bus is off
  // The first bus that is off (its index in the plan), -1 when none.
  [[nodiscard]] int first_bus_off() const noexcept;
  // The bus's name (the plan's; valid while the bus exists).
  [[nodiscard]] std::string_view bus_name(std::size_t bus) const noexcept {
    return buses_[bus].bus->name();
  }
  [[nodiscard]] std::uint64_t cycle() const noexcept { return cycle_; }
  // The latest of the buses' deadlines of this cycle (absolute, on the clock).
  [[nodiscard]] std::chrono::nanoseconds feedback_deadline() const noexcept;
  [[nodiscard]] std::size_t bus_count() const noexcept { return bus_count_; }
  [[nodiscard]] const BusFeedbackTiming& bus_timing(std::size_t bus) const noexcept {
    return buses_[bus].timing;
  }
  // The SYNC counter of this cycle (0: none).
  [[nodiscard]] std::uint8_t sync_counter() const noexcept { return sync_counter_; }
  [[nodiscard]] const Units& units() const noexcept { return units_; }
  [[nodiscard]] std::uint64_t send_failures() const noexcept { return send_failures_; }

 private:
  struct BusSlot {
    can::CanBus* bus = nullptr;
    std::array<std::int16_t, 128> drive_of_node{};  // -1: none
    SyncProducer sync;
    bool bus_off = false;
    std::uint8_t drives = 0;
    std::uint32_t bitrate_bit_s = 1'000'000;
    std::chrono::nanoseconds sync_end{0};  // earliest end of this cycle's SYNC on the wire
    BusFeedbackTiming timing;
  };
  struct DriveSlot {
    std::uint8_t bus = 0;
    std::uint8_t node_id = 0;
    Cia402Drive proxy;
    HeartbeatConsumer heartbeat;
    std::int32_t ref_counts = 0;
    double ref_rad = 0;
    bool referenced = false;
    std::uint32_t late_since_fresh = 0;  // late TPDO1s since the last on-time one
  };
  enum class Phase : std::uint8_t { kLate, kCollect };

  void drain(std::size_t bus, Phase phase) noexcept;
  void handle_frame(std::size_t bus, const can::CanFrame& f, Phase phase,
                    std::chrono::nanoseconds arrival) noexcept;
  void take_late_feedback(std::size_t bus, std::size_t drive, std::int32_t counts,
                          std::int32_t velocity) noexcept;
  void send_host_heartbeat() noexcept;
  void handle_bus_event(std::size_t bus, const can::BusEvent& e) noexcept;
  void finish_collect() noexcept;
  [[nodiscard]] bool bus_complete(std::size_t bus) const noexcept;
  void send_on(std::size_t bus, const can::CanFrame& f) noexcept;
  void push(DriveEventKind kind, std::size_t bus, std::int16_t drive, std::uint32_t code,
            std::uint32_t detail, std::string_view text) noexcept;
  [[nodiscard]] double position_of(const DriveSlot& d, std::int32_t counts) const noexcept;

  Clock& clock_;
  Units units_;
  std::chrono::nanoseconds period_{};
  std::uint8_t sync_overflow_ = 0;
  std::uint8_t sync_counter_ = 0;
  std::array<bool, kMaxSyncCounter> host_heartbeat_slot_{};
  std::size_t slot_count_ = 1;
  bool drive_heartbeats_ = false;
  std::chrono::nanoseconds last_host_heartbeat_{0};
  bool host_heartbeat_sent_ = false;
  std::uint32_t max_missed_ = 5;
  std::uint32_t max_status_gap_ = 10;
  std::array<double, kMaxDrives> parking_rad_{};
  HeartbeatProducer host_heartbeat_;

  std::array<BusSlot, kMaxBuses> buses_{};
  std::size_t bus_count_ = 0;
  std::array<DriveSlot, kMaxDrives> drives_{};
  std::array<DriveFeedback, kMaxDrives> feedback_{};
  std::array<std::uint16_t, kMaxDrives> controlwords_{};
  std::size_t count_ = 0;

  EventList events_;
  std::uint64_t cycle_ = 0;
  std::chrono::nanoseconds cycle_start_{};
  bool heartbeats_armed_ = false;
  std::uint64_t send_failures_ = 0;
};

}  // namespace krhr::canopen
