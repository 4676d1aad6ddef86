#pragma once

#include <array>
#include <chrono>
#include <cstdint>

#include "control/can/can_frame.hpp"
#include "control/can/virtual_bus.hpp"
#include "control/sim/drive_faults.hpp"
#include "control/sim/object_dictionary.hpp"
#include "control/sim/sdo_server.hpp"
#include "control/sim/sim_drive_config.hpp"
#include "control/sim/sim_drive_encoder.hpp"
#include "control/sim/sim_drive_heartbeat.hpp"
#include "control/sim/sim_drive_nmt.hpp"
#include "control/sim/sim_drive_objects.hpp"
#include "control/sim/sim_drive_pdo.hpp"
#include "control/sim/sim_drive_state_machine.hpp"

namespace krhr::sim {

// A simulated Maxon EPOS4-class CANopen drive in cyclic synchronous torque mode (CiA 301 +
// CiA 402), as a node on a VirtualBus. It speaks the real drive's frames: NMT slave with
// boot-up, SDO server, heartbeat producer and consumer, EMCY, two RPDOs and two TPDOs with
// remappable contents, and the CiA 402 state machine.
//
// Timing: when a SYNC arrives (operational only) the drive samples encoder and velocity,
// applies the synchronous RPDOs received since the previous SYNC, and queues its synchronous
// TPDOs config.sync_response_latency later (they then arbitrate for the bus like any frame).
// A command sent after SYNC k therefore acts from SYNC k+1 until the next command is applied.
// A cyclic TPDO (type N) with a SYNC start value S (sub 6) and a SYNC that carries a counter
// is sent first at the SYNC whose counter is S, then every Nth SYNC (CiA 301); without either,
// at the Nth SYNC after entering operational. SDO answers, EMCY and boot-up are queued at once;
// heartbeats when their timer expires in advance_time().
// SDO writes and event-driven RPDOs (type 254/255) act at once. Heartbeats, SDO timeouts,
// fault reaction and quick stop run on the simulated time given to advance_time().
//
// Torque: applied_torque_Nm() is target torque 0x6071 (per mille of rated torque 0x6076)
// clamped to min(current limit, max torque 0x6072), and 0 unless the drive is in operation
// enabled with mode 10. Quick stop applies no braking torque (the motor coasts); a ramped
// quick stop (0x605A = 1..4) ends after config.quick_stop_time.
//
// Position actual 0x6064 = encoder counts since power-up (connect()) or NMT reset node + the
// configured encoder offset; reset communication keeps counting.
//
// After connect() nothing allocates: every frame, time step and physics call is noexcept and
// allocation-free. The drive must be disconnected or destroyed before its bus.
class SimDrive final : public can::VirtualNode, private ObjectDictionaryHooks {
 public:
  explicit SimDrive(const SimDriveConfig& config);  // throws std::invalid_argument
  ~SimDrive() override;
  SimDrive(const SimDrive&) = delete;
  SimDrive& operator=(const SimDrive&) = delete;

  // Attaches to `bus` and powers up; the boot-up message follows after config.boot_time.
  // Throws std::logic_error when already connected.
  void connect(can::VirtualBus& bus);
  // Detaches and powers down.
  void disconnect() noexcept;

  void on_frame(can::VirtualBus& bus, const can::CanFrame& frame) noexcept override;

  // Physical interface for the robot simulation.
  void set_motor_state(double position_rad, double velocity_rad_s) noexcept;
  [[nodiscard]] double applied_torque_Nm() const noexcept;
  void advance_time(std::chrono::nanoseconds dt) noexcept;

  // Fault injection.
  void set_fault(InjectedFault fault, bool on) noexcept;
  [[nodiscard]] bool fault_injected(InjectedFault fault) const noexcept;
  // A generic error (EMCY with its code, register bits and manufacturer bytes); a CiA 402
  // fault when error.causes_fault. clear_error() removes its cause (EMCY 0x0000 for a warning;
  // a fault stays until fault reset).
  void raise_error(const DriveError& error) noexcept;
  void clear_error() noexcept;
  // Electrical noise on the encoder lines: every sample of position actual carries spurious
  // counts, Gaussian with `std_dev_counts` (0: off), from a generator seeded by the node's
  // noise seed, so a run is reproducible. Velocity actual, which the drive computes from the
  // counts, sees their change over the sample period too.
  void set_encoder_noise(double std_dev_counts) noexcept;
  // The drive limits its torque to `limit_permille` of rated (a derated or misconfigured
  // drive); 0 or less: no extra limit. Statusword bit 11 (internal limit) shows it.
  void set_torque_saturation(std::int16_t limit_permille) noexcept;

