#include "control/controller/fault_detail.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace krhr::controller {
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

// The number after `prefix` in `s` (1..99), or 0.
int index_after(std::string_view s, std::string_view prefix) noexcept {
  if (!s.starts_with(prefix) || s.size() == prefix.size()) return 0;
  int n = 0;
  for (const char c : s.substr(prefix.size())) {
    if (c < '0' || c > '9') return n > 0 && c == '_' ? n : 0;
    n = 10 * n + (c - '0');
    if (n > 99) return 0;
  }
  return n;
}

std::size_t written(int n, std::span<char> out) noexcept {
  if (n <= 0) {
    out[0] = '\0';
    return 0;
  }
  return static_cast<std::size_t>(n) < out.size() ? static_cast<std::size_t>(n) : out.size() - 1;
}

// "motor 4 (leg 2, joint 1)": motors are numbered 1..9, three per leg.
int motor_words(int motor, char* text, std::size_t size) noexcept {
  return std::snprintf(text, size, "motor %d (leg %d, joint %d)", motor, (motor - 1) / 3 + 1,
                       (motor - 1) % 3 + 1);
}

}  // namespace

std::size_t describe_fault(FaultCode code, const FaultDetail& d, std::span<char> out) noexcept {
  if (out.empty()) return 0;
  out[0] = '\0';
  if (!d.known()) return 0;
  const std::string_view s = d.subject_view();
  char* text = out.data();
  const std::size_t size = out.size();
  char motor[40] = "";
  switch (code) {
    case FaultCode::kEstop:
      return written(
          std::snprintf(text, size, "pressed by %s", s == "viewer" ? "a viewer" : "the operator"),
          out);
    case FaultCode::kMarginStop: {
      if (s == "platform_inv_cond") {
        return written(
            std::snprintf(text, size, "platform margin %.3f, stop level %.3f", d.value, d.limit),
            out);
      }
      const int leg = index_after(s, "leg");
      const std::size_t underscore = s.find('_');
      if (leg == 0 || underscore == std::string_view::npos) break;
      const std::string_view margin = s.substr(underscore + 1);
      return written(
          std::snprintf(text, size, "leg %d margin %.*s %.3f, stop level %.3f", leg,
                        static_cast<int>(margin.size()), margin.data(), d.value, d.limit),
          out);
    }
    case FaultCode::kJointLimit: {
      if (const int leg = index_after(s, "leg"); leg > 0 && s.ends_with("_rel")) {
        return written(
            std::snprintf(text, size, "leg %d joints 2 - 3 at %.3f rad (%.1f deg), limit %.3f rad",
                          leg, d.value, d.value * kDegPerRad, d.limit),
            out);
      }
      const int m = index_after(s, "theta_");
      if (m == 0) break;
      motor_words(m, motor, sizeof motor);
      return written(
          std::snprintf(text, size, "%s at %.3f rad (%.1f deg), limit %.3f rad (%.1f deg)", motor,
                        d.value, d.value * kDegPerRad, d.limit, d.limit * kDegPerRad),
          out);
    }
    case FaultCode::kVelocityLimit: {
      const int m = index_after(s, "theta_dot_");
      if (m == 0) break;
      motor_words(m, motor, sizeof motor);
      return written(std::snprintf(text, size, "%s at %.2f rad/s, fault level %.2f rad/s", motor,
                                   d.value, d.limit),
                     out);
    }
    case FaultCode::kWorkspace:
      if (s.size() != 3 || !s.starts_with("p_")) break;
      return written(std::snprintf(text, size, "platform %c at %.1f mm, fault level %.1f mm", s[2],
                                   d.value * 1000, d.limit * 1000),
                     out);
    case FaultCode::kTrackingError: {
      const int m = index_after(s, "theta_");
      if (m == 0) break;
      motor_words(m, motor, sizeof motor);
      return written(std::snprintf(text, size, "%s off its reference by %.3f rad, limit %.3f rad",
                                   motor, d.value, d.limit),
                     out);
    }
    case FaultCode::kCollision: {
      const int m = index_after(s, "external_torque_");
      if (m == 0) break;
      motor_words(m, motor, sizeof motor);
      return written(std::snprintf(text, size, "%s external torque %.2f N m, limit %.2f N m", motor,
                                   std::abs(d.value), d.limit),
                     out);
    }
    case FaultCode::kBusFault:
      return written(std::snprintf(text, size, "%.*s is bus-off: nothing is sent or received on it",
                                   static_cast<int>(s.size()), s.data()),
                     out);
    case FaultCode::kDriveFault:
    case FaultCode::kDriveSilent: {
      const int m = index_after(s, "drive_");
      if (m == 0) break;
      if (code == FaultCode::kDriveSilent && d.emcy_code == 0) {
        return written(std::snprintf(text, size, "joint th_%d%d (motor %d): no feedback",
                                     (m - 1) / 3 + 1, (m - 1) % 3 + 1, m),
                       out);
      }
      if (d.emcy_code == 0) return written(motor_words(m, text, size), out);
      // Joints are named th_<leg><joint> in the configuration and on the drives' labels.
      return written(
          std::snprintf(text, size, "joint th_%d%d (motor %d), EMCY 0x%04X %.*s", (m - 1) / 3 + 1,
                        (m - 1) % 3 + 1, m, static_cast<unsigned>(d.emcy_code),
                        static_cast<int>(d.emcy_text.size()), d.emcy_text.data()),
          out);
    }
    default:
      break;
  }
  // A subject without words of its own: its name, value and limit.
  return written(std::snprintf(text, size, "%.*s %.4g, limit %.4g", static_cast<int>(s.size()),
                               s.data(), d.value, d.limit),
                 out);
}

}  // namespace krhr::controller
