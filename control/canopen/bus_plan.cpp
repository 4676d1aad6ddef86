#include "control/canopen/bus_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "control/can/frame_timing.hpp"
#include "control/canopen/cob_id.hpp"
#include "control/canopen/nmt.hpp"
#include "control/canopen/pdo_config.hpp"
#include "control/canopen/sync_producer.hpp"

namespace krhr::canopen {
namespace {

using Kind = TimelineEntry::Kind;

double us(std::chrono::nanoseconds t) {
  return static_cast<double>(t.count()) * 1e-3;
}

// Bits of a frame on this bus, in microseconds.
struct BitTime {
  double us_per_bit = 1.0;
  [[nodiscard]] double of(int bits) const { return bits * us_per_bit; }
};

double exact_us(const BitTime& bt, const can::CanFrame& f) {
  return bt.of(can::exact_frame_bits(f));
}

double worst_us(const BitTime& bt, std::uint32_t id, std::size_t bytes) {
  return bt.of(can::worst_case_frame_bits(id, static_cast<std::uint8_t>(bytes)));
}

// The longest heartbeat a node can send while the cycle runs (its state byte varies).
double heartbeat_us(const BitTime& bt, std::uint8_t node) {
  double worst = 0;
  for (const NmtState s : {NmtState::kStopped, NmtState::kOperational, NmtState::kPreOperational})
    worst = std::max(worst, exact_us(bt, make_heartbeat_frame(node, s)));
  return worst;
}

int heartbeat_cycles(const config::DrivesConfig& c) {
  return std::max(1, static_cast<int>(std::floor(c.heartbeat_ms * c.rate_hz / 1000.0 + 1e-9)));
}

int slot_count(const config::DrivesConfig& c, const PlanAssumptions& a) {
  const std::uint8_t n = a.stagger ? sync_counter_overflow(c) : std::uint8_t{0};
  if (n >= 2) return n;
  return a.stagger ? 1 : std::max(1, c.tpdo2_every);
}

// TPDO2 frames of the i-th drive of a bus fall into this slot.
bool tpdo2_in_slot(const config::DrivesConfig& c, const PlanAssumptions& a, std::size_t index,
                   int slot) {
  if (!a.stagger) return slot == 0 || c.tpdo2_every == 1;
  const std::uint8_t start = tpdo2_sync_start(c, index);
  return start == 0 ? true : slot == start - 1;
}

int tpdo2_count(const config::DrivesConfig& c, const PlanAssumptions& a, std::size_t bus,
                int slot) {
  int n = 0;
  for (std::size_t i = 0; i < c.buses[bus].nodes.size(); ++i)
    n += tpdo2_in_slot(c, a, i, slot) ? 1 : 0;
  return n;
}

// The host heartbeat goes every heartbeat_cycles() cycles, starting in the cycle slot `h0`
// chosen so that the slots it meets carry the fewest TPDO2s (excess over each bus's minimum).
std::vector<bool> host_heartbeat_slots(const config::DrivesConfig& c, const PlanAssumptions& a) {
  const int slots = slot_count(c, a);
  if (!a.stagger) return std::vector<bool>(static_cast<std::size_t>(slots), true);
  const int g = std::gcd(heartbeat_cycles(c), slots);
  int best_h0 = 0;
  int best_excess = 1 << 30;
  for (int h0 = 0; h0 < g; ++h0) {
    int excess = 0;
    for (std::size_t b = 0; b < c.buses.size(); ++b) {
      int least = 1 << 30;
      for (int s = 0; s < slots; ++s)
        least = std::min(least, tpdo2_count(c, a, b, s));
      for (int s = h0; s < slots; s += g)
        excess = std::max(excess, tpdo2_count(c, a, b, s) - least);
    }
    if (excess < best_excess) {
      best_excess = excess;
      best_h0 = h0;
    }
  }
  std::vector<bool> on(static_cast<std::size_t>(slots), false);
  for (int s = best_h0; s < slots; s += g)
    on[static_cast<std::size_t>(s)] = true;
  return on;
}

struct BusFrames {
  BitTime bt;
  std::vector<std::uint8_t> nodes;                   // in identifier order
  std::vector<std::size_t> index;                    // position of each node in the configured list
  std::vector<double> tpdo1_us, tpdo2_us, rpdo1_us;  // worst cases, per node as in `nodes`
  double tpdo1_min_us = 0;  // the shortest a TPDO1 can be (no stuffing at all)
  double emcy_us = 0;
  double async_lp_us = 0;  // the longest unphased lower-priority frame (0: none)
  double host_heartbeat_us = 0;
};

BusFrames bus_frames(const config::DrivesConfig& c, const PlanAssumptions& a, std::size_t bus) {
  const config::DriveBusConfig& cfg = c.buses[bus];
  BusFrames f;
  f.bt.us_per_bit = 1e6 / static_cast<double>(cfg.bitrate_bit_s);
  for (std::size_t i = 0; i < cfg.nodes.size(); ++i)
    f.index.push_back(i);
  std::sort(f.index.begin(), f.index.end(),
            [&](std::size_t x, std::size_t y) { return cfg.nodes[x] < cfg.nodes[y]; });
  for (const std::size_t i : f.index)
    f.nodes.push_back(cfg.nodes[i]);
  const std::size_t tpdo1_bytes = tpdo1_config(1).data_bytes();
  const std::size_t tpdo2_bytes = tpdo2_config(1, 1).data_bytes();
  const std::size_t rpdo1_bytes = rpdo1_config(1).data_bytes();
  f.tpdo1_min_us = f.bt.of(47 + 8 * static_cast<int>(tpdo1_bytes));
  for (const std::uint8_t n : f.nodes) {
    f.tpdo1_us.push_back(worst_us(f.bt, kTpdo1Base + n, tpdo1_bytes));
    f.tpdo2_us.push_back(worst_us(f.bt, kTpdo2Base + n, tpdo2_bytes));
    f.rpdo1_us.push_back(worst_us(f.bt, kRpdo1Base + n, rpdo1_bytes));
    f.emcy_us = std::max(f.emcy_us, worst_us(f.bt, kEmcyBase + n, 8));
    if (a.drive_heartbeats) f.async_lp_us = std::max(f.async_lp_us, heartbeat_us(f.bt, n));
  }
  f.host_heartbeat_us = heartbeat_us(f.bt, c.host_node_id);
  if (!a.stagger) f.async_lp_us = std::max(f.async_lp_us, f.host_heartbeat_us);
  return f;
}

class Timeline {
 public:
  explicit Timeline(CycleSlot& slot) : slot_(slot) {}
  double add(Kind kind, std::string label, double start, double duration) {
    // Filled in place: GCC 12 at -O2 warns (-Warray-bounds, a known false positive) on moving a
    // temporary entry's string into the vector.
    TimelineEntry& e = slot_.timeline.emplace_back();
    e.kind = kind;
    e.label = std::move(label);
    e.start_us = start;
    e.end_us = start + duration;
    return start + duration;
  }

