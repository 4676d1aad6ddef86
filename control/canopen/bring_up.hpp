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
// The encoding of `period_s` with the smallest power of ten that fits (1 ms -> 1 x 10^-3);
// throws std::invalid_argument when none is within
// 0.1 % (e.g. 1/3 ms).
[[nodiscard]] InterpolationPeriod encode_interpolation_period(double period_s);

// What bring-up did, one line per step and node, for the log.
struct BringUpReport {
  std::vector<std::string> lines;
};

// Set-up of every configured drive, on any CanBus (`buses[i]` is config.buses[i]):
//   1. NMT reset communication of each node; wait (boot_timeout_ms) for every boot-up;
//   2. configure_drive() on each node, every value read back;
//   3. NMT start; wait for each node's heartbeat to report operational.
// The CiA 402 enable sequence is left to DriveSet::enable() (the controller decides).
// Throws BringUpError, SdoError or ConfigMismatchError naming bus, node, object and value.
BringUpReport bring_up(std::span<can::CanBus* const> buses, const config::DrivesConfig& config,
                       Clock& clock);

// The SDO configuration of one node in pre-operational state:
//   device type 0x1000 is a CiA 402 drive; rated torque 0x6076 equals rated_torque_mNm
//   (read only: the per-mille scaling depends on it); velocity unit 0x60A9 = 0.001 rpm;
//   interpolation period 0x60C2 = the cycle; unused PDOs disabled (RPDO2-4, TPDO3-4);
//   RPDO1, TPDO1, TPDO2 mapped (pdo_config.hpp); mode 0x6060 = 10 confirmed by 0x6061;
//   abort connection option 0x6007 and quick stop option 0x605A (config; defaults: host
//   heartbeat lost -> quick stop, and a quick stop brakes on the quick-stop ramp then removes
//   torque in switch on disabled, so nothing resumes without a new enable);
//   producer heartbeat 0x1017 = heartbeat_ms; consumer 0x1016:01 = host id, heartbeat_ms x
//   heartbeat_loss_periods.
// Returns a one-line summary.
std::string configure_drive(SdoClient& sdo, const config::DrivesConfig& config);

}  // namespace krhr::canopen
