#include "control/canopen/bus_plan.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "control/can/can_frame.hpp"
#include "control/canopen/pdo_config.hpp"

namespace krhr::canopen {
namespace {
struct Cost {
  double frames = 0;
  double bits = 0;
};

// Bits and frames per cycle that do not depend on the rate, and bits per second that do not
// depend on it either (heartbeats, which come per period of time, not per cycle).
struct CostModel {
  Cost fixed_per_cycle;               // SYNC
  Cost per_drive_per_cycle;           // RPDO1, TPDO1, TPDO2 / N
  double host_heartbeats_per_s = 0;   // frames per second
  double drive_heartbeats_per_s = 0;  // frames per second per drive
  double heartbeat_bits = 0;
};

CostModel cost_model(const config::DrivesConfig& c, const PdoFrameBytes& b) {
  const auto bits = [](int n) { return static_cast<double>(can::worst_case_frame_bits(n)); };
  CostModel m;
  m.fixed_per_cycle = {1.0, bits(b.sync)};
  const double n = static_cast<double>(c.tpdo2_every);
  m.per_drive_per_cycle = {2.0 + 1.0 / n, bits(b.rpdo1) + bits(b.tpdo1) + bits(b.tpdo2) / n};
  m.host_heartbeats_per_s = 1000.0 / c.heartbeat_ms;
  m.drive_heartbeats_per_s = 1000.0 / c.heartbeat_ms;
  m.heartbeat_bits = bits(b.heartbeat);
  return m;
}

Cost cycle_cost(const CostModel& m, std::size_t drives, double rate_hz) {
  const double d = static_cast<double>(drives);
  const double hb_frames = (m.host_heartbeats_per_s + d * m.drive_heartbeats_per_s) / rate_hz;
  return {m.fixed_per_cycle.frames + d * m.per_drive_per_cycle.frames + hb_frames,
          m.fixed_per_cycle.bits + d * m.per_drive_per_cycle.bits + hb_frames * m.heartbeat_bits};
}
}  // namespace

PdoFrameBytes krhr_pdo_frame_bytes() {
  PdoFrameBytes b;
  b.rpdo1 = static_cast<int>(rpdo1_config(1).data_bytes());
  b.tpdo1 = static_cast<int>(tpdo1_config(1).data_bytes());
  b.tpdo2 = static_cast<int>(tpdo2_config(1, 1).data_bytes());
  return b;
}

bool BusPlan::acceptable() const noexcept {
  for (const BusLoad& b : buses) {
    if (!(b.load <= kMaxBusLoad)) return false;
  }
  return true;
}

BusPlan compute_bus_plan(const config::DrivesConfig& c, const PdoFrameBytes& bytes) {
  const CostModel m = cost_model(c, bytes);
  BusPlan plan;
  plan.rate_hz = c.rate_hz;
  plan.tpdo2_every = c.tpdo2_every;
  plan.heartbeat_ms = c.heartbeat_ms;
  for (const auto& bus : c.buses) {
    BusLoad l;
    l.name = bus.name;
    l.bitrate_bit_s = bus.bitrate_bit_s;
    l.drives = bus.nodes.size();
    const Cost cost = cycle_cost(m, l.drives, c.rate_hz);
    l.frames_per_cycle = cost.frames;
    l.bits_per_cycle = cost.bits;
    const double bitrate = static_cast<double>(bus.bitrate_bit_s);
    l.load = cost.bits * c.rate_hz / bitrate;
    // load(rate) = (per_cycle_bits * rate + heartbeat_bits_per_s) / bitrate <= kMaxBusLoad
    const double d = static_cast<double>(l.drives);
    const double per_cycle_bits = m.fixed_per_cycle.bits + d * m.per_drive_per_cycle.bits;
    const double hb_bits_per_s =
        (m.host_heartbeats_per_s + d * m.drive_heartbeats_per_s) * m.heartbeat_bits;
    l.max_rate_hz = std::max(0.0, (kMaxBusLoad * bitrate - hb_bits_per_s) / per_cycle_bits);
    // drives(rate): fixed + host hb + n (per drive + drive hb) <= kMaxBusLoad * bitrate / rate
    const double budget = kMaxBusLoad * bitrate / c.rate_hz - m.fixed_per_cycle.bits -
                          m.host_heartbeats_per_s / c.rate_hz * m.heartbeat_bits;
    const double per_drive =
        m.per_drive_per_cycle.bits + m.drive_heartbeats_per_s / c.rate_hz * m.heartbeat_bits;
    l.max_drives = budget <= 0 ? 0 : static_cast<std::size_t>(std::floor(budget / per_drive));
    plan.buses.push_back(l);
  }
  return plan;
}

std::string format_bus_plan(const BusPlan& plan) {
  std::ostringstream out;
  char line[160];
  std::snprintf(line, sizeof line,
                "bus plan at %.0f Hz: worst case 55 + 10 n bits per frame; TPDO2 every %d SYNCs; "
                "heartbeats every %d ms; limit %.0f %%\n",
                plan.rate_hz, plan.tpdo2_every, plan.heartbeat_ms, kMaxBusLoad * 100.0);
  out << line;
  std::snprintf(line, sizeof line, "%-10s %10s %7s %13s %11s %8s\n", "bus", "bitrate", "drives",
                "frames/cycle", "bits/cycle", "load %");
  out << line;
  for (const BusLoad& b : plan.buses) {
    std::snprintf(line, sizeof line, "%-10s %10u %7zu %13.2f %11.1f %8.1f%s\n", b.name.c_str(),
                  static_cast<unsigned>(b.bitrate_bit_s), b.drives, b.frames_per_cycle,
                  b.bits_per_cycle, b.load * 100.0, b.load > kMaxBusLoad ? "  (too high)" : "");
    out << line;
  }
  return out.str();
}

void check_bus_plan(const BusPlan& plan) {
  for (const BusLoad& b : plan.buses) {
    if (b.load <= kMaxBusLoad) continue;
    char msg[320];
    const int n = std::snprintf(
        msg, sizeof msg,
        "bus %s: worst-case load %.1f %% with %zu drives at %.0f Hz is above the %.0f %% limit; "
        "what fits: at most %.0f Hz with %zu drives on this bus",
        b.name.c_str(), b.load * 100.0, b.drives, plan.rate_hz, kMaxBusLoad * 100.0,
        std::floor(b.max_rate_hz), b.drives);
    const auto rest = static_cast<std::size_t>(n > 0 ? n : 0);
    if (b.max_drives > 0 && rest < sizeof msg) {
      std::snprintf(msg + rest, sizeof msg - rest, ", or at most %zu drives per bus at %.0f Hz",
                    b.max_drives, plan.rate_hz);
    } else if (rest < sizeof msg) {
      std::snprintf(msg + rest, sizeof msg - rest, "; no drive fits on one bus at %.0f Hz",
                    plan.rate_hz);
    }
    throw BusPlanRefused(msg);
  }
}

}  // namespace krhr::canopen
