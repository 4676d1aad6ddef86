#include "control/canopen/drive_set.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "control/can/frame_timing.hpp"
#include "control/canopen/byte_order.hpp"
#include "control/canopen/cob_id.hpp"
#include "control/canopen/emcy.hpp"

namespace krhr::canopen {
namespace {
constexpr std::int16_t kNone = -1;

constexpr std::string_view bus_event_text(can::BusEventKind k) noexcept {
  using K = can::BusEventKind;
  switch (k) {
    case K::kTxQueueFull:
      return "transmit queue full (ENOBUFS)";
    case K::kRxOverflow:
      return "receive overflow: frames lost";
    case K::kErrorWarning:
      return "error counters above the warning level";
    case K::kErrorPassive:
      return "error passive";
    case K::kBusOff:
      return "bus-off";
    case K::kBusRestarted:
      return "bus restarted after bus-off";
    case K::kProtocolError:
      return "protocol error";
    case K::kTransceiverError:
      return "transceiver error";
    case K::kNoAck:
      return "no acknowledgement: no node on the bus?";
    case K::kLostArbitration:
      return "lost arbitration";
  }
  return "bus condition";
}

constexpr std::string_view send_result_text(can::SendResult r) noexcept {
  switch (r) {
    case can::SendResult::kOk:
      return "sent";
    case can::SendResult::kTxQueueFull:
      return "frame not sent: transmit queue full";
    case can::SendResult::kBusOff:
      return "frame not sent: bus-off";
    case can::SendResult::kError:
      return "frame not sent: send error";
  }
  return "frame not sent";
}

CycleSchedule schedule_of(const config::DrivesConfig& config) {
  config::validate_drives_config(config, "DriveSet");
  return cycle_schedule(compute_bus_plan(config));
}
}  // namespace

DriveSet::DriveSet(std::span<can::CanBus* const> buses, const config::DrivesConfig& config,
                   Clock& clock)
    : DriveSet(buses, config, clock, schedule_of(config)) {}

DriveSet::DriveSet(std::span<can::CanBus* const> buses, const config::DrivesConfig& config,
                   Clock& clock, const CycleSchedule& schedule)
    : clock_(clock) {
  config::validate_drives_config(config, "DriveSet");
  if (schedule.feedback_deadline.size() != config.buses.size() ||
      schedule.host_heartbeat_slots.empty() ||
      schedule.host_heartbeat_slots.size() > host_heartbeat_slot_.size()) {
    throw std::invalid_argument("DriveSet: the cycle schedule does not match the configuration (" +
                                std::to_string(schedule.feedback_deadline.size()) +
                                " bus deadlines, " +
                                std::to_string(schedule.host_heartbeat_slots.size()) +
                                " cycle slots; expected one deadline per bus and 1..240 slots)");
  }
  if (buses.size() != config.buses.size()) {
    throw std::invalid_argument("DriveSet: " + std::to_string(buses.size()) +
                                " buses given, the configuration lists " +
                                std::to_string(config.buses.size()));
  }
  if (buses.size() > kMaxBuses || config.drive_count() > kMaxDrives) {
    throw std::invalid_argument("DriveSet: " + std::to_string(buses.size()) + " buses and " +
                                std::to_string(config.drive_count()) + " drives; at most " +
                                std::to_string(kMaxBuses) + " buses and " +
                                std::to_string(kMaxDrives) + " drives are allowed");
  }
  units_.counts_per_turn = config.counts_per_turn;
  units_.rated_torque_Nm = config.rated_torque_mNm * 1e-3;
  period_ = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(1e9 / config.rate_hz)));
  sync_overflow_ = schedule.sync_overflow;
  slot_count_ = schedule.host_heartbeat_slots.size();
  for (std::size_t i = 0; i < slot_count_; ++i)
    host_heartbeat_slot_[i] = schedule.host_heartbeat_slots[i];
  drive_heartbeats_ = schedule.drive_heartbeats;
  max_missed_ = static_cast<std::uint32_t>(config.max_missed_cycles);
  max_status_gap_ = static_cast<std::uint32_t>(config.tpdo2_every + config.max_missed_cycles);
  const auto hb_period = std::chrono::milliseconds(config.heartbeat_ms);
  host_heartbeat_ = HeartbeatProducer(config.host_node_id, hb_period);

  bus_count_ = buses.size();
  for (std::size_t b = 0; b < bus_count_; ++b) {
    if (buses[b] == nullptr)
      throw std::invalid_argument("DriveSet: bus " + std::to_string(b) + " is null");
    if (buses[b]->name() != config.buses[b].name) {
      throw std::invalid_argument("DriveSet: bus " + std::to_string(b) + " is '" +
                                  std::string(buses[b]->name()) + "', the configuration says '" +
                                  config.buses[b].name + "'");
    }
    BusSlot& slot = buses_[b];
    slot.bus = buses[b];
    slot.bitrate_bit_s = config.buses[b].bitrate_bit_s;
    slot.timing.deadline = schedule.feedback_deadline[b];
    slot.drive_of_node.fill(kNone);
    for (const std::uint8_t node : config.buses[b].nodes) {
      DriveSlot& d = drives_[count_];
      d.bus = static_cast<std::uint8_t>(b);
      d.node_id = node;
      d.heartbeat = HeartbeatConsumer(hb_period, config.heartbeat_loss_periods);
      d.ref_rad = count_ < config.parking_pose_rad.size() ? config.parking_pose_rad[count_] : 0.0;
      parking_rad_[count_] = d.ref_rad;
      slot.drive_of_node[node] = static_cast<std::int16_t>(count_);
      ++slot.drives;
      ++count_;
    }
  }
}

