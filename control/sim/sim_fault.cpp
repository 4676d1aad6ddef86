#include "control/sim/sim_fault.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <span>
#include <stdexcept>
#include <vector>

namespace krhr::sim {
namespace {

constexpr double kMaxTime_s = 1e6;

std::vector<std::string_view> split(std::string_view text, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t at = text.find(sep, start);
    out.push_back(
        text.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start));
    if (at == std::string_view::npos) return out;
    start = at + 1;
  }
}

class Failure {
 public:
  explicit Failure(std::string_view spec) : spec_(spec) {}
  [[noreturn]] void operator()(const std::string& what) const {
    throw std::invalid_argument("sim fault '" + spec_ + "': " + what +
                                "; allowed: " + std::string(sim_fault_forms()));
  }

 private:
  std::string spec_;
};

std::string bus_list(const config::DrivesConfig& drives) {
  std::string out;
  for (const auto& b : drives.buses)
    out += (out.empty() ? "" : ", ") + b.name;
  return out;
}

std::string node_list(const config::DriveBusConfig& bus) {
  std::string out;
  for (const std::uint8_t n : bus.nodes)
    out += (out.empty() ? "" : ", ") + std::to_string(n);
  return out;
}

void set_where(SimFault& f, std::string_view bus_name) {
  char text[sizeof f.where];
  if (f.joint < 0) {
    std::snprintf(text, sizeof text, "%.*s", static_cast<int>(bus_name.size()), bus_name.data());
  } else {
    std::snprintf(text, sizeof text, "%.*s node %u (th_%d%d)", static_cast<int>(bus_name.size()),
                  bus_name.data(), static_cast<unsigned>(f.node), f.joint / 3 + 1, f.joint % 3 + 1);
  }
  std::snprintf(f.where.data(), f.where.size(), "%s", text);
}

std::size_t find_bus(std::string_view name, const config::DrivesConfig& drives,
                     const Failure& fail) {
  for (std::size_t b = 0; b < drives.buses.size(); ++b) {
    if (drives.buses[b].name == name) return b;
  }
  fail(name.empty() ? std::string("the bus is missing (buses: ") + bus_list(drives) + ")"
                    : "unknown bus '" + std::string(name) + "' (buses: " + bus_list(drives) + ")");
}

// The drive `node` on bus `b`: its index in the plan (joint order).
std::int16_t find_joint(std::size_t b, std::string_view node_text,
                        const config::DrivesConfig& drives, const Failure& fail,
                        std::uint8_t& node) {
  const auto& bus = drives.buses[b];
  unsigned value = 0;
  const auto [ptr, ec] =
      std::from_chars(node_text.data(), node_text.data() + node_text.size(), value);
  if (node_text.empty() || ec != std::errc() || ptr != node_text.data() + node_text.size()) {
    fail("the node must be a node id of " + bus.name + " (" + node_list(bus) + "), not '" +
         std::string(node_text) + "'");
  }
  std::size_t index = 0;
  for (std::size_t i = 0; i < b; ++i)
    index += drives.buses[i].nodes.size();
  for (std::size_t i = 0; i < bus.nodes.size(); ++i) {
    if (bus.nodes[i] == value) {
      node = bus.nodes[i];
      return static_cast<std::int16_t>(index + i);
    }
  }
  fail("node " + std::to_string(value) + " is not on " + bus.name + " (nodes: " + node_list(bus) +
       ")");
}

double parse_time(std::string_view text, const Failure& fail) {
  double t = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), t);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(t) ||
      t < 0 || t > kMaxTime_s) {
    fail("the time after '@' must be seconds after the start, 0 to 1e6, not '" + std::string(text) +
         "'");
  }
  return t;
}

}  // namespace

std::string_view to_string(SimFaultKind kind) noexcept {
  switch (kind) {
    case SimFaultKind::kDriveEmcy:
      return "drive";
    case SimFaultKind::kSilent:
      return "silent";
    case SimFaultKind::kBusOff:
      return "busoff";
    case SimFaultKind::kEncoderNoise:
      return "encoder_noise";
    case SimFaultKind::kTorqueSaturation:
      return "torque_saturation";
  }
  return "unknown";
}

std::string_view sim_fault_forms() noexcept {
  return "drive:<bus>:<node>:emcy[@t], silent:<bus>:<node>[@t], busoff:<bus>[@t], "
         "encoder_noise[:<bus>:<node>][@t], torque_saturation[:<bus>:<node>][@t] "
         "(t: seconds after the start; without @t: at once)";
}

