#include "control/canopen/bring_up.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

#include "control/canopen/bus_plan.hpp"
#include "control/canopen/cob_id.hpp"
#include "control/canopen/emcy.hpp"
#include "control/canopen/nmt.hpp"
#include "control/canopen/objects.hpp"
#include "control/canopen/pdo_config.hpp"
#include "control/canopen/units.hpp"
#include "control/canopen/verified_write.hpp"

namespace krhr::canopen {
namespace {
using std::chrono::nanoseconds;

constexpr std::uint32_t kCia402Profile = 402;

std::string node_name(const can::CanBus& bus, std::uint8_t node) {
  return "node " + std::to_string(node) + " on " + std::string(bus.name());
}

void send_or_throw(can::CanBus& bus, const can::CanFrame& f, const std::string& what) {
  if (bus.send(f) != can::SendResult::kOk) {
    throw BringUpError(std::string(bus.name()) + ": could not send " + what);
  }
}

// Receives on every bus until `done()` or the deadline, passing each frame to `on_frame`.
template <typename OnFrame, typename Done>
void receive_until(std::span<can::CanBus* const> buses, Clock& clock, nanoseconds deadline,
                   OnFrame on_frame, Done done) {
  for (;;) {
    for (std::size_t b = 0; b < buses.size(); ++b) {
      can::CanFrame f;
      while (buses[b]->receive(f))
        on_frame(b, f);
    }
    if (done()) return;
    const nanoseconds now = clock.now();
    if (now >= deadline) return;
    // Wait on one bus in short slices; frames of the others queue meanwhile.
    const nanoseconds slice = std::chrono::milliseconds(1);
    (void)buses.front()->wait_readable(std::min(deadline - now, slice));
  }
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

// Waits until every (bus, node) sent a heartbeat frame whose state satisfies `accept`.
template <typename Accept>
void wait_for_nodes(std::span<can::CanBus* const> buses, const config::DrivesConfig& config,
                    Clock& clock, Accept accept, const char* what, BringUpReport& report) {
  std::set<NodeKey> missing;
  for (std::size_t b = 0; b < buses.size(); ++b) {
    for (const std::uint8_t n : config.buses[b].nodes)
      missing.insert({b, n});
  }
  const nanoseconds deadline = clock.now() + std::chrono::milliseconds(config.boot_timeout_ms);
  receive_until(
      buses, clock, deadline,
      [&](std::size_t b, const can::CanFrame& f) {
        if (f.rtr || f.dlc < 1) return;
        if (function_code(f.id) == kHeartbeatBase && accept(nmt_state_from_byte(f.data[0]))) {
          missing.erase({b, node_of(f.id)});
        } else if (const auto emcy = decode_emcy(f)) {
          report.lines.push_back(emcy_line(*buses[b], *emcy));
        }
      },
      [&] { return missing.empty(); });
  if (!missing.empty()) {
    std::string names;
    for (const NodeKey& k : missing) {
      names += (names.empty() ? "" : ", ") + node_name(*buses[k.bus], k.node);
    }
    throw BringUpError(std::string("no ") + what + " within " +
                       std::to_string(config.boot_timeout_ms) + " ms from " + names);
  }
}

// Position of the SDO's node in its bus's list (the TPDO2 stagger follows it).
std::size_t index_on_bus(const SdoClient& sdo, const config::DrivesConfig& c) {
  for (const auto& bus : c.buses) {
    if (bus.name != sdo.bus().name()) continue;
    for (std::size_t i = 0; i < bus.nodes.size(); ++i) {
      if (bus.nodes[i] == sdo.node_id()) return i;
    }
  }
  return 0;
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

InterpolationPeriod encode_interpolation_period(double period_s) {
  InterpolationPeriod best{};
  bool found = false;
  for (int e = -3; e >= -6; --e) {
    const double v = std::round(period_s / std::pow(10.0, e));
    if (v < 1 || v > 255) continue;
    if (std::abs(v * std::pow(10.0, e) - period_s) <= 1e-3 * period_s) {
      best = {static_cast<std::uint8_t>(v), static_cast<std::int8_t>(e)};
      found = true;
      break;
    }
  }
  if (!found) {
    throw std::invalid_argument("interpolation period " + std::to_string(period_s) +
                                " s cannot be encoded in 0x60C2 (value 1..255 x 10^-3..10^-6 s, "
                                "within 0.1 %)");
  }
  return best;
}

std::string configure_drive(SdoClient& sdo, const config::DrivesConfig& c) {
  const auto device_type = sdo.read<std::uint32_t>(od::kDeviceType, 0);
  if ((device_type & 0xFFFFu) != kCia402Profile) {
    throw_mismatch(sdo, od::kDeviceType, 0, kCia402Profile, device_type & 0xFFFFu,
                   "device profile: a CiA 402 drive is required");
  }
  verify<std::uint32_t>(sdo, od::kRatedTorque, 0, c.rated_torque_mNm,
                        "rated torque in mN m, the per-mille base (drives.rated_torque_mNm)");
  write_verified<std::uint32_t>(sdo, od::kSiUnitVelocity, 0, kVelocityUnitMilliRpm,
                                "velocity unit 0.001 rpm");
  const InterpolationPeriod ip = encode_interpolation_period(c.period_s());
  write_verified<std::uint8_t>(sdo, od::kInterpolationTimePeriod, 1, ip.value,
                               "interpolation period value");
  write_verified<std::int8_t>(sdo, od::kInterpolationTimePeriod, 2, ip.exponent,
                              "interpolation period exponent");

  for (std::uint8_t n = 2; n <= 4; ++n)
    (void)disable_pdo(sdo, PdoDirection::kReceive, n);
  for (std::uint8_t n = 3; n <= 4; ++n)
    (void)disable_pdo(sdo, PdoDirection::kTransmit, n);
  const std::uint8_t node = sdo.node_id();
  configure_pdo(sdo, rpdo1_config(node));
  configure_pdo(sdo, tpdo1_config(node));
  const std::uint8_t sync_start = tpdo2_sync_start(c, index_on_bus(sdo, c));
  configure_pdo(sdo, tpdo2_config(node, static_cast<std::uint8_t>(c.tpdo2_every), sync_start));

  write_verified<std::int8_t>(sdo, od::kModesOfOperation, 0, od::kModeCyclicSynchronousTorque,
                              "mode of operation: cyclic synchronous torque");
  verify<std::int8_t>(sdo, od::kModesOfOperationDisplay, 0, od::kModeCyclicSynchronousTorque,
                      "mode of operation display");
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

  char line[256];
  std::snprintf(line, sizeof line,
                "%s: configured: RPDO1 cw+torque, TPDO1 pos+vel every SYNC, TPDO2 sw+torque every "
                "%d SYNC from SYNC counter %u, 0x60C2 = %u x 10^%d s, mode 10 confirmed, heartbeat "
                "%d ms, host %u watched at %u ms, 0x6007 = %d, 0x605A = %d",
                node_name(sdo.bus(), node).c_str(), c.tpdo2_every, unsigned{sync_start},
                unsigned{ip.value}, int{ip.exponent}, c.heartbeat_ms, unsigned{c.host_node_id},
                consumer_ms, int{c.abort_connection_option}, int{c.quick_stop_option});
  return line;
}

BringUpReport bring_up(std::span<can::CanBus* const> buses, const config::DrivesConfig& config,
                       Clock& clock) {
  config::validate_drives_config(config, "bring-up");
  check_buses(buses, config);
  BringUpReport report;

  for (std::size_t b = 0; b < buses.size(); ++b) {
    can::CanFrame stale;
    while (buses[b]->receive(stale)) {
    }
    for (const std::uint8_t n : config.buses[b].nodes) {
      send_or_throw(*buses[b], make_nmt_frame(NmtCommand::kResetCommunication, n),
                    "NMT reset communication to node " + std::to_string(n));
    }
  }
  wait_for_nodes(
      buses, config, clock, [](NmtState s) { return s == NmtState::kBootUp; }, "boot-up", report);
  report.lines.push_back("every node booted after NMT reset communication");

  const auto timeout = std::chrono::milliseconds(config.sdo_timeout_ms);
  for (std::size_t b = 0; b < buses.size(); ++b) {
    for (const std::uint8_t n : config.buses[b].nodes) {
      SdoClient sdo(*buses[b], n, clock, timeout);
      sdo.set_frame_sink([&report, bus = buses[b]](const can::CanFrame& f) {
        if (const auto emcy = decode_emcy(f)) report.lines.push_back(emcy_line(*bus, *emcy));
      });
      report.lines.push_back(configure_drive(sdo, config));
    }
  }

  for (std::size_t b = 0; b < buses.size(); ++b) {
    for (const std::uint8_t n : config.buses[b].nodes) {
      send_or_throw(*buses[b], make_nmt_frame(NmtCommand::kStart, n),
                    "NMT start to node " + std::to_string(n));
    }
  }
  wait_for_nodes(
      buses, config, clock, [](NmtState s) { return s == NmtState::kOperational; },
      "operational heartbeat", report);
  report.lines.push_back("every node operational");
  if (!config.drive_heartbeats_in_operation) {
    // Their timers cannot be phased against SYNC (bus_plan.hpp); the cycle's feedback PDO
    // supervises the drives from now on, and they keep watching the host's heartbeat.
    for (std::size_t b = 0; b < buses.size(); ++b) {
      for (const std::uint8_t n : config.buses[b].nodes) {
        SdoClient sdo(*buses[b], n, clock, timeout);
        write_verified<std::uint16_t>(sdo, od::kProducerHeartbeatTime, 0, 0,
                                      "producer heartbeat off for cyclic operation");
      }
    }
    report.lines.push_back("drive heartbeats off for cyclic operation (feedback PDOs supervise)");
  }
  return report;
}

}  // namespace krhr::canopen
