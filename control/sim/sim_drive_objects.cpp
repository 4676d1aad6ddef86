#include "control/sim/sim_drive_objects.hpp"

#include <limits>

#include "control/sim/sim_drive_encoder.hpp"
#include "control/sim/sim_drive_pdo.hpp"

namespace krhr::sim {
namespace {

template <typename T>
constexpr std::int64_t lowest() {
  return std::numeric_limits<T>::min();
}
template <typename T>
constexpr std::int64_t highest() {
  return std::numeric_limits<T>::max();
}

ObjectEntry constant(std::uint16_t index, std::uint8_t sub, DataType type, std::uint32_t value) {
  return ObjectEntry{index, sub, type, Access::kConst, PdoMapping::kNone, value, 0, 0, {}};
}

ObjectEntry live(std::uint16_t index, DataType type, PdoMapping pdo = PdoMapping::kTx) {
  return ObjectEntry{index, 0, type, Access::kRo, pdo, 0, 0, 0, {}};
}

ObjectEntry writable(std::uint16_t index, std::uint8_t sub, DataType type, std::uint32_t value,
                     std::int64_t min, std::int64_t max, PdoMapping pdo = PdoMapping::kNone) {
  return ObjectEntry{index, sub, type, Access::kRw, pdo, value, min, max, {}};
}

ObjectEntry text(std::uint16_t index, const std::string& value) {
  return ObjectEntry{index, 0,    DataType::kVisibleString, Access::kConst, PdoMapping::kNone, 0, 0,
                     0,     value};
}

constexpr std::uint32_t map_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}

// `type`: transmission type at power-up; `inhibit_100us`: TPDO inhibit time at power-up.
void add_pdo(std::vector<ObjectEntry>& out, std::uint16_t comm, std::uint16_t map, bool transmit,
             std::uint32_t cob_id, std::initializer_list<std::uint32_t> mapping,
             std::uint8_t type = 1, std::uint16_t inhibit_100us = 0) {
  out.push_back(constant(comm, 0, DataType::kU8, transmit ? 5 : 2));
  out.push_back(writable(comm, 1, DataType::kU32, cob_id, 0, highest<std::uint32_t>()));
  out.push_back(writable(comm, 2, DataType::kU8, type, 0, 255));
  if (transmit) {
    out.push_back(writable(comm, 3, DataType::kU16, inhibit_100us, 0, highest<std::uint16_t>()));
    out.push_back(writable(comm, 5, DataType::kU16, 0, 0, highest<std::uint16_t>()));
  }
  out.push_back(writable(map, 0, DataType::kU8, static_cast<std::uint32_t>(mapping.size()), 0, 8));
  std::uint8_t sub = 1;
  for (std::uint32_t m : mapping)
    out.push_back(writable(map, sub++, DataType::kU32, m, 0, highest<std::uint32_t>()));
  for (; sub <= 8; ++sub)
    out.push_back(writable(map, sub, DataType::kU32, 0, 0, highest<std::uint32_t>()));
}

}  // namespace

bool is_accepted_mode(std::int8_t mode) noexcept {
  switch (mode) {
    case 0:
    case 1:
    case 3:
    case 6:
    case 8:
    case 9:
    case 10:
      return true;
    default:
      return false;
  }
}