SimFault parse_sim_fault(std::string_view spec, const config::DrivesConfig& drives) {
  const Failure fail(spec);
  if (spec.empty()) fail("empty");
  if (drives.buses.empty() || drives.drive_count() == 0) fail("the drive plan has no drives");
  SimFault f;
  std::string_view body = spec;
  if (const std::size_t at = spec.find('@'); at != std::string_view::npos) {
    f.at_s = parse_time(spec.substr(at + 1), fail);
    body = spec.substr(0, at);
  }
  const std::vector<std::string_view> parts = split(body, ':');
  const std::string_view kind = parts[0];
  const auto expect_parts = [&](std::size_t n, std::string_view form) {
    if (parts.size() != n) {
      fail(std::string(kind) + " takes the form " + std::string(form) + " (" +
           std::to_string(parts.size() - 1) + " field" + (parts.size() == 2 ? "" : "s") +
           " given)");
    }
  };
  if (kind == "drive") {
    expect_parts(4, "drive:<bus>:<node>:emcy[@t]");
    f.kind = SimFaultKind::kDriveEmcy;
    f.bus = static_cast<std::uint8_t>(find_bus(parts[1], drives, fail));
    f.joint = find_joint(f.bus, parts[2], drives, fail, f.node);
    if (parts[3] != "emcy") {
      fail("unknown drive fault '" + std::string(parts[3]) +
           "' (allowed: emcy, the drive's continuous overcurrent, EMCY 0x2310)");
    }
  } else if (kind == "silent") {
    expect_parts(3, "silent:<bus>:<node>[@t]");
    f.kind = SimFaultKind::kSilent;
    f.bus = static_cast<std::uint8_t>(find_bus(parts[1], drives, fail));
    f.joint = find_joint(f.bus, parts[2], drives, fail, f.node);
    f.duration_s = kSilenceDuration_s;
  } else if (kind == "busoff") {
    expect_parts(2, "busoff:<bus>[@t]");
    f.kind = SimFaultKind::kBusOff;
    f.bus = static_cast<std::uint8_t>(find_bus(parts[1], drives, fail));
    f.duration_s = kBusOffDuration_s;
  } else if (kind == "encoder_noise" || kind == "torque_saturation") {
    const bool noise = kind == "encoder_noise";
    f.kind = noise ? SimFaultKind::kEncoderNoise : SimFaultKind::kTorqueSaturation;
    f.duration_s = noise ? kEncoderNoiseDuration_s : kTorqueSaturationDuration_s;
    if (parts.size() == 1) {
      // The plan's first drive (noise) or second drive (saturation: th_12 carries the
      // platform's weight, so its sag shows; th_11 turns a leg about a vertical axis).
      const std::size_t wanted = noise || drives.drive_count() < 2 ? 0 : 1;
      std::size_t index = 0;
      for (std::size_t b = 0; b < drives.buses.size(); ++b) {
        for (const std::uint8_t n : drives.buses[b].nodes) {
          if (index == wanted) {
            f.bus = static_cast<std::uint8_t>(b);
            f.node = n;
            f.joint = static_cast<std::int16_t>(index);
          }
          ++index;
        }
      }
    } else {
      expect_parts(3, std::string(kind) + "[:<bus>:<node>][@t]");
      f.bus = static_cast<std::uint8_t>(find_bus(parts[1], drives, fail));
      f.joint = find_joint(f.bus, parts[2], drives, fail, f.node);
    }
  } else {
    fail(kind.empty() ? std::string("the kind is missing")
                      : "unknown kind '" + std::string(kind) + "'");
  }
  set_where(f, drives.buses[f.bus].name);
  return f;
}

std::size_t describe_into(const SimFault& f, std::span<char> out) noexcept {
  if (out.empty()) return 0;
  int n = 0;
  switch (f.kind) {
    case SimFaultKind::kDriveEmcy:
      n = std::snprintf(out.data(), out.size(),
                        "EMCY 0x2310 (continuous overcurrent, CiA 402 fault) on %s",
                        f.where.data());
      break;
    case SimFaultKind::kSilent:
      n = std::snprintf(out.data(), out.size(), "silence (no frame in or out) for %.1f s on %s",
                        f.duration_s, f.where.data());
      break;
    case SimFaultKind::kBusOff:
      n = std::snprintf(out.data(), out.size(), "bus-off for %.1f s on %s", f.duration_s,
                        f.where.data());
      break;
    case SimFaultKind::kEncoderNoise:
      n = std::snprintf(out.data(), out.size(), "encoder noise (%.0f counts rms) for %.1f s on %s",
                        kEncoderNoiseCounts, f.duration_s, f.where.data());
      break;
    case SimFaultKind::kTorqueSaturation:
      n = std::snprintf(out.data(), out.size(),
                        "torque saturation at %.1f %% of rated torque for %.1f s on %s",
                        kTorqueSaturationPermille * 0.1, f.duration_s, f.where.data());
      break;
  }
  if (n < 0) {
    out[0] = '\0';
    return 0;
  }
  return static_cast<std::size_t>(n) < out.size() ? static_cast<std::size_t>(n) : out.size() - 1;
}

std::string describe(const SimFault& f) {
  char text[160];
  std::string what(text, describe_into(f, text));
  if (f.at_s >= 0) {
    char at[40];
    std::snprintf(at, sizeof at, " at t = %.3f s", f.at_s);
    what += at;
  }
  return what;
}

}  // namespace krhr::sim
