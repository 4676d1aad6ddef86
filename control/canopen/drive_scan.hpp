#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "control/can/can_bus.hpp"
#include "control/canopen/clock.hpp"
#include "control/config/drives_config.hpp"

namespace krhr::canopen {

// One node that answered a scan, with what it says about itself. Objects it could not give are
// empty, and the reason (the SDO abort text) is in `problems`.
struct ScannedNode {
  std::size_t bus = 0;  // index in the buses given
  std::string bus_name;
  std::uint8_t node = 0;
  bool configured = false;                               // listed in the drive plan
  std::array<std::optional<std::uint32_t>, 4> identity;  // 0x1018:01..04 vendor..serial
  std::optional<std::string> device_name;                // 0x1008
  std::optional<std::string> software_version;           // 0x100A
  std::optional<std::uint32_t> supported_modes;          // 0x6502
  std::optional<std::uint32_t> rated_torque;             // 0x6076, as counted by the drive
  std::optional<std::vector<std::uint32_t>> errors;      // 0x1003, newest first
  std::vector<std::string> problems;

  // 0x6502 bit 9: cyclic synchronous torque (CiA 402).
  [[nodiscard]] bool supports_cst() const noexcept {
    return supported_modes && ((*supported_modes >> 9) & 1u) != 0;
  }
};

struct NodeAddress {
  std::size_t bus = 0;
  std::string bus_name;
  std::uint8_t node = 0;
};

struct ScanReport {
  std::vector<ScannedNode> nodes;       // every node that booted, bus by bus, by node id
  std::vector<NodeAddress> missing;     // in the plan, but no boot-up
  std::vector<NodeAddress> unexpected;  // booted, but not in the plan
  [[nodiscard]] bool complete() const noexcept { return missing.empty(); }
};

// How long a scan keeps listening for nodes the plan does not list once every planned node has
// booted (bounded by boot_timeout_ms).
inline constexpr int kScanGraceMs = 300;

// `krhr drives scan`: NMT reset communication to all nodes of every bus (`buses[i]` is
// config.buses[i]), then, for every node that sent its boot-up, the identity 0x1018, device
// name 0x1008, software version 0x100A, supported drive modes 0x6502, motor rated torque 0x6076
// and the error history 0x1003, each by SDO. Nothing is written; the nodes stay
// pre-operational.
[[nodiscard]] ScanReport scan_drives(std::span<can::CanBus* const> buses,
                                     const config::DrivesConfig& config, Clock& clock);

// The report as a table and notes, one line per string: the rated torque is shown under the
// configured unit and marked when it is not the configured motor's.
[[nodiscard]] std::vector<std::string> format_scan(const ScanReport& report,
                                                   const config::DrivesConfig& config);

}  // namespace krhr::canopen
