#include "control/sim/sim_drive_encoder.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace krhr::sim {

std::int64_t SimEncoder::grid(double position_rad) const noexcept {
  return static_cast<std::int64_t>(
      std::floor(position_rad * counts_per_turn_ / (2.0 * std::numbers::pi)));
}

std::int64_t SimEncoder::live_counts() const noexcept {
  return grid(position_rad_) - grid_at_power_up_ + offset_counts_ - lost_;
}

void SimEncoder::power_up(double position_rad) noexcept {
  position_rad_ = position_rad;
  grid_at_power_up_ = grid(position_rad);
  lost_ = 0;
  stuck_ = false;
}

void SimEncoder::set_stuck(bool stuck) noexcept {
  if (stuck == stuck_) return;
  if (stuck) {
    frozen_ = live_counts();
  } else {
    lost_ += live_counts() - frozen_;
  }
  stuck_ = stuck;
}

std::int32_t SimEncoder::counts() const noexcept {
  const std::int64_t c = stuck_ ? frozen_ : live_counts();
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(c));  // wraps like the drive
}

namespace {
// Decimal exponent of a supported unit (0, -1, -2, -3); false otherwise.
bool unit_exponent(std::uint32_t unit, int& exponent) noexcept {
  if ((unit & 0x00FFFFFFu) != (kVelocityUnitRpm & 0x00FFFFFFu)) return false;
  const auto prefix = static_cast<std::int8_t>(unit >> 24);
  if (prefix > 0 || prefix < -3) return false;
  exponent = prefix;
  return true;
}
}  // namespace

bool is_supported_velocity_unit(std::uint32_t unit) noexcept {
  int exponent = 0;
  return unit_exponent(unit, exponent);
}

std::int32_t velocity_in_unit(double velocity_rad_s, std::uint32_t unit) noexcept {
  int exponent = 0;
  if (!unit_exponent(unit, exponent)) exponent = 0;
  const double rpm = velocity_rad_s * 60.0 / (2.0 * std::numbers::pi);
  const double v = std::round(rpm * std::pow(10.0, -exponent));
  constexpr double kMax = std::numeric_limits<std::int32_t>::max();
  constexpr double kMin = std::numeric_limits<std::int32_t>::min();
  if (std::isnan(v)) return 0;
  if (v >= kMax) return std::numeric_limits<std::int32_t>::max();
  if (v <= kMin) return std::numeric_limits<std::int32_t>::min();
  return static_cast<std::int32_t>(v);
}

double VelocityNoise::uniform() noexcept {
  state_ += 0x9E3779B97F4A7C15ull;
  std::uint64_t z = state_;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return (static_cast<double>(z >> 11) + 1.0) * 0x1.0p-53;
}

double VelocityNoise::sample() noexcept {
  if (std_dev_ <= 0.0) return 0.0;
  if (has_spare_) {
    has_spare_ = false;
    return std_dev_ * spare_;
  }
  const double r = std::sqrt(-2.0 * std::log(uniform()));
  const double phi = 2.0 * std::numbers::pi * uniform();
  spare_ = r * std::sin(phi);
  has_spare_ = true;
  return std_dev_ * r * std::cos(phi);
}

}  // namespace krhr::sim