  // Observation.
  [[nodiscard]] std::uint8_t node_id() const noexcept { return config_.node_id; }
  [[nodiscard]] const can::VirtualBus* bus() const noexcept { return bus_; }
  [[nodiscard]] NmtState nmt_state() const noexcept { return nmt_; }
  [[nodiscard]] Cia402State cia402_state() const noexcept { return cia402_.state(); }
  [[nodiscard]] std::uint16_t statusword() const noexcept;
  [[nodiscard]] std::int16_t applied_torque_permille() const noexcept { return applied_permille_; }
  [[nodiscard]] const ObjectDictionary& dictionary() const noexcept { return od_; }
  [[nodiscard]] const SimDriveConfig& config() const noexcept { return config_; }

 private:
  struct Tpdo {
    PdoChannel channel;
    std::uint8_t sync_count = 0;
    bool counting = false;  // cyclic: the every-Nth-SYNC count has begun
    bool sent_once = false;
    std::array<std::uint8_t, kMaxPdoBytes> last{};
    std::chrono::nanoseconds since_sent{0};
  };
  struct Rpdo {
    PdoChannel channel;
    bool latched = false;
    std::array<std::uint8_t, kMaxPdoBytes> data{};
  };
  struct Ids {
    EntryId error_register, consumer_heartbeat, producer_heartbeat, abort_connection, error_code,
        controlword, statusword, quick_stop_option, mode, mode_display, position, velocity,
        target_torque, max_torque, torque_actual, velocity_unit, error_history;
  };

  // ObjectDictionaryHooks (sim_drive_objects_hooks.cpp).
  SdoAbort validate_write(EntryId id, std::uint32_t value) noexcept override;
  void after_write(EntryId id) noexcept override;
  void before_read(EntryId id) noexcept override;
  SdoAbort validate_pdo_object(const ObjectEntry& e, std::uint32_t value) const noexcept;
  void reload_pdos() noexcept;

  void emit(const can::CanFrame& frame) noexcept;
  // Queued for transmission once the drive has processed the SYNC that triggered it.
  void emit_after_sync(const can::CanFrame& frame) noexcept;
  void send_emcy(std::uint16_t code, const std::array<std::uint8_t, 5>& manufacturer) noexcept;
  void send_tpdo(Tpdo& tpdo, const std::array<std::uint8_t, kMaxPdoBytes>& payload,
                 std::uint8_t length, bool synchronous = false) noexcept;

  void reset(bool whole_node) noexcept;
  void finish_boot() noexcept;
  void handle_nmt(NmtCommand command) noexcept;
  void enter_nmt(NmtState state) noexcept;
  // `counter`: the SYNC counter (1..overflow), 0 for a SYNC without one.
  void handle_sync(std::uint8_t counter) noexcept;
  void handle_rpdo(Rpdo& rpdo, const can::CanFrame& frame) noexcept;
  void handle_sdo(const can::CanFrame& frame) noexcept;
  void advance_event_tpdos(std::chrono::nanoseconds dt) noexcept;

  void sample_feedback() noexcept;
  void update_outputs() noexcept;
  void after_transition(std::uint8_t transition) noexcept;
  void raise(ErrorSource source, const DriveError& error) noexcept;
  void record_error(std::uint16_t code) noexcept;  // 0x1003, newest first
  void clear_error_history() noexcept;
  void resolve(ErrorSource source) noexcept;
  void on_heartbeat_lost() noexcept;
  [[nodiscard]] std::int16_t quick_stop_option() const noexcept;

  SimDriveConfig config_;
  ObjectDictionary od_;
  Ids ids_{};
  SdoServer sdo_;
  Cia402StateMachine cia402_;
  DriveErrors errors_;
  SimEncoder encoder_;
  VelocityNoise noise_;
  HeartbeatProducer heartbeat_producer_;
  HeartbeatConsumer heartbeat_consumer_;
  std::array<Rpdo, kPdoCount> rpdos_{};
  std::array<Tpdo, kPdoCount> tpdos_{};

  can::VirtualBus* bus_ = nullptr;
  bool powered_ = false;
  NmtState nmt_ = NmtState::kInitialising;
  std::chrono::nanoseconds boot_remaining_{0};
  std::chrono::nanoseconds fault_reaction_remaining_{0};
  std::chrono::nanoseconds quick_stop_remaining_{0};
  bool quick_stop_ramp_ = false;

  double position_rad_ = 0.0;
  double velocity_rad_s_ = 0.0;
  std::int16_t applied_permille_ = 0;

  std::array<bool, kInjectedFaultCount> injected_{};
  double encoder_noise_counts_ = 0;
  VelocityNoise encoder_noise_{1.0, 0};
  std::int64_t last_noise_counts_ = 0;
  std::chrono::nanoseconds since_sample_{0};
  std::int16_t torque_saturation_permille_ = 0;
  DriveError generic_error_{};
  bool generic_error_on_ = false;
};

}  // namespace krhr::sim
