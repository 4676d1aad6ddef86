#include "control/canopen/bring_up.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <utility>

#include "control/canopen/cob_id.hpp"
#include "control/canopen/emcy.hpp"
#include "control/canopen/nmt.hpp"
#include "control/canopen/objects.hpp"
#include "control/canopen/pdo_config.hpp"
#include "control/canopen/receive_until.hpp"
#include "control/canopen/units.hpp"
#include "control/canopen/verified_write.hpp"

namespace krhr::canopen {
namespace {
using std::chrono::nanoseconds;

constexpr std::uint32_t kCia402Profile = 402;

std::string node_name(const can::CanBus& bus, std::uint8_t node) {
  return "node " + std::to_string(node) + " on " + std::string(bus.name());
}

struct NodeKey {
  std::size_t bus;
  std::uint8_t node;
  auto operator<=>(const NodeKey&) const = default;
};

std::string emcy_line(const can::CanBus& bus, const Emcy& e) {
  char code[8];
  std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(e.error_code));
  return node_name(bus, e.node_id) + ": EMCY " + code + " " +
         std::string(emcy_code_text(e.error_code));
}

// EMCYs reach the log; a frame on an EMCY COB-ID that is not 8 bytes is reported, not decoded.
void note_emcy(const can::CanBus& bus, const can::CanFrame& f, BringUpReport& report) {
  if (const auto emcy = decode_emcy(f)) {
    report.lines.push_back(emcy_line(bus, *emcy));
  } else if (is_emcy_cob_id(f)) {
    report.lines.push_back(node_name(bus, node_of(f.id)) + ": EMCY of " + std::to_string(f.dlc) +
                           " bytes (CiA 301: 8), not trusted");
  }
}

std::string names_of(std::span<can::CanBus* const> buses, const std::set<NodeKey>& keys) {
  std::string names;
  for (const NodeKey& k : keys)
    names += (names.empty() ? "" : ", ") + node_name(*buses[k.bus], k.node);
  return names;
}

// Waits until every node of `expected` sent a heartbeat frame whose state satisfies `accept`;
// returns those that did not within boot_timeout_ms.
template <typename Accept>
std::set<NodeKey> wait_for_nodes(std::span<can::CanBus* const> buses,
                                 const config::DrivesConfig& config, Clock& clock,
                                 std::set<NodeKey> expected, Accept accept, BringUpReport& report) {
  const nanoseconds deadline = clock.now() + std::chrono::milliseconds(config.boot_timeout_ms);
  receive_until(
      buses, clock, deadline,
      [&](std::size_t b, const can::CanFrame& f) {
        if (f.rtr || f.dlc < 1) return;
        if (function_code(f.id) == kHeartbeatBase && accept(nmt_state_from_byte(f.data[0]))) {
          expected.erase({b, node_of(f.id)});
        } else {
          note_emcy(*buses[b], f, report);
        }
      },
      [&] { return expected.empty(); });
  return expected;
}

void check_buses(std::span<can::CanBus* const> buses, const config::DrivesConfig& config) {
  if (buses.size() != config.buses.size() || buses.empty()) {
    throw std::invalid_argument("bring-up: " + std::to_string(buses.size()) +
                                " buses given, the configuration lists " +
                                std::to_string(config.buses.size()));
  }
  for (std::size_t b = 0; b < buses.size(); ++b) {
    if (buses[b] == nullptr || buses[b]->name() != config.buses[b].name) {
      throw std::invalid_argument("bring-up: bus " + std::to_string(b) + " must be '" +
                                  config.buses[b].name + "'");
    }
  }
}
}  // namespace

std::uint8_t interpolation_value(double period_s, std::int8_t exponent) noexcept {
  const double unit = std::pow(10.0, exponent);
  const double v = std::round(period_s / unit);
  if (!(v >= 1 && v <= 255)) return 0;
  return std::abs(v * unit - period_s) <= 1e-3 * period_s ? static_cast<std::uint8_t>(v) : 0;
}