void DriveSet::push(DriveEventKind kind, std::size_t bus, std::int16_t drive, std::uint32_t code,
                    std::uint32_t detail, std::string_view text) noexcept {
  DriveEvent e;
  e.kind = kind;
  e.bus = static_cast<std::uint8_t>(bus);
  e.drive = drive;
  e.node_id = drive >= 0 ? drives_[static_cast<std::size_t>(drive)].node_id : 0;
  e.code = code;
  e.detail = detail;
  e.cycle = cycle_;
  e.text = text;
  events_.push(e);
}

void DriveSet::send_on(std::size_t bus, const can::CanFrame& f) noexcept {
  const can::SendResult r = buses_[bus].bus->send(f);
  if (r == can::SendResult::kOk) return;
  ++send_failures_;
  const std::int16_t drive =
      function_code(f.id) == kRpdo1Base ? buses_[bus].drive_of_node[node_of(f.id)] : kNone;
  push(DriveEventKind::kSendFailed, bus, drive, static_cast<std::uint32_t>(r), f.id,
       send_result_text(r));
}

void DriveSet::begin_cycle() noexcept {
  ++cycle_;
  events_.clear();
  cycle_start_ = clock_.now();
  if (!heartbeats_armed_) {
    if (drive_heartbeats_) {
      for (std::size_t i = 0; i < count_; ++i)
        drives_[i].heartbeat.arm(cycle_start_);
    }
    heartbeats_armed_ = true;
  }
  for (std::size_t i = 0; i < count_; ++i) {
    feedback_[i].fresh = false;
    feedback_[i].status_fresh = false;
  }
  // What arrived since the previous deadline belongs to the previous SYNC: late.
  for (std::size_t b = 0; b < bus_count_; ++b)
    drain(b, Phase::kLate);
  sync_counter_ =
      sync_overflow_ >= 2 ? static_cast<std::uint8_t>((cycle_ - 1) % sync_overflow_ + 1) : 0;
  const can::CanFrame sync = make_sync_frame(sync_counter_);
  for (std::size_t b = 0; b < bus_count_; ++b) {
    BusSlot& slot = buses_[b];
    slot.timing.last_arrival = std::chrono::nanoseconds(-1);
    slot.sync_end = cycle_start_ + can::frame_duration(sync, slot.bitrate_bit_s);
    const can::SendResult r = slot.sync.produce(*slot.bus, sync_counter_);
    if (r != can::SendResult::kOk) {
      ++send_failures_;
      push(DriveEventKind::kSendFailed, b, kNone, static_cast<std::uint32_t>(r), kSyncId,
           send_result_text(r));
    }
  }
}

std::chrono::nanoseconds DriveSet::feedback_deadline() const noexcept {
  std::chrono::nanoseconds latest{0};
  for (std::size_t b = 0; b < bus_count_; ++b)
    latest = std::max(latest, buses_[b].timing.deadline);
  return cycle_start_ + latest;
}