std::vector<ObjectEntry> sim_drive_objects(const SimDriveConfig& c) {
  using D = DataType;
  const std::uint32_t id = c.node_id;
  std::vector<ObjectEntry> o;
  o.reserve(96);

  o.push_back(constant(obj::kDeviceType, 0, D::kU32, kDeviceTypeServoDrive));
  o.push_back(live(obj::kErrorRegister, D::kU8, PdoMapping::kNone));
  o.push_back(text(obj::kDeviceName, c.device_name));
  o.push_back(text(obj::kSoftwareVersion, c.software_version));
  // Manufacturer-specific (simulation only): a label the host may store, e.g. the joint.
  o.push_back(
      ObjectEntry{obj::kLabel, 0, D::kVisibleString, Access::kRw, PdoMapping::kNone, 0, 0, 0, ""});
  o.push_back(constant(obj::kConsumerHeartbeat, 0, D::kU8, 1));
  // Bits 24..31 are reserved.
  o.push_back(writable(obj::kConsumerHeartbeat, 1, D::kU32, 0, 0, 0x00FFFFFF));
  o.push_back(writable(obj::kProducerHeartbeat, 0, D::kU16, 0, 0, highest<std::uint16_t>()));
  // Pre-defined error field: sub 0 the number of errors (write 0 to clear), newest first.
  o.push_back(writable(obj::kErrorHistory, 0, D::kU8, 0, 0, 0));
  for (std::uint8_t sub = 1; sub <= kErrorHistoryDepth; ++sub)
    o.push_back(
        ObjectEntry{obj::kErrorHistory, sub, D::kU32, Access::kRo, PdoMapping::kNone, 0, 0, 0, {}});
  o.push_back(constant(obj::kIdentity, 0, D::kU8, 4));
  o.push_back(constant(obj::kIdentity, 1, D::kU32, kVendorIdMaxon));
  o.push_back(constant(obj::kIdentity, 2, D::kU32, c.product_code));
  o.push_back(constant(obj::kIdentity, 3, D::kU32, c.revision_number));
  o.push_back(constant(obj::kIdentity, 4, D::kU32, c.serial_number));

  // As on an EPOS4, all four RPDOs and four TPDOs are valid at power-up, so the host's
  // bring-up must switch off the ones it does not use. PDO 1 (and TPDO 2) start with krhr's
  // maps, so that a drive test runs without re-mapping; the others carry EPOS4-style defaults
  // (controlword with a set-point; statusword with an actual value), event-driven TPDOs with a
  // 10 ms inhibit time.
  constexpr std::uint8_t kEventDriven = 255;
  constexpr std::uint16_t kInhibit10ms = 100;
  add_pdo(o, obj::kRpdoComm, obj::kRpdoMap, false, 0x200 + id,
          {map_entry(obj::kControlword, 0, 16), map_entry(obj::kTargetTorque, 0, 16)});
  add_pdo(o, obj::kRpdoComm + 1, obj::kRpdoMap + 1, false, 0x300 + id,
          {map_entry(obj::kControlword, 0, 16), map_entry(obj::kModesOfOperation, 0, 8)},
          kEventDriven);
  add_pdo(o, obj::kRpdoComm + 2, obj::kRpdoMap + 2, false, 0x400 + id,
          {map_entry(obj::kControlword, 0, 16), map_entry(obj::kTargetPosition, 0, 32)},
          kEventDriven);
  add_pdo(o, obj::kRpdoComm + 3, obj::kRpdoMap + 3, false, 0x500 + id,
          {map_entry(obj::kControlword, 0, 16), map_entry(obj::kTargetVelocity, 0, 32)},
          kEventDriven);
  add_pdo(o, obj::kTpdoComm, obj::kTpdoMap, true, 0x180 + id,
          {map_entry(obj::kPositionActual, 0, 32), map_entry(obj::kVelocityActual, 0, 32)});
  add_pdo(o, obj::kTpdoComm + 1, obj::kTpdoMap + 1, true, 0x280 + id,
          {map_entry(obj::kStatusword, 0, 16), map_entry(obj::kTorqueActual, 0, 16)});
  add_pdo(o, obj::kTpdoComm + 2, obj::kTpdoMap + 2, true, 0x380 + id,
          {map_entry(obj::kStatusword, 0, 16), map_entry(obj::kPositionActual, 0, 32)},
          kEventDriven, kInhibit10ms);
  add_pdo(o, obj::kTpdoComm + 3, obj::kTpdoMap + 3, true, 0x480 + id,
          {map_entry(obj::kStatusword, 0, 16), map_entry(obj::kVelocityActual, 0, 32)},
          kEventDriven, kInhibit10ms);

  o.push_back(writable(obj::kAbortConnectionOption, 0, D::kI16, 1, 0, 3));
  o.push_back(live(obj::kErrorCode, D::kU16));
  o.push_back(
      writable(obj::kControlword, 0, D::kU16, 0, 0, highest<std::uint16_t>(), PdoMapping::kRx));
  o.push_back(live(obj::kStatusword, D::kU16));
  o.push_back(writable(obj::kQuickStopOption, 0, D::kI16, 2, 0, 8));
  o.push_back(writable(obj::kModesOfOperation, 0, D::kI8, 0, lowest<std::int8_t>(),
                       highest<std::int8_t>(), PdoMapping::kRx));
  o.push_back(live(obj::kModesOfOperationDisplay, D::kI8));
  o.push_back(live(obj::kPositionActual, D::kI32));
  o.push_back(live(obj::kVelocityActual, D::kI32));
  o.push_back(writable(obj::kTargetTorque, 0, D::kI16, 0, lowest<std::int16_t>(),
                       highest<std::int16_t>(), PdoMapping::kRx));
  o.push_back(writable(obj::kMaxTorque, 0, D::kU16,
                       static_cast<std::uint32_t>(c.current_limit_permille), 0,
                       highest<std::uint16_t>(), PdoMapping::kRx));
  o.push_back(writable(obj::kTargetPosition, 0, D::kI32, 0, lowest<std::int32_t>(),
                       highest<std::int32_t>(), PdoMapping::kRx));
  o.push_back(writable(obj::kTargetVelocity, 0, D::kI32, 0, lowest<std::int32_t>(),
                       highest<std::int32_t>(), PdoMapping::kRx));
  o.push_back(constant(obj::kRatedTorque, 0, D::kU32,
                       c.rated_torque_mNm * (c.rated_torque_in_uNm ? 1000u : 1u)));
  o.push_back(live(obj::kTorqueActual, D::kI16));
  o.push_back(
      writable(obj::kVelocityUnit, 0, D::kU32, kVelocityUnitRpm, 0, highest<std::uint32_t>()));
  o.push_back(constant(obj::kInterpolationPeriod, 0, D::kU8, 2));
  o.push_back(writable(obj::kInterpolationPeriod, 1, D::kU8, 1, 0, 255));
  // The index is fixed at 10^-3 s (read-only), as the EPOS4 is understood to keep it.
  o.push_back(constant(obj::kInterpolationPeriod, 2, D::kI8, static_cast<std::uint8_t>(-3)));
  // pp, pv, hm, csp, csv, cst
  o.push_back(constant(obj::kSupportedDriveModes, 0, D::kU32, 0x000003A5));
  return o;
}

}  // namespace krhr::sim