InterpolationPeriod encode_interpolation_period(double period_s) {
  for (int e = -3; e >= -6; --e) {
    const auto exponent = static_cast<std::int8_t>(e);
    if (const std::uint8_t v = interpolation_value(period_s, exponent); v != 0) {
      return {v, exponent};
    }
  }
  throw std::invalid_argument("interpolation period " + std::to_string(period_s) +
                              " s cannot be encoded in 0x60C2 (value 1..255 x 10^-3..10^-6 s, "
                              "within 0.1 %)");
}

InterpolationPeriod configure_interpolation_period(SdoClient& sdo, double period_s) {
  InterpolationPeriod wanted{};
  try {
    wanted = encode_interpolation_period(period_s);
  } catch (const std::invalid_argument& e) {
    throw ConfigMismatchError(sdo.describe(od::kInterpolationTimePeriod, 1) + ": " + e.what());
  }
  const auto exponent = sdo.read<std::int8_t>(od::kInterpolationTimePeriod, 2);
  InterpolationPeriod in_force = wanted;
  if (exponent != wanted.exponent) {
    try {
      write_verified<std::int8_t>(sdo, od::kInterpolationTimePeriod, 2, wanted.exponent,
                                  "interpolation period index");
    } catch (const SdoError& e) {
      // The drive keeps its index (EPOS4: -3, read-only): fine if the period fits it.
      const std::uint8_t value = interpolation_value(period_s, exponent);
      if (value == 0) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "the period %g s needs index %d, the drive keeps index %d and %g s "
                      "cannot be expressed with it",
                      period_s, int{wanted.exponent}, int{exponent}, period_s);
        throw ConfigMismatchError(sdo.describe(od::kInterpolationTimePeriod, 2) + ": " + buf +
                                  " (" + e.what() +
                                  "); choose a rate whose period is a whole "
                                  "multiple of 10^" +
                                  std::to_string(int{exponent}) + " s; configuration refused");
      }
      in_force = {value, exponent};
    }
  }
  write_verified<std::uint8_t>(sdo, od::kInterpolationTimePeriod, 1, in_force.value,
                               "interpolation period value");
  return in_force;
}

void check_rated_torque(SdoClient& sdo, const config::DrivesConfig& c) {
  const auto counts = sdo.read<std::uint32_t>(od::kRatedTorque, 0);
  if (counts == c.rated_torque_counts()) return;
  const double as_milli = counts * 1e-3;
  const double as_micro = counts * 1e-6;
  const double configured = c.rated_torque_mNm * 1e-3;
  std::string hint = "check drives.rated_torque_mNm against the motor's data";
  if (counts == std::uint64_t{c.rated_torque_mNm}) {
    hint = "set drives.rated_torque_unit to \"mNm\"";
  } else if (counts == std::uint64_t{c.rated_torque_mNm} * 1000) {
    hint = "set drives.rated_torque_unit to \"uNm\"";
  }
  char buf[320];
  std::snprintf(buf, sizeof buf,
                " (motor rated torque): the drive reports %u, that is %g N m read as mN m "
                "(CiA 402) or %g N m read as uN m; the configuration expects %g N m "
                "(drives.rated_torque_mNm = %u) counted in %s, i.e. %llu; %s; configuration "
                "refused",
                static_cast<unsigned>(counts), as_milli, as_micro, configured,
                static_cast<unsigned>(c.rated_torque_mNm),
                std::string(config::to_string(c.rated_torque_unit)).c_str(),
                static_cast<unsigned long long>(c.rated_torque_counts()), hint.c_str());
  throw ConfigMismatchError(sdo.describe(od::kRatedTorque, 0) + buf);
}

namespace {

// 0x6061 follows 0x6060 when the drive has switched: poll it, do not trust one read.
void await_mode(SdoClient& sdo, Clock& clock, std::int8_t mode, int timeout_ms) {
  const nanoseconds deadline = clock.now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const auto shown = sdo.read<std::int8_t>(od::kModesOfOperationDisplay, 0);
    if (shown == mode) return;
    if (clock.now() >= deadline) {
      throw_mismatch(sdo, od::kModesOfOperationDisplay, 0, mode, shown,
                     "mode of operation display, still after " + std::to_string(timeout_ms) +
                         " ms (drives.mode_timeout_ms)");
    }
    (void)sdo.bus().wait_readable(std::chrono::milliseconds(2));
  }
}

}  // namespace

