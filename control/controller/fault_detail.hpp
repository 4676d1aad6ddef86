#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string_view>

#include "control/controller/fault_code.hpp"

namespace krhr::controller {

// What crossed its limit when the controller faulted: the quantity (`subject`), its value at
// the fault and the limit it crossed. The subject is the session log's column name where there
// is one, so that a review can plot it: "platform_inv_cond", "leg2_I3", "theta_4" (joint limit,
// tracking error), "theta_dot_4", "p_z"; otherwise "leg2_rel" (theta_2 - theta_3 of leg 2),
// "external_torque_4", "drive_4", or who pressed STOP ("operator", "viewer"). Fixed size,
// trivially copyable: it is published with the state.
struct FaultDetail {
  std::array<char, 24> subject{};  // NUL-terminated; empty: nothing more is known
  double value = std::numeric_limits<double>::quiet_NaN();
  double limit = std::numeric_limits<double>::quiet_NaN();
  // A drive fault's latest EMCY (0: none received) and its CiA 301 text (static storage).
  std::uint16_t emcy_code = 0;
  std::string_view emcy_text{};

  void set_subject(std::string_view s) noexcept {
    const std::size_t n = s.size() < subject.size() - 1 ? s.size() : subject.size() - 1;
    std::memcpy(subject.data(), s.data(), n);
    subject[n] = '\0';
  }
  [[nodiscard]] std::string_view subject_view() const noexcept { return subject.data(); }
  [[nodiscard]] bool known() const noexcept { return subject[0] != '\0'; }
};

// The detail in plain words for a person ("leg 2 margin I3 0.183, stop level 0.200"), written
// into `out` (NUL-terminated, cut to fit). Returns the length written; 0 when nothing is known.
// Allocation-free: the control thread uses it for the fault event's text.
std::size_t describe_fault(FaultCode code, const FaultDetail& detail, std::span<char> out) noexcept;

}  // namespace krhr::controller
