#pragma once

#include <cstdint>

namespace krhr::sim {

// The motor's incremental encoder. Its edges sit on a fixed grid of counts_per_turn per
// revolution (quadrature included); the counter starts at power-up, so
//   position actual = floor(theta k) - floor(theta_power_up k) + offset_counts,  k = cpr / 2 pi,
// wrapping as an int32. While stuck it reports the frozen count; the edges missed meanwhile are
// lost for good, so counting resumes from the frozen value.
class SimEncoder {
 public:
  SimEncoder(std::int32_t counts_per_turn, std::int32_t offset_counts) noexcept
      : counts_per_turn_(counts_per_turn), offset_counts_(offset_counts) {}

  // Power-up or NMT reset node: the counter restarts at the rotor's present angle.
  void power_up(double position_rad) noexcept;
  void set_position(double position_rad) noexcept { position_rad_ = position_rad; }
  void set_stuck(bool stuck) noexcept;

  [[nodiscard]] std::int32_t counts() const noexcept;
  [[nodiscard]] bool stuck() const noexcept { return stuck_; }

 private:
  [[nodiscard]] std::int64_t grid(double position_rad) const noexcept;
  [[nodiscard]] std::int64_t live_counts() const noexcept;

  std::int32_t counts_per_turn_;
  std::int32_t offset_counts_;
  double position_rad_ = 0.0;
  std::int64_t grid_at_power_up_ = 0;
  std::int64_t lost_ = 0;
  std::int64_t frozen_ = 0;
  bool stuck_ = false;
};

// Object 0x60A9 (SI unit velocity) values the drive accepts: rpm scaled by 10^0 .. 10^-3
// (0x00B44700 rpm, 0xFFB44700 0.1 rpm, 0xFEB44700 0.01 rpm, 0xFDB44700 0.001 rpm).
inline constexpr std::uint32_t kVelocityUnitRpm = 0x00B44700;
inline constexpr std::uint32_t kVelocityUnitMilliRpm = 0xFDB44700;
[[nodiscard]] bool is_supported_velocity_unit(std::uint32_t unit) noexcept;
// Velocity in the unit, rounded to nearest and saturated to int32.
[[nodiscard]] std::int32_t velocity_in_unit(double velocity_rad_s, std::uint32_t unit) noexcept;

// Gaussian measurement noise from a seeded generator (splitmix64 + Box-Muller), so a run is
// reproducible on every platform.
class VelocityNoise {
 public:
  VelocityNoise(double std_dev_rad_s, std::uint64_t seed) noexcept
      : std_dev_(std_dev_rad_s), state_(seed) {}
  [[nodiscard]] double sample() noexcept;

 private:
  [[nodiscard]] double uniform() noexcept;  // in (0, 1]
  double std_dev_;
  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace krhr::sim
