#include "control/canopen/drive_scan.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "control/canopen/cob_id.hpp"
#include "control/canopen/emcy.hpp"
#include "control/canopen/nmt.hpp"
#include "control/canopen/receive_until.hpp"
#include "control/canopen/sdo_client.hpp"

namespace krhr::canopen {
namespace {

constexpr std::uint16_t kErrorHistory = 0x1003;
constexpr std::uint16_t kDeviceName = 0x1008;
constexpr std::uint16_t kSoftwareVersion = 0x100A;
constexpr std::uint16_t kIdentity = 0x1018;
constexpr std::uint16_t kRatedTorque = 0x6076;
constexpr std::uint16_t kSupportedDriveModes = 0x6502;
constexpr std::uint8_t kMaxErrorHistory = 254;

std::string text_of(const std::vector<std::uint8_t>& bytes) {
  std::string s;
  for (const std::uint8_t b : bytes) {
    if (b == 0) break;  // VISIBLE_STRING may be padded
    s.push_back(b >= 0x20 && b < 0x7F ? static_cast<char>(b) : '?');
  }
  return s;
}

// Reads one object; a failure goes to the node's problems and leaves the value empty.
template <typename Read>
auto attempt(ScannedNode& node, Read read) -> std::optional<decltype(read())> {
  try {
    return read();
  } catch (const SdoError& e) {
    node.problems.push_back(e.what());
    return std::nullopt;
  }
}

std::string hex(std::uint32_t v, int digits = 8) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, static_cast<unsigned>(v));
  return buf;
}

// When the reading is the configured motor under the other unit, say which unit to configure.
std::string unit_hint(std::uint32_t counts, const config::DrivesConfig& c) {
  if (counts == std::uint64_t{c.rated_torque_mNm} * 1000) {
    return " (set drives.rated_torque_unit to \"uNm\")";
  }
  if (counts == c.rated_torque_mNm) return " (set drives.rated_torque_unit to \"mNm\")";
  return "";
}

std::string pad(std::string s, std::size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

}  // namespace

ScanReport scan_drives(std::span<can::CanBus* const> buses, const config::DrivesConfig& config,
                       Clock& clock) {
  config::validate_drives_config(config, "drives scan");
  if (buses.size() != config.buses.size()) {
    throw std::invalid_argument("drives scan: " + std::to_string(buses.size()) +
                                " buses given, the configuration lists " +
                                std::to_string(config.buses.size()));
  }
  std::set<std::pair<std::size_t, std::uint8_t>> planned;
  for (std::size_t b = 0; b < buses.size(); ++b) {
    for (const std::uint8_t n : config.buses[b].nodes)
      planned.insert({b, n});
  }

  for (can::CanBus* bus : buses) {
    can::CanFrame stale;
    while (bus->receive(stale)) {
    }
    if (bus->send(make_nmt_frame(NmtCommand::kResetCommunication, kNmtAllNodes)) !=
        can::SendResult::kOk) {
      throw std::runtime_error(std::string(bus->name()) +
                               ": could not send NMT reset communication");
    }
  }
  std::set<std::pair<std::size_t, std::uint8_t>> booted;
  const auto start = clock.now();
  const auto deadline = start + std::chrono::milliseconds(config.boot_timeout_ms);
  std::chrono::nanoseconds all_planned_at{-1};
  receive_until(
      buses, clock, deadline,
      [&](std::size_t b, const can::CanFrame& f) {
        if (f.rtr || f.dlc != 1 || function_code(f.id) != kHeartbeatBase) return;
        const std::uint8_t node = node_of(f.id);
        if (!is_valid_node_id(node) || nmt_state_from_byte(f.data[0]) != NmtState::kBootUp) return;
        booted.insert({b, node});
      },
      [&] {
        const bool all = std::all_of(planned.begin(), planned.end(),
                                     [&](const auto& k) { return booted.count(k) != 0; });
        if (!all) return false;
        if (all_planned_at.count() < 0) all_planned_at = clock.now();
        return clock.now() - all_planned_at >= std::chrono::milliseconds(kScanGraceMs);
      });

  ScanReport report;
  for (const auto& k : planned) {
    if (booted.count(k) == 0)
      report.missing.push_back({k.first, std::string(buses[k.first]->name()), k.second});
  }
  const auto timeout = std::chrono::milliseconds(config.sdo_timeout_ms);
  for (const auto& [b, id] : booted) {
    ScannedNode n;
    n.bus = b;
    n.bus_name = std::string(buses[b]->name());
    n.node = id;
    n.configured = planned.count({b, id}) != 0;
    if (!n.configured) report.unexpected.push_back({b, n.bus_name, id});
    SdoClient sdo(*buses[b], id, clock, timeout);
    for (std::uint8_t sub = 1; sub <= 4; ++sub) {
      n.identity[sub - 1] = attempt(n, [&] { return sdo.read<std::uint32_t>(kIdentity, sub); });
    }
    n.device_name = attempt(n, [&] { return text_of(sdo.upload(kDeviceName, 0)); });
    n.software_version = attempt(n, [&] { return text_of(sdo.upload(kSoftwareVersion, 0)); });
    n.supported_modes =
        attempt(n, [&] { return sdo.read<std::uint32_t>(kSupportedDriveModes, 0); });
    n.rated_torque = attempt(n, [&] { return sdo.read<std::uint32_t>(kRatedTorque, 0); });
    n.errors = attempt(n, [&] {
      const auto count = std::min(sdo.read<std::uint8_t>(kErrorHistory, 0), kMaxErrorHistory);
      std::vector<std::uint32_t> errors;
      for (std::uint8_t sub = 1; sub <= count; ++sub)
        errors.push_back(sdo.read<std::uint32_t>(kErrorHistory, sub));
      return errors;
    });
    report.nodes.push_back(std::move(n));
  }
  return report;
}

