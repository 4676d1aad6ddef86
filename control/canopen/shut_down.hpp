#pragma once

#include <span>
#include <string>
#include <vector>

#include "control/can/can_bus.hpp"
#include "control/canopen/clock.hpp"
#include "control/config/drives_config.hpp"

namespace krhr::canopen {

// Hands the drives back after the cycle has stopped, so that they stay disabled, raise no
// fault and need no power cycle before the next bring-up. The caller has already ramped the
// torque down and disabled every drive (CiA 402 shutdown, confirmed by the statusword); then:
//   1. NMT enter pre-operational for every node: PDOs stop, SDO and heartbeats go on;
//   2. 0x1016:01 = 0 on every node: the drive no longer watches the host's heartbeat, so its
//      abort-connection reaction (0x6007) cannot fire when the host goes quiet;
// while the host heartbeat keeps going until the last consumer is cleared. Best effort:
// a node that does not answer is reported in the returned lines, never thrown.
std::vector<std::string> shut_down_drives(std::span<can::CanBus* const> buses,
                                          const config::DrivesConfig& config, Clock& clock);

}  // namespace krhr::canopen