 private:
  CycleSlot& slot_;
};

std::string node_label(const char* what, std::uint8_t node) {
  return std::string(what) + " node " + std::to_string(node);
}

// One cycle slot. `bus_deadline_us` < 0: only up to the last TPDO1 (the host waits for the
// latest deadline of all slots, so the rest of each slot follows from that).
CycleSlot schedule_slot(const config::DrivesConfig& c, const PlanAssumptions& a, const BusFrames& f,
                        int slot, bool host_heartbeat, double bus_deadline_us) {
  CycleSlot out;
  out.slot = slot;
  out.host_heartbeat = host_heartbeat && a.stagger;
  const std::uint8_t overflow = a.stagger ? sync_counter_overflow(c) : std::uint8_t{0};
  out.counter = overflow >= 2 ? static_cast<std::uint8_t>(slot + 1) : std::uint8_t{0};
  Timeline tl(out);
  const BitTime& bt = f.bt;

  std::vector<std::size_t> status;  // positions in f.nodes of the drives with TPDO2 in this slot
  for (std::size_t k = 0; k < f.nodes.size(); ++k) {
    if (tpdo2_in_slot(c, a, f.index[k], slot)) status.push_back(k);
  }
  out.tpdo2_frames = static_cast<int>(status.size());
  double tpdo2_max = 0;
  for (const std::size_t k : status)
    tpdo2_max = std::max(tpdo2_max, f.tpdo2_us[k]);

  // SYNC, after the longest unphased lower-priority frame that may be on the wire.
  double t = 0;
  if (f.async_lp_us > 0)
    t = tl.add(Kind::kBlocking, "blocking (heartbeat on the wire)", 0, f.async_lp_us);
  const can::CanFrame sync = make_sync_frame(out.counter);
  t = tl.add(Kind::kSync,
             out.counter != 0 ? "SYNC (counter " + std::to_string(out.counter) + ")" : "SYNC", t,
             exact_us(bt, sync));
  t = tl.add(Kind::kLatency, "drive latency", t, us(a.drive_latency));

  // Feedback: blocking, EMCY interference, then every TPDO1 in identifier order.
  double blocking = f.async_lp_us;
  // A TPDO2 can get ahead of a slower drive's TPDO1 only if the drives' latencies differ by
  // more than the shortest TPDO1 (the latency is taken anywhere in [0, sync_response]).
  if (!status.empty() && us(a.drive_latency) > f.tpdo1_min_us)
    blocking = std::max(blocking, tpdo2_max);
  if (blocking > 0) t = tl.add(Kind::kBlocking, "blocking (lower-priority frame)", t, blocking);
  for (int e = 0; e < a.emcy_per_cycle; ++e)
    t = tl.add(Kind::kEmcy, "EMCY", t, f.emcy_us);
  for (std::size_t k = 0; k < f.nodes.size(); ++k)
    t = tl.add(Kind::kFeedback, node_label("TPDO1", f.nodes[k]), t, f.tpdo1_us[k]);
  out.last_feedback_us = t;
  out.deadline_us = t + us(a.feedback_margin);
  if (bus_deadline_us < 0) return out;
  out.deadline_us = bus_deadline_us;
  tl.add(Kind::kCompute, "deadline margin", t, out.deadline_us - t);
  const double release =
      tl.add(Kind::kCompute, "compute window", out.deadline_us, us(a.compute_window));

  // Lower-priority frames of the cycle run from the last TPDO1 on: TPDO2s, then the host
  // heartbeat (queued when the feedback is complete, at the deadline at the latest). Whatever
  // has not started when the commands are queued waits for them.
  double wire = out.last_feedback_us;
  std::size_t next_status = 0;
  while (next_status < status.size() && wire < release) {
    const std::size_t k = status[next_status++];
    wire = tl.add(Kind::kStatus, node_label("TPDO2", f.nodes[k]), wire, f.tpdo2_us[k]);
  }
  bool heartbeat_pending = out.host_heartbeat;
  if (heartbeat_pending && next_status == status.size() &&
      std::max(wire, out.deadline_us) < release) {
    wire = tl.add(Kind::kHeartbeat, "host heartbeat", std::max(wire, out.deadline_us),
                  f.host_heartbeat_us);
    heartbeat_pending = false;
  }
  // The commands wait for the frame on the wire, or for an unphased frame started just before.
  const double commands_start = wire > release ? wire : release + f.async_lp_us;
  if (wire <= release && f.async_lp_us > 0)
    tl.add(Kind::kBlocking, "blocking (heartbeat on the wire)", release, f.async_lp_us);
  t = commands_start;
  for (std::size_t k = 0; k < f.nodes.size(); ++k)
    t = tl.add(Kind::kCommand, node_label("RPDO1", f.nodes[k]), t, f.rpdo1_us[k]);
  out.commands_end_us = t;
  while (next_status < status.size()) {
    const std::size_t k = status[next_status++];
    t = tl.add(Kind::kStatus, node_label("TPDO2", f.nodes[k]), t, f.tpdo2_us[k]);
  }
  if (heartbeat_pending) t = tl.add(Kind::kHeartbeat, "host heartbeat", t, f.host_heartbeat_us);
  out.end_us = t;
  return out;
}

double mean_load(const config::DrivesConfig& c, const PlanAssumptions& a, std::size_t bus,
                 const BusFrames& f, const BusPlan& plan) {
  // Average bits per cycle: the slots' own frames (actual worst-case costs) plus heartbeats.
  double bits_us = 0;
  for (const CycleSlot& s : plan.buses[bus].slots) {
    for (const TimelineEntry& e : s.timeline) {
      if (e.kind == Kind::kSync || e.kind == Kind::kFeedback || e.kind == Kind::kStatus ||
          e.kind == Kind::kCommand)
        bits_us += e.end_us - e.start_us;
    }
  }
  bits_us /= static_cast<double>(plan.buses[bus].slots.size());
  const double heartbeats_per_cycle = 1.0 / heartbeat_cycles(c);
  bits_us += heartbeats_per_cycle * f.host_heartbeat_us;
  if (a.drive_heartbeats || !a.stagger) {
    for (const std::uint8_t n : f.nodes)
      bits_us += heartbeats_per_cycle * heartbeat_us(f.bt, n);
  }
  return bits_us / plan.period_us;
}

// The plan without the what-fits figures.
BusPlan core_plan(const config::DrivesConfig& c, const PlanAssumptions& a) {
  BusPlan plan;
  plan.rate_hz = c.rate_hz;
  plan.period_us = 1e6 / c.rate_hz;
  plan.tpdo2_every = c.tpdo2_every;
  plan.heartbeat_ms = c.heartbeat_ms;
  plan.sync_overflow = a.stagger ? sync_counter_overflow(c) : std::uint8_t{0};
  plan.assumptions = a;
  plan.host_heartbeat_slots = host_heartbeat_slots(c, a);
  for (std::size_t b = 0; b < c.buses.size(); ++b) {
    BusSchedule bs;
    bs.name = c.buses[b].name;
    bs.bitrate_bit_s = c.buses[b].bitrate_bit_s;
    bs.drives = c.buses[b].nodes.size();
    const BusFrames f = bus_frames(c, a, b);
    const auto heartbeat_in = [&](int s) {
      return static_cast<bool>(plan.host_heartbeat_slots[static_cast<std::size_t>(s)]);
    };
    for (int s = 0; s < plan.slot_count(); ++s) {
      bs.feedback_deadline_us = std::max(
          bs.feedback_deadline_us, schedule_slot(c, a, f, s, heartbeat_in(s), -1).deadline_us);
    }
    for (int s = 0; s < plan.slot_count(); ++s) {
      bs.slots.push_back(schedule_slot(c, a, f, s, heartbeat_in(s), bs.feedback_deadline_us));
      const CycleSlot& cs = bs.slots.back();
      if (cs.end_us > bs.worst_cycle_us) {
        bs.worst_cycle_us = cs.end_us;
        bs.worst_slot = bs.slots.size() - 1;
      }
    }
    plan.buses.push_back(std::move(bs));
    plan.buses.back().mean_load = mean_load(c, a, b, f, plan);
  }
  return plan;
}

bool bus_fits(const config::DrivesConfig& c, const PlanAssumptions& a, std::size_t bus) {
  const BusPlan p = core_plan(c, a);
  return p.buses[bus].worst_cycle_us <= kMaxBusLoad * p.period_us;
}

void what_fits(const config::DrivesConfig& c, const PlanAssumptions& a, std::size_t bus,
               BusSchedule& out) {
  // Highest rate: the worst cycle hardly depends on the rate, its share of the period does.
  config::DrivesConfig r = c;
  double lo = config::kMinRate_Hz;
  double hi = config::kMaxRate_Hz;
  r.rate_hz = lo;
  if (!bus_fits(r, a, bus)) {
    out.max_rate_hz = 0;
  } else {
    for (int i = 0; i < 40; ++i) {
      r.rate_hz = 0.5 * (lo + hi);
      (bus_fits(r, a, bus) ? lo : hi) = r.rate_hz;
    }
    out.max_rate_hz = lo;
  }
  // Most drives on this bus at the configured rate (node ids 1..n, the same PDOs).
  config::DrivesConfig d = c;
  out.max_drives = 0;
  for (std::size_t n = 1; n <= 32; ++n) {
    d.buses[bus].nodes.clear();
    for (std::size_t k = 1; k <= n; ++k) {
      const auto id = static_cast<std::uint8_t>(k >= c.host_node_id ? k + 1 : k);
      d.buses[bus].nodes.push_back(id);
    }
    if (!bus_fits(d, a, bus)) break;
    out.max_drives = n;
  }
  // Largest compute window at this rate.
  PlanAssumptions w = a;
  w.compute_window = std::chrono::nanoseconds(0);
  if (!bus_fits(c, w, bus)) {
    out.max_compute_window_us = -1;
    return;
  }
  // Whole microseconds: the largest that fits.
  std::int64_t clo = 0;
  auto chi = static_cast<std::int64_t>(std::ceil(1e6 / c.rate_hz));
  while (clo < chi) {
    const std::int64_t mid = (clo + chi + 1) / 2;
    w.compute_window = std::chrono::microseconds(mid);
    if (bus_fits(c, w, bus)) {
      clo = mid;
    } else {
      chi = mid - 1;
    }
  }
  out.max_compute_window_us = static_cast<double>(clo);
}

const char* bool_text(bool on, const char* yes, const char* no) {
  return on ? yes : no;
}

}  // namespace

PlanAssumptions plan_assumptions(const config::DrivesConfig& c) {
  PlanAssumptions a;
  a.drive_latency = std::chrono::microseconds(c.sync_response_us);
  a.compute_window = std::chrono::microseconds(c.compute_window_us);
  a.feedback_margin = std::chrono::microseconds(c.feedback_margin_us);
  a.emcy_per_cycle = c.plan_emcy_per_cycle;
  a.drive_heartbeats = c.drive_heartbeats_in_operation;
  a.tunnel_delay = std::chrono::microseconds(c.tunnel_delay_us);
  return a;
}

std::uint8_t sync_counter_overflow(const config::DrivesConfig& c) {
  return c.tpdo2_every >= 2 ? static_cast<std::uint8_t>(std::min(c.tpdo2_every, kMaxSyncCounter))
                            : std::uint8_t{0};
}

std::uint8_t tpdo2_sync_start(const config::DrivesConfig& c, std::size_t index) {
  const std::uint8_t n = sync_counter_overflow(c);
  return n >= 2 ? static_cast<std::uint8_t>(1 + index % n) : std::uint8_t{0};
}

bool BusPlan::acceptable() const noexcept {
  for (const BusSchedule& b : buses) {
    if (!(b.worst_cycle_us <= kMaxBusLoad * period_us)) return false;
  }
  return true;
}

CycleSchedule cycle_schedule(const BusPlan& plan) {
  CycleSchedule s;
  s.sync_overflow = plan.sync_overflow;
  s.host_heartbeat_slots = plan.host_heartbeat_slots;
  s.drive_heartbeats = plan.assumptions.drive_heartbeats;
  for (const BusSchedule& b : plan.buses) {
    s.feedback_deadline.push_back(std::chrono::nanoseconds(static_cast<std::int64_t>(
                                      std::ceil(b.feedback_deadline_us * 1e3))) +
                                  plan.assumptions.tunnel_delay);
  }
  return s;
}

BusPlan compute_bus_plan(const config::DrivesConfig& c, const PlanAssumptions& a) {
  BusPlan plan = core_plan(c, a);
  for (std::size_t b = 0; b < plan.buses.size(); ++b) {
    if (plan.buses[b].worst_cycle_us > kMaxBusLoad * plan.period_us)
      what_fits(c, a, b, plan.buses[b]);
  }
  return plan;
}

BusPlan compute_bus_plan(const config::DrivesConfig& c) {
  return compute_bus_plan(c, plan_assumptions(c));
}

std::string format_bus_plan(const BusPlan& plan) {
  std::ostringstream out;
  char line[256];
  const PlanAssumptions& a = plan.assumptions;
  std::snprintf(line, sizeof line,
                "bus plan at %.0f Hz (period %.1f us), worst case per cycle, limit %.0f %%:\n",
                plan.rate_hz, plan.period_us, kMaxBusLoad * 100.0);
  out << line;
  if (plan.sync_overflow >= 2) {
    std::snprintf(line, sizeof line,
                  "  TPDO2 every %d SYNCs, staggered by SYNC start value (SYNC counter 1..%u); ",
                  plan.tpdo2_every, unsigned{plan.sync_overflow});
  } else {
    std::snprintf(line, sizeof line, "  TPDO2 every %d SYNC%s, not staggered; ", plan.tpdo2_every,
                  plan.tpdo2_every == 1 ? "" : "s");
  }
  out << line;
  std::snprintf(line, sizeof line, "host heartbeat every %d ms%s\n", plan.heartbeat_ms,
                a.stagger ? " in the compute window of the quietest cycles" : ", unphased");
  out << line;
  std::snprintf(
      line, sizeof line,
      "  drive latency %.0f us, compute window %.0f us, deadline margin %.0f us, EMCY "
      "per cycle %d, drive heartbeats %s\n",
      us(a.drive_latency), us(a.compute_window), us(a.feedback_margin), a.emcy_per_cycle,
      bool_text(a.drive_heartbeats || !a.stagger, "in operation (unphased)", "off in operation"));
  out << line;
  if (a.tunnel_delay.count() > 0) {
    std::snprintf(line, sizeof line,
                  "  tunnel between host and bus: the host waits %.0f us longer for feedback "
                  "(its deadlines below are on the wire)\n",
                  us(a.tunnel_delay));
    out << line;
  }
  std::snprintf(line, sizeof line, "%-10s %9s %6s %12s %8s %14s %10s\n", "bus", "bitrate", "drives",
                "worst cycle", "of T", "feedback by", "mean load");
  out << line;
  for (const BusSchedule& b : plan.buses) {
    const double share = b.worst_cycle_us / plan.period_us;
    std::snprintf(line, sizeof line, "%-10s %9u %6zu %9.1f us %6.1f %% %11.1f us %8.1f %%%s\n",
                  b.name.c_str(), static_cast<unsigned>(b.bitrate_bit_s), b.drives,
                  b.worst_cycle_us, share * 100.0, b.feedback_deadline_us, b.mean_load * 100.0,
                  share > kMaxBusLoad ? "  (too long)" : "");
    out << line;
  }
  for (const BusSchedule& b : plan.buses) {
    const CycleSlot& w = b.slots[b.worst_slot];
    std::snprintf(line, sizeof line, "worst cycle of %s (cycle slot %d of %d%s):\n", b.name.c_str(),
                  w.slot + 1, plan.slot_count(),
                  w.host_heartbeat ? ", with the host heartbeat" : "");
    out << line;
    std::vector<TimelineEntry> entries = w.timeline;
    std::stable_sort(
        entries.begin(), entries.end(),
        [](const TimelineEntry& x, const TimelineEntry& y) { return x.start_us < y.start_us; });
    for (const TimelineEntry& e : entries) {
      std::snprintf(line, sizeof line, "  %8.1f %8.1f us  %s\n", e.start_us, e.end_us,
                    e.label.c_str());
      out << line;
    }
    std::snprintf(line, sizeof line, "  %8.1f %8.1f us  slack %.1f us; feedback deadline %.1f us\n",
                  w.end_us, plan.period_us, plan.period_us - w.end_us, b.feedback_deadline_us);
    out << line;
    if (b.slots.size() > 1) {
      out << "  every cycle slot:";
      for (const CycleSlot& s : b.slots) {
        std::snprintf(line, sizeof line, " %d: %.1f us%s", s.slot + 1, s.end_us,
                      s.host_heartbeat ? " (hb)" : "");
        out << line;
      }
      out << "\n";
    }
  }
  return out.str();
}

void check_bus_plan(const BusPlan& plan) {
  for (const BusSchedule& b : plan.buses) {
    const double tunnel_us = us(plan.assumptions.tunnel_delay);
    if (tunnel_us > 0 && !(b.feedback_deadline_us + tunnel_us < plan.period_us)) {
      char text[320];
      std::snprintf(text, sizeof text,
                    "bus %s: the feedback deadline %.1f us plus the tunnel delay %.0f us is not "
                    "within the %.1f us period; what fits: a tunnel delay below %.0f us, or a "
                    "lower rate",
                    b.name.c_str(), b.feedback_deadline_us, tunnel_us, plan.period_us,
                    std::floor(plan.period_us - b.feedback_deadline_us));
      throw BusPlanRefused(text);
    }
    const double share = b.worst_cycle_us / plan.period_us;
    if (share <= kMaxBusLoad) continue;
    std::ostringstream msg;
    char text[320];
    std::snprintf(text, sizeof text,
                  "bus %s: the worst cycle takes %.1f us = %.1f %% of the %.1f us period with %zu "
                  "drives at %.0f Hz, above the %.0f %% limit; what fits:",
                  b.name.c_str(), b.worst_cycle_us, share * 100.0, plan.period_us, b.drives,
                  plan.rate_hz, kMaxBusLoad * 100.0);
    msg << text;
    bool any = false;
    if (b.max_rate_hz > 0) {
      std::snprintf(text, sizeof text, " at most %.0f Hz with %zu drives on this bus",
                    std::floor(b.max_rate_hz), b.drives);
      msg << text;
      any = true;
    }
    if (b.max_drives > 0) {
      std::snprintf(text, sizeof text, "%s at most %zu drives per bus at %.0f Hz", any ? "," : "",
                    b.max_drives, plan.rate_hz);
      msg << text;
      any = true;
    }
    if (b.max_compute_window_us >= 0) {
      std::snprintf(text, sizeof text, "%s a compute window of at most %.0f us (now %.0f us)",
                    any ? ", or" : "", b.max_compute_window_us,
                    us(plan.assumptions.compute_window));
      msg << text;
      any = true;
    }
    if (!any) msg << " nothing at this bitrate: fewer drives per bus and a lower rate";
    throw BusPlanRefused(msg.str());
  }
}

}  // namespace krhr::canopen
