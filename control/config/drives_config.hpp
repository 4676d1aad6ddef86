#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace krhr::config {

// One CAN bus and the CANopen node ids of its drives, in joint order.
struct DriveBusConfig {
  std::string name;
  std::uint32_t bitrate_bit_s = 1'000'000;
  std::vector<std::uint8_t> nodes;
};

// The unit in which the drives report the motor rated torque 0x6076: CiA 402 says mN m; parts
// of the EPOS4 documentation read uN m. Bring-up accepts 0x6076 only when it equals
// rated_torque_mNm under this unit, and names both readings when it does not.
enum class TorqueUnit : std::uint8_t {
  kMilliNm,  // "mNm": 1 count = 1 mN m (CiA 402)
  kMicroNm,  // "uNm": 1 count = 1 uN m
};

enum class PositionReference : std::uint8_t {
  kParkingPose,  // at power-up the robot rests in the parking pose `parking_pose_rad`
  kHoming,       // the joints are homed before motion is allowed
};

// The `drives` section of the configuration file. Every key has a default, so a file without
// `drives` describes the hardware plan: three buses can0..can2 (one per leg), nodes 1..3 on
// each (joints 1..3 of that leg), 1 kHz. Drives are numbered in listing order (bus by bus),
// which is the joint order th_11, th_12, th_13, th_21, ...
struct DrivesConfig {
  double rate_hz = 1000.0;
  std::vector<DriveBusConfig> buses = default_buses();
  int tpdo2_every = 5;              // TPDO2 (statusword, torque) every Nth SYNC
  int max_missed_cycles = 5;        // a missing TPDO1 holds the last feedback this long, then fault
  int heartbeat_ms = 10;            // producer time of the drives (0x1017) and of the host
  int heartbeat_loss_periods = 2;   // a heartbeat is lost after this many silent periods
  std::uint8_t host_node_id = 127;  // the host's heartbeat COB-ID 0x700 + id (drives consume it)
  std::uint32_t rated_torque_mNm =
      513;  // the motor's rated torque, the per-mille base (EC 90 flat)
  TorqueUnit rated_torque_unit = TorqueUnit::kMilliNm;  // how 0x6076 counts
  std::int32_t counts_per_turn = 16384;                 // quadrature included
  double feedback_wait_fraction = 0.4;  // wait for TPDOs at most this part of the period
  int sdo_timeout_ms = 200;
  int boot_timeout_ms = 2000;                // NMT reset -> boot-up of every node
  int mode_timeout_ms = 500;                 // 0x6060 written -> 0x6061 must show it
  std::int16_t abort_connection_option = 3;  // 0x6007: host heartbeat lost -> quick stop
  std::int16_t quick_stop_option = 2;        // 0x605A: quick stop ramp, then switch on disabled
  PositionReference position_reference = PositionReference::kParkingPose;
  std::vector<double> parking_pose_rad = default_parking_pose_rad();

  [[nodiscard]] std::size_t drive_count() const noexcept;
  // 0x6076 as the drives report it for rated_torque_mNm under rated_torque_unit.
  [[nodiscard]] std::uint64_t rated_torque_counts() const noexcept;
  [[nodiscard]] double period_s() const noexcept { return 1.0 / rate_hz; }

  [[nodiscard]] static std::vector<DriveBusConfig> default_buses();
  // The home pose of the default geometry (GEOMETRY.md section 7), the same on every leg.
  [[nodiscard]] static std::vector<double> default_parking_pose_rad();
};

[[nodiscard]] std::string_view to_string(TorqueUnit unit) noexcept;  // "mNm", "uNm"

// Allowed ranges (messages quote them).
inline constexpr double kMinRate_Hz = 250.0;
inline constexpr double kMaxRate_Hz = 4000.0;

// Parses the `drives` section of a whole configuration document (absent: all defaults).
// Throws std::runtime_error naming the source, the key, the value and what is allowed;
// unknown keys are refused too (a typo must not silently become a default).
[[nodiscard]] DrivesConfig parse_drives_config(const nlohmann::json& document,
                                               std::string_view source_name);
[[nodiscard]] DrivesConfig load_drives_config(const std::filesystem::path& path);

// Re-checks a configuration built or changed in code (e.g. a --rate override).
void validate_drives_config(const DrivesConfig& config, std::string_view source_name);

}  // namespace krhr::config
