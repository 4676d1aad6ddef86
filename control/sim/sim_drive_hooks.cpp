// SimDrive: the rules and side effects of its object dictionary (ObjectDictionaryHooks).
#include "control/sim/sim_drive.hpp"

namespace krhr::sim {
namespace {

constexpr std::uint16_t kMappingBit = 0x0200;  // 0x14xx -> 0x16xx, 0x18xx -> 0x1Axx

bool is_pdo_object(std::uint16_t index) noexcept {
  const auto in = [index](std::uint16_t first) {
    return index >= first && index < first + kPdoCount;
  };
  return in(obj::kRpdoComm) || in(obj::kRpdoMap) || in(obj::kTpdoComm) || in(obj::kTpdoMap);
}

}  // namespace

SdoAbort SimDrive::validate_pdo_object(const ObjectEntry& e, std::uint32_t value) const noexcept {
  const PdoMapping direction = e.index < obj::kTpdoComm ? PdoMapping::kRx : PdoMapping::kTx;
  const auto comm = static_cast<std::uint16_t>(e.index & ~kMappingBit);
  const std::uint32_t cob_id = od_.value(od_.find(comm, 1));
  const bool enabled = (cob_id & kPdoInvalidBit) == 0;

  if ((e.index & kMappingBit) == 0) {
    switch (e.subindex) {
      case 1:
        return check_pdo_cob_id(cob_id, value);
      case 2:
        return check_transmission_type(static_cast<std::uint8_t>(value));
      case 3:  // inhibit time: CiA 301 forbids changing it while the PDO exists
        return enabled ? SdoAbort::kInvalidValue : SdoAbort::kNone;
      default:
        return SdoAbort::kNone;
    }
  }
  // Mapping: the PDO must be disabled; entries change only while sub 0 is 0.
  if (enabled) return SdoAbort::kUnsupportedAccess;
  if (e.subindex == 0)
    return check_mapping_count(od_, e.index, direction, static_cast<std::uint8_t>(value));
  if (od_.value(od_.find(e.index, 0)) != 0) return SdoAbort::kUnsupportedAccess;
  return check_mapping_entry(od_, value, direction);
}

SdoAbort SimDrive::validate_write(EntryId id, std::uint32_t value) noexcept {
  const ObjectEntry& e = od_.entry(id);
  if (is_pdo_object(e.index)) return validate_pdo_object(e, value);
  switch (e.index) {
    case obj::kModesOfOperation:
      return is_accepted_mode(static_cast<std::int8_t>(value)) ? SdoAbort::kNone
                                                               : SdoAbort::kInvalidValue;
    case obj::kVelocityUnit:
      return is_supported_velocity_unit(value) ? SdoAbort::kNone : SdoAbort::kInvalidValue;
    default:
      return SdoAbort::kNone;
  }
}

void SimDrive::reload_pdos() noexcept {
  for (Rpdo& r : rpdos_) {
    load_pdo(od_, r.channel);
    if (!r.channel.enabled) r.latched = false;
  }
  for (Tpdo& t : tpdos_) {
    const std::uint8_t type = t.channel.transmission_type;
    load_pdo(od_, t.channel);
    if (t.channel.transmission_type != type || !t.channel.enabled) {
      t.sync_count = 0;
      t.sent_once = false;
    }
  }
}

void SimDrive::after_write(EntryId id) noexcept {
  const ObjectEntry& e = od_.entry(id);
  if (is_pdo_object(e.index)) {
    reload_pdos();
    return;
  }
  switch (e.index) {
    case obj::kErrorHistory:
      clear_error_history();  // only 0 may be written (CiA 301)
      break;
    case obj::kConsumerHeartbeat:
      heartbeat_consumer_.configure(od_.value(id));
      resolve(ErrorSource::kHeartbeatConsumer);
      break;
    case obj::kProducerHeartbeat:
      heartbeat_producer_.configure(static_cast<std::uint16_t>(od_.value(id)));
      break;
    case obj::kControlword:
      after_transition(cia402_.apply_controlword(static_cast<std::uint16_t>(od_.value(id)),
                                                 quick_stop_option(),
                                                 errors_.fault_cause_present()));
      break;
    case obj::kModesOfOperation:
    case obj::kTargetTorque:
    case obj::kMaxTorque:
      update_outputs();
      break;
    default:
      break;
  }
}

void SimDrive::before_read(EntryId id) noexcept {
  if (id == ids_.position || id == ids_.velocity) sample_feedback();
}

}  // namespace krhr::sim
