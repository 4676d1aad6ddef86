#include "control/sim/drive_faults.hpp"

namespace krhr::sim {

can::CanFrame make_emcy_frame(std::uint32_t cob_id, std::uint16_t code,
                              std::uint8_t error_register_value,
                              const std::array<std::uint8_t, 5>& manufacturer) noexcept {
  can::CanFrame frame;
  frame.id = cob_id;
  frame.dlc = 8;
  frame.data[0] = static_cast<std::uint8_t>(code & 0xFF);
  frame.data[1] = static_cast<std::uint8_t>(code >> 8);
  frame.data[2] = error_register_value;
  for (std::size_t i = 0; i < manufacturer.size(); ++i)
    frame.data[3 + i] = manufacturer[i];
  return frame;
}

bool DriveErrors::raise(ErrorSource source, const DriveError& error) noexcept {
  Slot& s = slots_[static_cast<std::size_t>(source)];
  s.cause_present = true;
  if (s.active && s.error.code == error.code) return false;
  s.error = error;
  s.active = true;
  s.sequence = ++sequence_;
  return true;
}

bool DriveErrors::resolve(ErrorSource source) noexcept {
  Slot& s = slots_[static_cast<std::size_t>(source)];
  s.cause_present = false;
  if (!s.active || s.error.causes_fault) return false;
  s.active = false;
  return true;
}

bool DriveErrors::fault_cause_present() const noexcept {
  for (const Slot& s : slots_) {
    if (s.active && s.error.causes_fault && s.cause_present) return true;
  }
  return false;
}

bool DriveErrors::reset_faults() noexcept {
  bool cleared = false;
  for (Slot& s : slots_) {
    if (s.active && s.error.causes_fault && !s.cause_present) {
      s.active = false;
      cleared = true;
    }
  }
  return cleared;
}

bool DriveErrors::active(ErrorSource source) const noexcept {
  return slots_[static_cast<std::size_t>(source)].active;
}

bool DriveErrors::fault_active() const noexcept {
  for (const Slot& s : slots_) {
    if (s.active && s.error.causes_fault) return true;
  }
  return false;
}

bool DriveErrors::warning_active() const noexcept {
  for (const Slot& s : slots_) {
    if (s.active && !s.error.causes_fault) return true;
  }
  return false;
}

std::uint8_t DriveErrors::error_register() const noexcept {
  std::uint8_t bits = 0;
  for (const Slot& s : slots_) {
    if (s.active)
      bits |= static_cast<std::uint8_t>(s.error.register_bits | error_register::kGeneric);
  }
  return bits;
}

std::uint16_t DriveErrors::error_code() const noexcept {
  const Slot* best = nullptr;
  for (const Slot& s : slots_) {
    if (!s.active) continue;
    if (best == nullptr || (s.error.causes_fault && !best->error.causes_fault) ||
        (s.error.causes_fault == best->error.causes_fault && s.sequence > best->sequence))
      best = &s;
  }
  return best == nullptr ? emcy_code::kNoError : best->error.code;
}

}  // namespace krhr::sim