// In the cycle slots the plan keeps for it (the compute window of cycles without TPDO2), once
// a heartbeat period has passed; half a period of tolerance keeps it in its slot when the
// cycle starts jitter.
void DriveSet::send_host_heartbeat() noexcept {
  if (!host_heartbeat_slot_[static_cast<std::size_t>((cycle_ - 1) % slot_count_)]) return;
  const auto period = host_heartbeat_.period();
  if (host_heartbeat_sent_ && cycle_start_ - last_host_heartbeat_ < period - period_ / 2) return;
  host_heartbeat_sent_ = true;
  last_host_heartbeat_ = cycle_start_;
  for (std::size_t b = 0; b < bus_count_; ++b)
    send_on(b, host_heartbeat_.frame());
}

bool DriveSet::bus_complete(std::size_t bus) const noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    if (drives_[i].bus == bus && !feedback_[i].fresh) return false;
  }
  return true;
}

CollectResult DriveSet::collect_feedback() noexcept {
  for (std::size_t b = 0; b < bus_count_; ++b)
    drain(b, Phase::kCollect);
  for (std::size_t b = 0; b < bus_count_; ++b) {
    const std::chrono::nanoseconds deadline = cycle_start_ + buses_[b].timing.deadline;
    while (!bus_complete(b) && !buses_[b].bus_off) {
      const std::chrono::nanoseconds now = clock_.now();
      if (now >= deadline || !buses_[b].bus->wait_readable(deadline - now)) break;
      drain(b, Phase::kCollect);
    }
  }
  // Whatever reached the other buses while one was waited on.
  for (std::size_t b = 0; b < bus_count_; ++b) {
    drain(b, Phase::kCollect);
    if (bus_complete(b)) ++buses_[b].timing.complete_cycles;
  }
  finish_collect();
  send_host_heartbeat();

  bool all_fresh = true;
  for (std::size_t i = 0; i < count_; ++i) {
    const DriveFeedback& fb = feedback_[i];
    if (fb.host_fault() || fb.drive_fault()) return CollectResult::kFault;
    all_fresh = all_fresh && fb.fresh;
  }
  return all_fresh ? CollectResult::kAllFresh : CollectResult::kHolding;
}

void DriveSet::drain(std::size_t bus, Phase phase) noexcept {
  can::CanBus& b = *buses_[bus].bus;
  can::BusEvent e;
  while (b.poll_event(e))
    handle_bus_event(bus, e);
  can::CanFrame f;
  std::chrono::nanoseconds arrival{0};
  while (b.receive_timed(f, arrival))
    handle_frame(bus, f, phase, arrival);
}

void DriveSet::take_late_feedback(std::size_t bus, std::size_t drive, std::int32_t counts,
                                  std::int32_t velocity) noexcept {
  DriveFeedback& fb = feedback_[drive];
  ++fb.late_frames;
  ++buses_[bus].timing.late_frames;
  fb.position_counts = counts;
  fb.velocity_raw = velocity;
  fb.position_rad = position_of(drives_[drive], counts);
  fb.velocity_rad_s = Units::velocity_to_rad_s(velocity);
  fb.received = true;
  ++drives_[drive].late_since_fresh;
}

void DriveSet::handle_bus_event(std::size_t bus, const can::BusEvent& e) noexcept {
  if (e.kind == can::BusEventKind::kBusOff) buses_[bus].bus_off = true;
  if (e.kind == can::BusEventKind::kBusRestarted) buses_[bus].bus_off = false;
  push(DriveEventKind::kBus, bus, kNone, static_cast<std::uint32_t>(e.kind), e.detail,
       bus_event_text(e.kind));
}