std::string configure_drive(SdoClient& sdo, const config::DrivesConfig& c) {
  const auto device_type = sdo.read<std::uint32_t>(od::kDeviceType, 0);
  if ((device_type & 0xFFFFu) != kCia402Profile) {
    throw_mismatch(sdo, od::kDeviceType, 0, kCia402Profile, device_type & 0xFFFFu,
                   "device profile: a CiA 402 drive is required");
  }
  check_rated_torque(sdo, c);
  write_verified<std::uint32_t>(sdo, od::kSiUnitVelocity, 0, kVelocityUnitMilliRpm,
                                "velocity unit 0.001 rpm");
  const InterpolationPeriod ip = configure_interpolation_period(sdo, c.period_s());

  for (std::uint8_t n = 2; n <= 4; ++n)
    (void)disable_pdo(sdo, PdoDirection::kReceive, n);
  for (std::uint8_t n = 3; n <= 4; ++n)
    (void)disable_pdo(sdo, PdoDirection::kTransmit, n);
  const std::uint8_t node = sdo.node_id();
  configure_pdo(sdo, rpdo1_config(node));
  configure_pdo(sdo, tpdo1_config(node));
  configure_pdo(sdo, tpdo2_config(node, static_cast<std::uint8_t>(c.tpdo2_every)));

  write_verified<std::int8_t>(sdo, od::kModesOfOperation, 0, od::kModeCyclicSynchronousTorque,
                              "mode of operation: cyclic synchronous torque");
  await_mode(sdo, sdo.clock(), od::kModeCyclicSynchronousTorque, c.mode_timeout_ms);
  write_verified<std::int16_t>(sdo, od::kAbortConnectionOption, 0, c.abort_connection_option,
                               "abort connection option");
  write_verified<std::int16_t>(sdo, od::kQuickStopOption, 0, c.quick_stop_option,
                               "quick stop option");

  const auto consumer_ms = static_cast<std::uint32_t>(c.heartbeat_ms * c.heartbeat_loss_periods);
  write_verified<std::uint32_t>(sdo, od::kConsumerHeartbeatTime, 1,
                                (std::uint32_t{c.host_node_id} << 16) | consumer_ms,
                                "consumer heartbeat of the host");
  write_verified<std::uint16_t>(sdo, od::kProducerHeartbeatTime, 0,
                                static_cast<std::uint16_t>(c.heartbeat_ms),
                                "producer heartbeat time");

  char line[320];
  std::snprintf(line, sizeof line,
                "%s: configured: RPDO1 cw+torque, TPDO1 pos+vel every SYNC, TPDO2 sw+torque every "
                "%d SYNC, 0x60C2 = %u x 10^%d s, 0x6076 = %llu %s, mode 10 confirmed by 0x6061, "
                "heartbeat %d ms, host %u watched at %u ms, 0x6007 = %d, 0x605A = %d",
                node_name(sdo.bus(), node).c_str(), c.tpdo2_every, unsigned{ip.value},
                int{ip.exponent}, static_cast<unsigned long long>(c.rated_torque_counts()),
                std::string(config::to_string(c.rated_torque_unit)).c_str(), c.heartbeat_ms,
                unsigned{c.host_node_id}, consumer_ms, int{c.abort_connection_option},
                int{c.quick_stop_option});
  return line;
}

bool BringUpReport::ok() const noexcept {
  return std::all_of(nodes.begin(), nodes.end(), [](const NodeBringUp& n) { return n.ok(); });
}

