#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace krhr::sim {

// Everything that distinguishes one simulated drive (Maxon EPOS4 class with an EC 90 flat).
struct SimDriveConfig {
  std::uint8_t node_id = 1;  // 1..127

  // Identity 0x1018 (the vendor is always Maxon, 0x000000FB) and texts 0x1008 / 0x100A.
  std::uint32_t product_code = 0x61500000;  // placeholder, not a Maxon catalogue number
  std::uint32_t revision_number = 0x01000000;
  std::uint32_t serial_number = 1;
  std::string device_name = "EPOS4";
  std::string software_version = "krhr-sim";

  std::uint32_t rated_torque_mNm = 513;  // torque LSB = 1 per mille of this
  bool rated_torque_in_uNm = false;      // 0x6076 counts uN m (as parts of EPOS4 docs read it)
  // Peak torque the current limit allows, per mille of rated (2008 -> 1.030 Nm).
  std::int16_t current_limit_permille = 2008;

  // Incremental encoder: counts per motor turn (quadrature included) and the count it reports
  // at power-up (position actual = counts since power-up or reset node + offset).
  std::int32_t counts_per_turn = 16384;
  std::int32_t encoder_offset_counts = 0;
  double power_up_position_rad = 0.0;  // rotor angle when the drive powers up

  double velocity_noise_rad_s = 0.005;  // standard deviation of velocity actual; 0: none
  std::uint64_t noise_seed = 1;

  std::chrono::nanoseconds boot_time{0};  // power-up / NMT reset to boot-up message
  std::chrono::nanoseconds fault_reaction_time = std::chrono::milliseconds(1);
  std::chrono::nanoseconds quick_stop_time = std::chrono::milliseconds(10);  // options 1..4
  std::chrono::nanoseconds sdo_timeout = std::chrono::seconds(1);
};

// Throws std::invalid_argument naming the field, its value and what is allowed.
void validate(const SimDriveConfig& config);

}  // namespace krhr::sim