std::vector<std::string> format_scan(const ScanReport& report, const config::DrivesConfig& c) {
  std::vector<std::string> lines;
  const auto opt_hex = [](const std::optional<std::uint32_t>& v) {
    return v ? hex(*v) : std::string("-");
  };
  std::vector<std::vector<std::string>> table = {{"bus", "node", "plan", "vendor", "product",
                                                  "revision", "serial", "device name", "software",
                                                  "CST", "0x6076", "errors"}};
  for (const ScannedNode& n : report.nodes) {
    std::string errors = "-";
    if (n.errors) errors = n.errors->empty() ? "none" : std::to_string(n.errors->size());
    table.push_back({n.bus_name, std::to_string(n.node), n.configured ? "yes" : "no",
                     opt_hex(n.identity[0]), opt_hex(n.identity[1]), opt_hex(n.identity[2]),
                     opt_hex(n.identity[3]), n.device_name.value_or("-"),
                     n.software_version.value_or("-"),
                     n.supported_modes ? (n.supports_cst() ? "yes" : "NO") : "-",
                     n.rated_torque ? std::to_string(*n.rated_torque) : "-", errors});
  }
  std::vector<std::size_t> width(table.front().size(), 0);
  for (const auto& row : table) {
    for (std::size_t i = 0; i < row.size(); ++i)
      width[i] = std::max(width[i], row[i].size());
  }
  for (const auto& row : table) {
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i)
      line += i + 1 < row.size() ? pad(row[i], width[i] + 2) : row[i];
    lines.push_back(line);
  }
  std::size_t torque_matches = 0;
  for (const ScannedNode& n : report.nodes) {
    const std::string who = "node " + std::to_string(n.node) + " on " + n.bus_name;
    if (n.supported_modes && !n.supports_cst()) {
      lines.push_back(who + ": 0x6502 = " + hex(*n.supported_modes) +
                      " lacks cyclic synchronous torque (bit 9): krhr cannot drive it");
    }
    if (n.rated_torque && n.configured) {
      if (*n.rated_torque == c.rated_torque_counts()) {
        ++torque_matches;
      } else {
        char buf[240];
        std::snprintf(buf, sizeof buf,
                      "%s: 0x6076 = %u, i.e. %g N m read as mN m (CiA 402) or %g N m read as uN m; "
                      "the configuration expects %llu (%u mN m in %s): DIFFERS, bring-up will "
                      "refuse it%s",
                      who.c_str(), static_cast<unsigned>(*n.rated_torque), *n.rated_torque * 1e-3,
                      *n.rated_torque * 1e-6,
                      static_cast<unsigned long long>(c.rated_torque_counts()),
                      static_cast<unsigned>(c.rated_torque_mNm),
                      std::string(config::to_string(c.rated_torque_unit)).c_str(),
                      unit_hint(*n.rated_torque, c).c_str());
        lines.emplace_back(buf);
      }
    }
    if (n.errors && !n.errors->empty()) {
      std::string list;
      for (const std::uint32_t e : *n.errors) {
        const auto code = static_cast<std::uint16_t>(e & 0xFFFF);
        list += (list.empty() ? "" : "; ") + hex(code, 4) + " " + std::string(emcy_code_text(code));
        if ((e >> 16) != 0) list += " (info " + hex(e >> 16, 4) + ")";
      }
      lines.push_back(who + ": error history, newest first: " + list);
    }
    for (const std::string& p : n.problems)
      lines.push_back(p);
  }
  if (torque_matches > 0) {
    lines.push_back("0x6076 = " + std::to_string(c.rated_torque_counts()) + " on " +
                    std::to_string(torque_matches) + " configured nodes: matches " +
                    std::to_string(c.rated_torque_mNm) + " mN m counted in " +
                    std::string(config::to_string(c.rated_torque_unit)));
  }
  for (const NodeAddress& m : report.missing) {
    lines.push_back("configured but silent: node " + std::to_string(m.node) + " on " + m.bus_name +
                    " (no boot-up within " + std::to_string(c.boot_timeout_ms) +
                    " ms of NMT reset communication)");
  }
  for (const NodeAddress& u : report.unexpected) {
    lines.push_back("answered but not configured: node " + std::to_string(u.node) + " on " +
                    u.bus_name);
  }
  lines.push_back(std::to_string(report.nodes.size()) + " nodes answered, " +
                  std::to_string(report.missing.size()) + " of the plan missing, " +
                  std::to_string(report.unexpected.size()) + " not in the plan");
  return lines;
}

}  // namespace krhr::canopen