namespace {

BringUpReport run_bring_up(std::span<can::CanBus* const> buses, const config::DrivesConfig& config,
                           Clock& clock, bool keep_going) {
  config::validate_drives_config(config, "bring-up");
  check_buses(buses, config);
  BringUpReport report;
  std::map<NodeKey, std::size_t> slot;
  for (std::size_t b = 0; b < buses.size(); ++b) {
    for (const std::uint8_t n : config.buses[b].nodes) {
      slot[{b, n}] = report.nodes.size();
      NodeBringUp node;
      node.bus = b;
      node.node = n;
      report.nodes.push_back(node);
    }
  }
  // A step failed for `keys`: the station stops; the check records it and goes on.
  const auto fail = [&](const std::set<NodeKey>& keys, const std::string& message) {
    if (!keep_going) throw BringUpError(message);
    for (const NodeKey& k : keys) {
      NodeBringUp& n = report.nodes[slot.at(k)];
      if (n.error.empty()) n.error = message;
    }
    report.lines.push_back(message);
  };
  const auto keys_where = [&](auto predicate) {
    std::set<NodeKey> keys;
    for (const NodeBringUp& n : report.nodes) {
      if (predicate(n)) keys.insert({n.bus, n.node});
    }
    return keys;
  };

  for (std::size_t b = 0; b < buses.size(); ++b) {
    can::CanFrame stale;
    while (buses[b]->receive(stale)) {
    }
    for (const std::uint8_t n : config.buses[b].nodes) {
      const std::string what = "NMT reset communication to node " + std::to_string(n);
      if (buses[b]->send(make_nmt_frame(NmtCommand::kResetCommunication, n)) !=
          can::SendResult::kOk) {
        fail({{b, n}}, std::string(buses[b]->name()) + ": could not send " + what);
      }
    }
  }
  const std::set<NodeKey> silent = wait_for_nodes(
      buses, config, clock, keys_where([](const NodeBringUp& n) { return n.error.empty(); }),
      [](NmtState s) { return s == NmtState::kBootUp; }, report);
  for (NodeBringUp& n : report.nodes)
    n.booted = n.error.empty() && silent.count({n.bus, n.node}) == 0;
  if (!silent.empty()) {
    fail(silent, "no boot-up within " + std::to_string(config.boot_timeout_ms) + " ms from " +
                     names_of(buses, silent));
  } else {
    report.lines.push_back("every node booted after NMT reset communication");
  }

  const auto timeout = std::chrono::milliseconds(config.sdo_timeout_ms);
  for (NodeBringUp& n : report.nodes) {
    if (!n.booted) continue;
    can::CanBus* bus = buses[n.bus];
    SdoClient sdo(*bus, n.node, clock, timeout);
    sdo.set_frame_sink([&report, bus](const can::CanFrame& f) { note_emcy(*bus, f, report); });
    try {
      n.summary = configure_drive(sdo, config);
      n.configured = true;
      report.lines.push_back(n.summary);
    } catch (const std::exception& e) {
      if (!keep_going) throw;
      n.error = e.what();
      report.lines.push_back(e.what());
    }
  }

  const std::set<NodeKey> to_start = keys_where([](const NodeBringUp& n) { return n.configured; });
  for (const NodeKey& k : to_start) {
    if (buses[k.bus]->send(make_nmt_frame(NmtCommand::kStart, k.node)) != can::SendResult::kOk) {
      fail({k}, std::string(buses[k.bus]->name()) + ": could not send NMT start to node " +
                    std::to_string(k.node));
    }
  }
  const std::set<NodeKey> not_started = wait_for_nodes(
      buses, config, clock, to_start, [](NmtState s) { return s == NmtState::kOperational; },
      report);
  for (NodeBringUp& n : report.nodes) {
    n.operational = n.configured && n.error.empty() && not_started.count({n.bus, n.node}) == 0;
  }
  if (!not_started.empty()) {
    fail(not_started, "no operational heartbeat within " + std::to_string(config.boot_timeout_ms) +
                          " ms from " + names_of(buses, not_started));
  } else if (!to_start.empty()) {
    report.lines.push_back(to_start.size() == report.nodes.size() ? "every node operational"
                                                                  : "configured nodes operational");
  }
  return report;
}

}  // namespace

BringUpReport bring_up(std::span<can::CanBus* const> buses, const config::DrivesConfig& config,
                       Clock& clock) {
  return run_bring_up(buses, config, clock, false);
}

BringUpReport check_bring_up(std::span<can::CanBus* const> buses,
                             const config::DrivesConfig& config, Clock& clock) {
  return run_bring_up(buses, config, clock, true);
}

}  // namespace krhr::canopen
