#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/can/can_bus.hpp"
#include "control/canopen/clock.hpp"
#include "control/canopen/sdo_client.hpp"
#include "control/config/drives_config.hpp"

namespace krhr::canopen {

// A node that did not boot, did not start or answered wrongly during bring-up.
class BringUpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// 0x60C2: period = value x 10^exponent s.
struct InterpolationPeriod {
  std::uint8_t value = 1;
  std::int8_t exponent = -3;
};
// The encoding of `period_s`: whole milliseconds with index -3 (1 ms -> 1 x 10^-3), else the
// smallest power of ten down to 10^-6 that fits; throws std::invalid_argument when none is
// within 0.1 % (e.g. 1/3 ms).
[[nodiscard]] InterpolationPeriod encode_interpolation_period(double period_s);
// The value that expresses `period_s` with `exponent` (1..255 within 0.1 %), or 0 when none.
[[nodiscard]] std::uint8_t interpolation_value(double period_s, std::int8_t exponent) noexcept;

// What bring-up did and found, node by node.
struct NodeBringUp {
  std::size_t bus = 0;  // index in config.buses
  std::uint8_t node = 0;
  bool booted = false;
  bool configured = false;
  bool operational = false;
  std::string summary;  // configure_drive()'s line
  std::string error;    // empty when the node came up
  [[nodiscard]] bool ok() const noexcept { return operational && error.empty(); }
};
struct BringUpReport {
  std::vector<std::string> lines;  // for the log, in order
  std::vector<NodeBringUp> nodes;  // in plan order
  [[nodiscard]] bool ok() const noexcept;
};

// Set-up of every configured drive, on any CanBus (`buses[i]` is config.buses[i]):
//   1. NMT reset communication of each node; wait (boot_timeout_ms) for every boot-up;
//   2. configure_drive() on each node, every value read back;
//   3. NMT start; wait for each node's heartbeat to report operational.
// The CiA 402 enable sequence is left to DriveSet::enable() (the controller decides).
// Throws BringUpError, SdoError or ConfigMismatchError naming bus, node, object and value.
BringUpReport bring_up(std::span<can::CanBus* const> buses, const config::DrivesConfig& config,
                       Clock& clock);

// The same steps, but a node that fails one is recorded in the report (NodeBringUp::error)
// and left out of the later steps, while the others go on: `krhr drives check`. Throws only
// for arguments that do not fit the configuration.
BringUpReport check_bring_up(std::span<can::CanBus* const> buses,
                             const config::DrivesConfig& config, Clock& clock);

// The SDO configuration of one node in pre-operational state:
//   device type 0x1000 is a CiA 402 drive; motor rated torque 0x6076 (read only: the
//   per-mille scaling depends on it) equals rated_torque_mNm in rated_torque_unit;
//   velocity unit 0x60A9 = 0.001 rpm; interpolation period 0x60C2 = the cycle
//   (configure_interpolation_period); unused PDOs disabled (RPDO2-4, TPDO3-4); RPDO1, TPDO1,
//   TPDO2 mapped (pdo_config.hpp); mode 0x6060 = 10, then 0x6061 polled until it shows 10
//   (mode_timeout_ms); abort connection option 0x6007 and quick stop option 0x605A (config;
//   defaults: host heartbeat lost -> quick stop, and a quick stop brakes on the quick-stop ramp
//   then removes torque in switch on disabled, so nothing resumes without a new enable);
//   producer heartbeat 0x1017 = heartbeat_ms; consumer 0x1016:01 = host id, heartbeat_ms x
//   heartbeat_loss_periods.
// Returns a one-line summary.
std::string configure_drive(SdoClient& sdo, const config::DrivesConfig& config);

// Reads 0x6076 and refuses a value other than rated_torque_mNm in rated_torque_unit, naming the
// value under both units (ConfigMismatchError).
void check_rated_torque(SdoClient& sdo, const config::DrivesConfig& config);

// Writes 0x60C2 for `period_s` as the drive takes it: the exponent (sub 2) is read first and
// only written when the period needs another one; a drive whose sub 2 is read-only (EPOS4:
// fixed at -3) is fine when the period fits that exponent. Refuses (ConfigMismatchError) a
// period the drive cannot express. Returns the encoding in force.
InterpolationPeriod configure_interpolation_period(SdoClient& sdo, double period_s);

}  // namespace krhr::canopen
