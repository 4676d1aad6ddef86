#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/config/drives_config.hpp"

namespace krhr::canopen {

// Worst-case bus load of a drive configuration (DESIGN section 3). Each frame with n data
// bytes costs 55 + 10 n bits (stuffing included). Per cycle and bus: one SYNC (0 bytes), per
// drive one RPDO1 and one TPDO1, plus TPDO2 every Nth SYNC (1/N frame per cycle), plus the
// heartbeats of the drives and of the host amortised over their period. EMCY and SDO are
// sporadic and not counted: the 90 % ceiling leaves room for them.
inline constexpr double kMaxBusLoad = 0.90;

struct PdoFrameBytes {
  int sync = 0;
  int rpdo1 = 4;
  int tpdo1 = 8;
  int tpdo2 = 4;
  int heartbeat = 1;
};

struct BusLoad {
  std::string name;
  std::uint32_t bitrate_bit_s = 0;
  std::size_t drives = 0;
  double frames_per_cycle = 0;
  double bits_per_cycle = 0;   // worst case
  double load = 0;             // bits per second / bitrate (1.0 = 100 %)
  double max_rate_hz = 0;      // the highest rate at which this bus stays within kMaxBusLoad
  std::size_t max_drives = 0;  // the most drives this bus carries within kMaxBusLoad at rate_hz
};

struct BusPlan {
  double rate_hz = 0;
  int tpdo2_every = 1;
  int heartbeat_ms = 0;
  std::vector<BusLoad> buses;

  [[nodiscard]] bool acceptable() const noexcept;
};

// Frame sizes of the krhr PDO maps (from pdo_config).
[[nodiscard]] PdoFrameBytes krhr_pdo_frame_bytes();

[[nodiscard]] BusPlan compute_bus_plan(const config::DrivesConfig& config,
                                       const PdoFrameBytes& bytes = krhr_pdo_frame_bytes());

// The table `krhr bus-plan` prints: bus, bitrate, drives, frames/cycle, bits/cycle, load %.
[[nodiscard]] std::string format_bus_plan(const BusPlan& plan);

class BusPlanRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws BusPlanRefused for the first bus above kMaxBusLoad, naming the bus, its load and what
// would fit (the highest rate for it, or the most drives per bus at this rate).
void check_bus_plan(const BusPlan& plan);

}  // namespace krhr::canopen