void DriveSet::handle_frame(std::size_t bus, const can::CanFrame& f, Phase phase,
                            std::chrono::nanoseconds arrival) noexcept {
  if (f.rtr || f.id > can::kMaxStandardId) return;
  const std::uint32_t fc = function_code(f.id);
  const std::uint8_t node = node_of(f.id);
  const std::int16_t drive = buses_[bus].drive_of_node[node];
  if (drive == kNone || node == 0) return;  // SYNC, NMT, other nodes' traffic
  const auto i = static_cast<std::size_t>(drive);
  DriveSlot& d = drives_[i];
  DriveFeedback& fb = feedback_[i];

  switch (fc) {
    case kTpdo1Base: {
      if (f.dlc != 8) {
        push(DriveEventKind::kMalformedFrame, bus, drive, f.id, f.dlc, "TPDO1 of the wrong length");
        return;
      }
      const auto counts = load_le<std::int32_t>(&f.data[0]);
      const auto velocity = load_le<std::int32_t>(&f.data[4]);
      // After this cycle's deadline, or on the wire before this cycle's SYNC could have ended:
      // the answer to an earlier SYNC.
      BusSlot& slot = buses_[bus];
      const bool timed = arrival != can::CanBus::kUnknownArrival;
      if (phase == Phase::kLate || (timed && arrival < slot.sync_end)) {
        take_late_feedback(bus, i, counts, velocity);
        return;
      }
      fb.position_counts = counts;
      fb.velocity_raw = velocity;
      fb.position_rad = position_of(d, fb.position_counts);
      fb.velocity_rad_s = Units::velocity_to_rad_s(fb.velocity_raw);
      fb.fresh = true;
      fb.received = true;
      const std::chrono::nanoseconds since_start = (timed ? arrival : clock_.now()) - cycle_start_;
      slot.timing.last_arrival = std::max(slot.timing.last_arrival, since_start);
      slot.timing.max_arrival = std::max(slot.timing.max_arrival, since_start);
      return;
    }
    case kTpdo2Base: {
      if (f.dlc != 4) {
        push(DriveEventKind::kMalformedFrame, bus, drive, f.id, f.dlc, "TPDO2 of the wrong length");
        return;
      }
      fb.statusword = load_le<std::uint16_t>(&f.data[0]);
      fb.torque_permille = load_le<std::int16_t>(&f.data[2]);
      fb.torque_Nm = units_.permille_to_Nm(fb.torque_permille);
      fb.status_fresh = true;
      return;
    }
    case kEmcyBase: {
      if (const auto emcy = decode_emcy(f)) {
        fb.emcy_code = emcy->error_code;
        push(DriveEventKind::kEmcy, bus, drive, emcy->error_code, emcy->error_register,
             emcy_code_text(emcy->error_code));
      } else {
        push(DriveEventKind::kMalformedFrame, bus, drive, f.id, f.dlc,
             "EMCY not of 8 bytes (CiA 301): not trusted");
      }
      return;
    }
    case kHeartbeatBase: {
      if (f.dlc < 1) {
        push(DriveEventKind::kMalformedFrame, bus, drive, f.id, f.dlc, "empty heartbeat");
        return;
      }
      const NmtState state = nmt_state_from_byte(f.data[0]);
      const NmtState previous = fb.nmt;
      if (d.heartbeat.on_heartbeat(state, clock_.now())) {
        push(DriveEventKind::kHeartbeatRestored, bus, drive, 0, 0, "heartbeat back");
      }
      fb.nmt = state;
      if (state == NmtState::kBootUp) {
        fb.rebooted = true;
        d.proxy.disable();
        push(DriveEventKind::kBootUp, bus, drive, 0, 0,
             "boot-up: the drive restarted and lost its configuration");
      } else if (state != previous) {
        push(DriveEventKind::kNmtState, bus, drive, static_cast<std::uint32_t>(state),
             static_cast<std::uint32_t>(previous), to_string(state));
      }
      return;
    }
    default:
      return;  // SDO answers, RPDOs of another master, ...
  }
}

void DriveSet::finish_collect() noexcept {
  const std::chrono::nanoseconds now = clock_.now();
  for (std::size_t i = 0; i < count_; ++i) {
    DriveSlot& d = drives_[i];
    DriveFeedback& fb = feedback_[i];
    const auto drive = static_cast<std::int16_t>(i);
    if (fb.fresh) {
      fb.missed_cycles = 0;
      d.late_since_fresh = 0;
      ++fb.fresh_cycles;
    } else {
      ++fb.missed_cycles;
      ++fb.stale_cycles;
      if (fb.missed_cycles > max_missed_ && !fb.feedback_lost) {
        fb.feedback_lost = true;
        d.proxy.disable();
        push(DriveEventKind::kFeedbackLost, d.bus, drive, fb.missed_cycles, d.late_since_fresh,
             d.late_since_fresh > 0
                 ? "feedback PDO late (after the bus plan's deadline) for more cycles than allowed"
                 : "feedback PDO missing for more cycles than allowed");
      }
    }
    fb.cycles_since_status = fb.status_fresh ? 0 : fb.cycles_since_status + 1;
    if (fb.cycles_since_status > max_status_gap_ && !fb.status_lost) {
      fb.status_lost = true;
      d.proxy.disable();
      push(DriveEventKind::kStatusLost, d.bus, drive, fb.cycles_since_status, 0,
           "statusword PDO missing for more cycles than allowed");
    }
    if (drive_heartbeats_ && d.heartbeat.check(now)) {
      fb.heartbeat_lost = true;
      d.proxy.disable();
      push(DriveEventKind::kHeartbeatLost, d.bus, drive, 0, 0, "heartbeat lost");
    }
    const Cia402State before = d.proxy.state();
    controlwords_[i] = d.proxy.next_controlword(fb.statusword);
    fb.state = d.proxy.state();
    if (fb.state != before) {
      push(DriveEventKind::kStateChange, d.bus, drive, static_cast<std::uint32_t>(fb.state),
           static_cast<std::uint32_t>(before), to_string(fb.state));
    }
  }
}

