#include "control/sim/sim_drive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <stdexcept>

namespace krhr::sim {
namespace {

constexpr std::uint32_t kSyncCobId = 0x080;
constexpr std::uint32_t kEmcyBase = 0x080;
constexpr std::uint32_t kSdoRxBase = 0x600;
constexpr std::uint32_t kSdoTxBase = 0x580;
constexpr std::uint32_t kHeartbeatBase = 0x700;

constexpr std::uint16_t kStatusRemote = 0x0200;
constexpr std::uint16_t kStatusWarning = 0x0080;
constexpr std::uint16_t kStatusInternalLimit = 0x0800;
constexpr std::uint16_t kStatusFollowsCommand = 0x1000;  // cst: drive follows target torque

const SimDriveConfig& validated(const SimDriveConfig& config) {
  validate(config);
  return config;
}

}  // namespace

SimDrive::SimDrive(const SimDriveConfig& config)
    : config_(validated(config)),
      od_(sim_drive_objects(config_)),
      sdo_(od_),
      encoder_(config_.counts_per_turn, config_.encoder_offset_counts),
      noise_(config_.velocity_noise_rad_s, config_.noise_seed),
      position_rad_(config_.power_up_position_rad) {
  ids_ = Ids{
      od_.require(obj::kErrorRegister, 0),     od_.require(obj::kConsumerHeartbeat, 1),
      od_.require(obj::kProducerHeartbeat, 0), od_.require(obj::kAbortConnectionOption, 0),
      od_.require(obj::kErrorCode, 0),         od_.require(obj::kControlword, 0),
      od_.require(obj::kStatusword, 0),        od_.require(obj::kQuickStopOption, 0),
      od_.require(obj::kModesOfOperation, 0),  od_.require(obj::kModesOfOperationDisplay, 0),
      od_.require(obj::kPositionActual, 0),    od_.require(obj::kVelocityActual, 0),
      od_.require(obj::kTargetTorque, 0),      od_.require(obj::kMaxTorque, 0),
      od_.require(obj::kTorqueActual, 0),      od_.require(obj::kVelocityUnit, 0),
      od_.require(obj::kErrorHistory, 0),
  };
  for (std::uint8_t i = 0; i < kPdoCount; ++i) {
    rpdos_[i].channel.comm_index = static_cast<std::uint16_t>(obj::kRpdoComm + i);
    rpdos_[i].channel.map_index = static_cast<std::uint16_t>(obj::kRpdoMap + i);
    rpdos_[i].channel.direction = PdoMapping::kRx;
    tpdos_[i].channel.comm_index = static_cast<std::uint16_t>(obj::kTpdoComm + i);
    tpdos_[i].channel.map_index = static_cast<std::uint16_t>(obj::kTpdoMap + i);
    tpdos_[i].channel.direction = PdoMapping::kTx;
  }
  // Its own stream: switching encoder noise on leaves the velocity noise's sequence alone.
  encoder_noise_ = VelocityNoise(1.0, config_.noise_seed ^ 0x656E636F646572ull);
  sdo_.set_timeout(config_.sdo_timeout);
  od_.set_hooks(this);
  encoder_.power_up(position_rad_);
  reload_pdos();
  update_outputs();
}

SimDrive::~SimDrive() {
  disconnect();
}

void SimDrive::connect(can::VirtualBus& bus) {
  if (bus_ != nullptr) {
    throw std::logic_error("SimDrive node " + std::to_string(config_.node_id) +
                           ": connect() called while connected to '" + bus_->name() + "'");
  }
  bus.attach(*this);
  bus_ = &bus;
  powered_ = true;
  reset(true);
}

void SimDrive::disconnect() noexcept {
  if (bus_ != nullptr) bus_->detach(*this);
  bus_ = nullptr;
  powered_ = false;
  nmt_ = NmtState::kInitialising;
  cia402_.power_up();
  update_outputs();
}

// --- frames -------------------------------------------------------------------------------

void SimDrive::emit(const can::CanFrame& frame) noexcept {
  if (bus_ == nullptr || injected_[static_cast<std::size_t>(InjectedFault::kSilence)]) return;
  bus_->transmit_from_node(*this, frame);
}

void SimDrive::emit_after_sync(const can::CanFrame& frame) noexcept {
  if (bus_ == nullptr || injected_[static_cast<std::size_t>(InjectedFault::kSilence)]) return;
  bus_->transmit_from_node_at(*this, frame, bus_->now() + config_.sync_response_latency);
}

void SimDrive::send_emcy(std::uint16_t code,
                         const std::array<std::uint8_t, 5>& manufacturer) noexcept {
  // CiA 301: no EMCY while stopped (or initialising).
  if (nmt_ != NmtState::kPreOperational && nmt_ != NmtState::kOperational) return;
  emit(make_emcy_frame(kEmcyBase + config_.node_id, code, errors_.error_register(), manufacturer));
}

void SimDrive::on_frame(can::VirtualBus& bus, const can::CanFrame& frame) noexcept {
  if (!powered_ || injected_[static_cast<std::size_t>(InjectedFault::kSilence)]) return;
  if (bus_ == nullptr) bus_ = &bus;
  if (frame.rtr || nmt_ == NmtState::kInitialising) return;

  if (frame.id == kNmtCobId) {
    NmtCommand command{};
    if (decode_nmt(frame, config_.node_id, command)) handle_nmt(command);
    return;
  }
  if (heartbeat_consumer_.on_frame(frame)) {
    resolve(ErrorSource::kHeartbeatConsumer);
    return;
  }
  if (frame.id == kSyncCobId) {
    if (nmt_ == NmtState::kOperational && frame.dlc <= 1)
      handle_sync(frame.dlc == 1 ? frame.data[0] : std::uint8_t{0});
    return;
  }
  if (frame.id == kSdoRxBase + config_.node_id) {
    if (nmt_ != NmtState::kStopped) handle_sdo(frame);
    return;
  }
  if (nmt_ != NmtState::kOperational) return;
  for (Rpdo& rpdo : rpdos_) {
    if (rpdo.channel.enabled && frame.id == rpdo.channel.cob_id) {
      handle_rpdo(rpdo, frame);
      return;
    }
  }
}

void SimDrive::handle_sdo(const can::CanFrame& frame) noexcept {
  can::CanFrame response;
  if (!sdo_.handle(frame, response)) return;
  response.id = kSdoTxBase + config_.node_id;
  emit(response);
}

// --- NMT ----------------------------------------------------------------------------------

void SimDrive::reset(bool whole_node) noexcept {
  sdo_.reset();
  if (whole_node) {
    od_.restore_defaults(0x0000, 0xFFFF);
    errors_.clear();
    clear_error_history();
    cia402_.power_up();
    encoder_.power_up(position_rad_);
    quick_stop_ramp_ = false;
  } else {
    // Communication parameters; the error history 0x1003 survives (only reset node clears it).
    od_.restore_defaults(0x1000, obj::kErrorHistory - 1);
    od_.restore_defaults(obj::kErrorHistory + 1, 0x1FFF);
  }
  reload_pdos();
  heartbeat_producer_.configure(0);
  heartbeat_consumer_.configure(od_.value(ids_.consumer_heartbeat));
  // The restored 0x1016 watches nobody: no heartbeat-loss cause remains (a latched fault stays).
  errors_.resolve(ErrorSource::kHeartbeatConsumer);
  nmt_ = NmtState::kInitialising;
  boot_remaining_ = config_.boot_time;
  update_outputs();
  if (boot_remaining_.count() <= 0) finish_boot();
}

void SimDrive::finish_boot() noexcept {
  nmt_ = NmtState::kPreOperational;
  cia402_.initialisation_done();
  can::CanFrame boot_up;
  boot_up.id = kHeartbeatBase + config_.node_id;
  boot_up.dlc = 1;
  boot_up.data[0] = static_cast<std::uint8_t>(NmtState::kInitialising);
  emit(boot_up);
  heartbeat_producer_.configure(static_cast<std::uint16_t>(od_.value(ids_.producer_heartbeat)));
  // Conditions that outlive a reset are detected again.
  if (injected_[static_cast<std::size_t>(InjectedFault::kOvercurrent)] &&
      !errors_.active(ErrorSource::kOvercurrent)) {
    set_fault(InjectedFault::kOvercurrent, true);
  }
  if (generic_error_on_ && !errors_.active(ErrorSource::kGeneric)) raise_error(generic_error_);
  update_outputs();
}

void SimDrive::enter_nmt(NmtState state) noexcept {
  if (state == NmtState::kOperational && nmt_ != NmtState::kOperational) {
    for (Tpdo& t : tpdos_) {
      t.sync_count = 0;
      t.counting = false;
      t.sent_once = false;
      t.since_sent = std::chrono::nanoseconds{0};
    }
  }
  if (state != NmtState::kOperational) {
    for (Rpdo& r : rpdos_)
      r.latched = false;
  }
  if (state == NmtState::kStopped) sdo_.reset();
  nmt_ = state;
}

void SimDrive::handle_nmt(NmtCommand command) noexcept {
  switch (command) {
    case NmtCommand::kStart:
      enter_nmt(NmtState::kOperational);
      break;
    case NmtCommand::kStop:
      enter_nmt(NmtState::kStopped);
      break;
    case NmtCommand::kEnterPreOperational:
      enter_nmt(NmtState::kPreOperational);
      break;
    case NmtCommand::kResetNode:
      reset(true);
      break;
    case NmtCommand::kResetCommunication:
      reset(false);
      break;
  }
}

// --- PDOs ---------------------------------------------------------------------------------

void SimDrive::send_tpdo(Tpdo& tpdo, const std::array<std::uint8_t, kMaxPdoBytes>& payload,
                         std::uint8_t length, bool synchronous) noexcept {
  can::CanFrame frame;
  frame.id = tpdo.channel.cob_id;
  frame.dlc = length;
  frame.data = payload;
  if (synchronous) {
    emit_after_sync(frame);
  } else {
    emit(frame);
  }
  tpdo.last = payload;
  tpdo.sent_once = true;
  tpdo.since_sent = std::chrono::nanoseconds{0};
}

void SimDrive::handle_sync(std::uint8_t counter) noexcept {
  sample_feedback();
  std::array<std::uint8_t, kMaxPdoBytes> payload{};
  for (Tpdo& t : tpdos_) {
    const std::uint8_t type = t.channel.transmission_type;
    if (!t.channel.enabled || !is_synchronous(type)) continue;
    const std::uint8_t length = pack_pdo(od_, t.channel, payload);
    if (type == 0) {
      if (!t.sent_once || payload != t.last) send_tpdo(t, payload, length, true);
      continue;
    }
    if (!t.counting) {
      if (t.channel.sync_start != 0 && counter != 0) {
        if (counter != t.channel.sync_start) continue;
        t.counting = true;
        t.sync_count = 0;
        send_tpdo(t, payload, length, true);
        continue;
      }
      t.counting = true;
      t.sync_count = 0;
    }
    if (++t.sync_count >= type) {
      t.sync_count = 0;
      send_tpdo(t, payload, length, true);
    }
  }
  for (Rpdo& r : rpdos_) {
    if (!r.latched) continue;
    r.latched = false;
    // A refused value (e.g. an unsupported mode) keeps the old one, as on the drive.
    (void)unpack_pdo(od_, r.channel, r.data);
  }
  update_outputs();
}

void SimDrive::handle_rpdo(Rpdo& rpdo, const can::CanFrame& frame) noexcept {
  if (frame.dlc < rpdo.channel.length_bytes) {
    raise(ErrorSource::kPdo,
          DriveError{emcy_code::kPdoLength, error_register::kCommunication, {}, false});
    return;
  }
  resolve(ErrorSource::kPdo);
  if (is_synchronous(rpdo.channel.transmission_type)) {
    rpdo.data = frame.data;
    rpdo.latched = true;
    return;
  }
  (void)unpack_pdo(od_, rpdo.channel, frame.data);
  update_outputs();
}

void SimDrive::advance_event_tpdos(std::chrono::nanoseconds dt) noexcept {
  bool sampled = false;
  std::array<std::uint8_t, kMaxPdoBytes> payload{};
  for (Tpdo& t : tpdos_) {
    if (!t.channel.enabled || !is_event_driven(t.channel.transmission_type)) continue;
    t.since_sent += dt;
    if (nmt_ != NmtState::kOperational) continue;
    if (!sampled) {
      sample_feedback();
      sampled = true;
    }
    const std::uint8_t length = pack_pdo(od_, t.channel, payload);
    const auto inhibit = std::chrono::microseconds(100) * t.channel.inhibit_100us;
    const auto event_timer = std::chrono::milliseconds(t.channel.event_timer_ms);
    const bool changed = !t.sent_once || payload != t.last;
    const bool timer_due = event_timer.count() > 0 && t.since_sent >= event_timer;
    if ((changed || timer_due) && (!t.sent_once || t.since_sent >= inhibit))
      send_tpdo(t, payload, length);
  }
}

// --- time and physics ---------------------------------------------------------------------

void SimDrive::set_motor_state(double position_rad, double velocity_rad_s) noexcept {
  position_rad_ = position_rad;
  velocity_rad_s_ = velocity_rad_s;
  encoder_.set_position(position_rad);
}

double SimDrive::applied_torque_Nm() const noexcept {
  return static_cast<double>(applied_permille_) * static_cast<double>(config_.rated_torque_mNm) *
         1e-6;
}

void SimDrive::sample_feedback() noexcept {
  std::int64_t spurious = 0;
  if (encoder_noise_counts_ > 0) {
    spurious = std::llround(encoder_noise_counts_ * encoder_noise_.sample());
  }
  od_.set_value(ids_.position, static_cast<std::uint32_t>(
                                   static_cast<std::int64_t>(encoder_.counts()) + spurious));
  double measured = encoder_.stuck() ? 0.0 : velocity_rad_s_ + noise_.sample();
  if (spurious != last_noise_counts_ && since_sample_.count() > 0) {
    measured += static_cast<double>(spurious - last_noise_counts_) * 2.0 * std::numbers::pi /
                config_.counts_per_turn / (1e-9 * static_cast<double>(since_sample_.count()));
  }
  last_noise_counts_ = spurious;
  since_sample_ = std::chrono::nanoseconds{0};
  const std::int32_t v = velocity_in_unit(measured, od_.value(ids_.velocity_unit));
  od_.set_value(ids_.velocity, static_cast<std::uint32_t>(v));
}

void SimDrive::advance_time(std::chrono::nanoseconds dt) noexcept {
  if (!powered_ || dt.count() <= 0) return;
  since_sample_ += dt;
  if (nmt_ == NmtState::kInitialising) {
    boot_remaining_ -= dt;
    if (boot_remaining_.count() <= 0) finish_boot();
    return;
  }
  // Timers already running first, so that one started by an event of this step (a heartbeat
  // loss, say) begins to count from the next step.
  if (cia402_.state() == Cia402State::kFaultReactionActive) {
    fault_reaction_remaining_ -= dt;
    if (fault_reaction_remaining_.count() <= 0) after_transition(cia402_.fault_reaction_done());
  }
  if (cia402_.state() == Cia402State::kQuickStopActive && quick_stop_ramp_) {
    quick_stop_remaining_ -= dt;
    if (quick_stop_remaining_.count() <= 0) after_transition(cia402_.quick_stop_done());
  }
  const int beats = heartbeat_producer_.advance(dt);
  if (!injected_[static_cast<std::size_t>(InjectedFault::kHeartbeatLoss)]) {
    can::CanFrame heartbeat;
    heartbeat.id = kHeartbeatBase + config_.node_id;
    heartbeat.dlc = 1;
    heartbeat.data[0] = static_cast<std::uint8_t>(nmt_);
    for (int i = 0; i < beats; ++i)
      emit(heartbeat);
  }
  if (heartbeat_consumer_.advance(dt)) on_heartbeat_lost();

  can::CanFrame abort;
  if (sdo_.advance_time(dt, abort)) {
    abort.id = kSdoTxBase + config_.node_id;
    emit(abort);
  }

  update_outputs();
  advance_event_tpdos(dt);
}

// --- CiA 402 and errors -------------------------------------------------------------------

std::int16_t SimDrive::quick_stop_option() const noexcept {
  return static_cast<std::int16_t>(od_.numeric(ids_.quick_stop_option));
}

void SimDrive::after_transition(std::uint8_t transition) noexcept {
  switch (transition) {
    case 11: {
      const std::int16_t option = quick_stop_option();
      quick_stop_ramp_ = option >= 1 && option <= 4;
      quick_stop_remaining_ = config_.quick_stop_time;
      if (quick_stop_ramp_ && quick_stop_remaining_.count() <= 0)
        after_transition(cia402_.quick_stop_done());
      break;
    }
    case 13:
      fault_reaction_remaining_ = config_.fault_reaction_time;
      if (fault_reaction_remaining_.count() <= 0) after_transition(cia402_.fault_reaction_done());
      break;
    case 15:
      if (errors_.reset_faults()) {
        update_outputs();
        send_emcy(emcy_code::kNoError, {});
      }
      break;
    default:
      break;
  }
  update_outputs();
}

void SimDrive::update_outputs() noexcept {
  const auto mode = static_cast<std::int8_t>(od_.numeric(ids_.mode));
  od_.set_value(ids_.mode_display, od_.value(ids_.mode));
  const auto command = static_cast<std::int32_t>(od_.numeric(ids_.target_torque));
  std::int32_t limit = std::min<std::int32_t>(
      config_.current_limit_permille, static_cast<std::int32_t>(od_.numeric(ids_.max_torque)));
  if (torque_saturation_permille_ > 0)
    limit = std::min<std::int32_t>(limit, torque_saturation_permille_);
  const std::int32_t clamped = std::clamp(command, -limit, limit);
  const bool torque_on = powered_ && cia402_.state() == Cia402State::kOperationEnabled &&
                         mode == kModeCyclicSynchronousTorque;
  applied_permille_ = static_cast<std::int16_t>(torque_on ? clamped : 0);
  od_.set_value(ids_.torque_actual, static_cast<std::uint16_t>(applied_permille_));

  std::uint16_t sw = statusword_state_bits(cia402_.state()) | kStatusRemote;
  if (errors_.warning_active()) sw |= kStatusWarning;
  if (torque_on && clamped != command) sw |= kStatusInternalLimit;
  if (torque_on) sw |= kStatusFollowsCommand;
  od_.set_value(ids_.statusword, sw);
  od_.set_value(ids_.error_register, errors_.error_register());
  od_.set_value(ids_.error_code, errors_.error_code());
}

std::uint16_t SimDrive::statusword() const noexcept {
  return static_cast<std::uint16_t>(od_.value(ids_.statusword));
}

void SimDrive::record_error(std::uint16_t code) noexcept {
  // ids_.error_history is sub 0; subs 1..kErrorHistoryDepth follow it in the dictionary.
  for (EntryId i = kErrorHistoryDepth; i > 1; --i)
    od_.set_value(ids_.error_history + i, od_.value(ids_.error_history + i - 1));
  od_.set_value(ids_.error_history + 1, code);
  const std::uint32_t count = od_.value(ids_.error_history);
  od_.set_value(ids_.error_history, std::min<std::uint32_t>(count + 1, kErrorHistoryDepth));
}

void SimDrive::clear_error_history() noexcept {
  for (EntryId i = 0; i <= kErrorHistoryDepth; ++i)
    od_.set_value(ids_.error_history + i, 0);
}

void SimDrive::raise(ErrorSource source, const DriveError& error) noexcept {
  const bool is_new = errors_.raise(source, error);
  update_outputs();
  if (is_new) {
    record_error(error.code);
    send_emcy(error.code, error.manufacturer);
  }
  if (error.causes_fault) after_transition(cia402_.fault());
}

void SimDrive::resolve(ErrorSource source) noexcept {
  if (!errors_.resolve(source)) return;
  update_outputs();
  send_emcy(emcy_code::kNoError, {});
}

void SimDrive::on_heartbeat_lost() noexcept {
  // 0x6007: 0 no action, 1 fault, 2 disable voltage, 3 quick stop.
  const auto option = static_cast<std::int16_t>(od_.numeric(ids_.abort_connection));
  raise(ErrorSource::kHeartbeatConsumer,
        DriveError{emcy_code::kHeartbeat, error_register::kCommunication, {}, option == 1});
  if (option == 2) {
    after_transition(cia402_.apply_local(Cia402Command::kDisableVoltage, quick_stop_option()));
  } else if (option == 3) {
    after_transition(cia402_.apply_local(Cia402Command::kQuickStop, quick_stop_option()));
  }
}

// --- fault injection ----------------------------------------------------------------------

void SimDrive::set_fault(InjectedFault fault, bool on) noexcept {
  injected_[static_cast<std::size_t>(fault)] = on;
  switch (fault) {
    case InjectedFault::kOvercurrent:
      if (on) {
        raise(ErrorSource::kOvercurrent,
              DriveError{emcy_code::kOvercurrent, error_register::kCurrent, {}, true});
      } else {
        resolve(ErrorSource::kOvercurrent);
      }
      break;
    case InjectedFault::kStuckPosition:
      encoder_.set_stuck(on);
      break;
    case InjectedFault::kSilence:
    case InjectedFault::kHeartbeatLoss:
      break;
  }
}

bool SimDrive::fault_injected(InjectedFault fault) const noexcept {
  return injected_[static_cast<std::size_t>(fault)];
}

void SimDrive::raise_error(const DriveError& error) noexcept {
  generic_error_ = error;
  generic_error_on_ = true;
  raise(ErrorSource::kGeneric, error);
}

void SimDrive::set_encoder_noise(double std_dev_counts) noexcept {
  encoder_noise_counts_ = std::isfinite(std_dev_counts) && std_dev_counts > 0 ? std_dev_counts : 0;
}

void SimDrive::set_torque_saturation(std::int16_t limit_permille) noexcept {
  torque_saturation_permille_ = limit_permille > 0 ? limit_permille : std::int16_t{0};
  update_outputs();
}

void SimDrive::clear_error() noexcept {
  generic_error_on_ = false;
  resolve(ErrorSource::kGeneric);
}

}  // namespace krhr::sim
