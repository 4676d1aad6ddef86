#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "control/can/can_bus.hpp"
#include "control/canopen/bring_up.hpp"
#include "control/canopen/cia402_state.hpp"
#include "control/canopen/clock.hpp"
#include "control/config/drives_config.hpp"

namespace krhr::canopen {

// What `krhr drives check` found for one drive of the plan.
struct CheckedDrive {
  NodeBringUp bring_up;
  std::string bus_name;
  // The cyclic part (nodes that came up): SYNC only, no RPDO, so no power stage is enabled.
  std::uint64_t cycles = 0;
  std::uint64_t fresh = 0;           // cycles whose TPDO1 arrived before the deadline
  std::uint64_t late = 0;            // TPDO1 that came after it
  std::uint64_t status_updates = 0;  // TPDO2 received
  std::uint64_t malformed = 0;       // PDOs or EMCYs of the wrong length
  Cia402State state = Cia402State::kUnknown;
  std::uint16_t emcy_code = 0;  // last EMCY, 0 none
  bool heartbeat_lost = false;
  std::vector<std::string> problems;  // empty: ready
  [[nodiscard]] bool ready() const noexcept { return problems.empty(); }
};

struct CheckReport {
  std::vector<CheckedDrive> drives;  // plan order
  std::vector<std::string> lines;    // bring-up, events and shutdown, in order
  [[nodiscard]] bool ready() const noexcept;
};

// Waits until `t` on the check's clock (the binary sleeps; tests move their clock).
using WaitUntil = std::function<void(std::chrono::nanoseconds t)>;

// `krhr drives check`: the whole bring-up (check_bring_up: every value written is read back,
// PDO maps included) and `cycles` periods of the cyclic exchange as the station runs it (SYNC,
// host heartbeat, TPDO1/TPDO2 read, EMCY and heartbeat watched) but with no RPDO at all, so the
// drives stay disabled; then the drives are handed back (shut_down_drives). A drive is ready
// when it came up, sent TPDO1 and TPDO2 of the right length, reports a CiA 402 state that is
// neither fault nor enabled, and kept its heartbeat.
[[nodiscard]] CheckReport check_drives(std::span<can::CanBus* const> buses,
                                       const config::DrivesConfig& config, Clock& clock,
                                       const WaitUntil& wait_until, std::uint64_t cycles);

// The report, one line per drive (ready, or what is wrong) and the figures of the exchange.
[[nodiscard]] std::vector<std::string> format_check(const CheckReport& report);

}  // namespace krhr::canopen