SendResult DriveSet::send_commands(std::span<const double> torques_Nm,
                                   std::span<const std::uint16_t> controlwords) noexcept {
  if (torques_Nm.size() != count_ || controlwords.size() != count_) return SendResult::kBadInput;
  const std::uint64_t failures_before = send_failures_;
  bool bad = false;
  for (std::size_t i = 0; i < count_; ++i) {
    double t = torques_Nm[i];
    if (!std::isfinite(t)) {
      t = 0.0;
      bad = true;
    }
    can::CanFrame f;
    f.id = kRpdo1Base + drives_[i].node_id;
    f.dlc = 4;
    store_le<std::uint16_t>(&f.data[0], controlwords[i]);
    store_le<std::int16_t>(&f.data[2], units_.Nm_to_permille(t));
    send_on(drives_[i].bus, f);
  }
  if (send_failures_ != failures_before) return SendResult::kSendFailed;
  return bad ? SendResult::kBadInput : SendResult::kOk;
}

SendResult DriveSet::send_commands(std::span<const double> torques_Nm) noexcept {
  return send_commands(torques_Nm, controlwords());
}

EnableResult DriveSet::enable() noexcept {
  if (!positions_referenced()) return EnableResult::kPositionsUnknown;
  for (std::size_t i = 0; i < count_; ++i) {
    if (feedback_[i].host_fault()) return EnableResult::kFaultPending;
  }
  for (std::size_t i = 0; i < count_; ++i)
    drives_[i].proxy.enable();
  return EnableResult::kOk;
}

void DriveSet::disable() noexcept {
  for (std::size_t i = 0; i < count_; ++i)
    drives_[i].proxy.disable();
}

void DriveSet::quick_stop() noexcept {
  for (std::size_t i = 0; i < count_; ++i)
    drives_[i].proxy.quick_stop();
}

void DriveSet::fault_reset() noexcept {
  const std::chrono::nanoseconds now = clock_.now();
  for (std::size_t i = 0; i < count_; ++i) {
    DriveFeedback& fb = feedback_[i];
    fb.feedback_lost = fb.status_lost = fb.heartbeat_lost = fb.rebooted = false;
    fb.missed_cycles = 0;
    fb.cycles_since_status = 0;
    if (drive_heartbeats_) drives_[i].heartbeat.arm(now);
    drives_[i].proxy.disable();
    drives_[i].proxy.fault_reset();
  }
}

double DriveSet::position_of(const DriveSlot& d, std::int32_t counts) const noexcept {
  if (!d.referenced) return units_.counts_to_rad(counts);
  // Modular difference: correct across the int32 wrap of the drive's counter.
  const auto delta = static_cast<std::int32_t>(static_cast<std::uint32_t>(counts) -
                                               static_cast<std::uint32_t>(d.ref_counts));
  return d.ref_rad + units_.counts_to_rad(delta);
}

bool DriveSet::reference_at_parking_pose() noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    if (!feedback_[i].received) return false;
  }
  for (std::size_t i = 0; i < count_; ++i) {
    set_position_reference(i, feedback_[i].position_counts, parking_rad_[i]);
  }
  return true;
}

void DriveSet::set_position_reference(std::size_t drive, std::int32_t counts,
                                      double angle_rad) noexcept {
  if (drive >= count_) return;
  DriveSlot& d = drives_[drive];
  d.ref_counts = counts;
  d.ref_rad = angle_rad;
  d.referenced = true;
  feedback_[drive].position_rad = position_of(d, feedback_[drive].position_counts);
}

bool DriveSet::positions_referenced() const noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    if (!drives_[i].referenced) return false;
  }
  return true;
}

bool DriveSet::bus_fault() const noexcept {
  return first_bus_off() >= 0;
}

int DriveSet::first_bus_off() const noexcept {
  for (std::size_t b = 0; b < bus_count_; ++b) {
    if (buses_[b].bus_off) return static_cast<int>(b);
  }
  return -1;
}

}  // namespace krhr::canopen
