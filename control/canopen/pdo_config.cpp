#include "control/canopen/pdo_config.hpp"

#include "control/canopen/cob_id.hpp"
#include "control/canopen/objects.hpp"
#include "control/canopen/verified_write.hpp"

namespace krhr::canopen {
namespace {
constexpr std::uint32_t kAbortNoObject = 0x0602'0000u;
constexpr std::uint32_t kAbortNoSubindex = 0x0609'0011u;

// Writes a COB-ID and reads it back, comparing only what CiA 301 lets the host decide.
void write_cob_id(SdoClient& sdo, std::uint16_t comm, std::uint32_t value,
                  const std::string& what) {
  sdo.write<std::uint32_t>(comm, od::kPdoCobId, value);
  const auto read = sdo.read<std::uint32_t>(comm, od::kPdoCobId);
  if (!cob_id_matches(value, read)) throw_mismatch(sdo, comm, od::kPdoCobId, value, read, what);
}

std::uint16_t communication_index_of(PdoDirection d, std::uint8_t number) {
  return static_cast<std::uint16_t>(
      (d == PdoDirection::kReceive ? od::kRpdoCommunication : od::kTpdoCommunication) + number - 1);
}
}  // namespace

std::uint16_t PdoConfig::communication_index() const noexcept {
  return communication_index_of(direction, number);
}

std::uint16_t PdoConfig::mapping_index() const noexcept {
  return static_cast<std::uint16_t>(communication_index() + 0x200);
}

std::size_t PdoConfig::data_bytes() const noexcept {
  std::size_t bits = 0;
  for (const PdoMapEntry& e : entries)
    bits += e.bits;
  return (bits + 7) / 8;
}

std::string PdoConfig::name() const {
  return std::string(direction == PdoDirection::kReceive ? "RPDO" : "TPDO") +
         std::to_string(number);
}

PdoConfig rpdo1_config(std::uint8_t node_id) {
  return {PdoDirection::kReceive,
          1,
          kRpdo1Base + node_id,
          1,
          {{od::kControlword, 0, 16}, {od::kTargetTorque, 0, 16}}};
}

PdoConfig tpdo1_config(std::uint8_t node_id) {
  return {PdoDirection::kTransmit,
          1,
          (kTpdo1Base + node_id) | od::kPdoCobIdNoRtr,
          1,
          {{od::kPositionActual, 0, 32}, {od::kVelocityActual, 0, 32}}};
}

PdoConfig tpdo2_config(std::uint8_t node_id, std::uint8_t every_n_sync) {
  return {PdoDirection::kTransmit,
          2,
          (kTpdo2Base + node_id) | od::kPdoCobIdNoRtr,
          every_n_sync,
          {{od::kStatusword, 0, 16}, {od::kTorqueActual, 0, 16}}};
}

void configure_pdo(SdoClient& sdo, const PdoConfig& pdo) {
  const std::string name = pdo.name();
  const std::uint16_t comm = pdo.communication_index();
  const std::uint16_t map = pdo.mapping_index();
  if (pdo.data_bytes() > 8) {
    throw ConfigMismatchError(sdo.describe(map, 0) + " (" + name + "): the mapping needs " +
                              std::to_string(pdo.data_bytes()) + " bytes, at most 8 allowed");
  }
  const auto present = sdo.read<std::uint32_t>(comm, od::kPdoCobId);
  if ((present & od::kPdoCobIdInvalid) == 0 && !cob_id_matches(present, pdo.cob_id)) {
    write_cob_id(sdo, comm, present | od::kPdoCobIdInvalid, name + " COB-ID, disabled as found");
  }
  write_cob_id(sdo, comm, pdo.cob_id | od::kPdoCobIdInvalid, name + " COB-ID, disabled");
  write_verified<std::uint8_t>(sdo, comm, od::kPdoTransmissionType, pdo.transmission_type,
                               name + " transmission type");
  if (pdo.direction == PdoDirection::kTransmit) {
    write_verified<std::uint16_t>(sdo, comm, od::kPdoInhibitTime, 0, name + " inhibit time");
  }
  write_verified<std::uint8_t>(sdo, map, 0, 0, name + " mapping count, cleared");
  for (std::size_t i = 0; i < pdo.entries.size(); ++i) {
    write_verified<std::uint32_t>(sdo, map, static_cast<std::uint8_t>(i + 1),
                                  pdo.entries[i].encoded(),
                                  name + " mapping entry " + std::to_string(i + 1));
  }
  write_verified<std::uint8_t>(sdo, map, 0, static_cast<std::uint8_t>(pdo.entries.size()),
                               name + " mapping count");
  write_cob_id(sdo, comm, pdo.cob_id, name + " COB-ID, enabled");
}

bool disable_pdo(SdoClient& sdo, PdoDirection direction, std::uint8_t number) {
  const std::uint16_t comm = communication_index_of(direction, number);
  std::uint32_t cob_id = 0;
  try {
    cob_id = sdo.read<std::uint32_t>(comm, od::kPdoCobId);
  } catch (const SdoError& e) {
    if (e.abort_code() == kAbortNoObject || e.abort_code() == kAbortNoSubindex) return false;
    throw;
  }
  if ((cob_id & od::kPdoCobIdInvalid) != 0) return true;
  const std::string name =
      std::string(direction == PdoDirection::kReceive ? "RPDO" : "TPDO") + std::to_string(number);
  write_cob_id(sdo, comm, cob_id | od::kPdoCobIdInvalid, name + " COB-ID, disabled (unused)");
  return true;
}

}  // namespace krhr::canopen
