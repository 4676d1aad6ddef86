#include "control/canopen/bus_plan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "control/can/frame_timing.hpp"

namespace krhr::canopen {
namespace {

using namespace std::chrono_literals;

config::DrivesConfig one_bus(std::vector<std::uint8_t> nodes, double rate_hz = 1000) {
  config::DrivesConfig c;
  c.rate_hz = rate_hz;
  c.buses = {{"can0", 1'000'000, std::move(nodes)}};
  c.parking_pose_rad.assign(c.buses[0].nodes.size(), 0.0);
  return c;
}

// Hand computation of the default plan (per bus: nodes 1..3, 1 kHz, 1 Mbit/s, TPDO2 every 5th
// SYNC staggered over counters 1..3, host heartbeat every 10 ms, drive latency 40 us, margin
// 20 us, compute window 100 us). Bits: SYNC with counter 1: 59, counters 2..5: 58 (exact);
// TPDO1 worst case 132 each; RPDO1 of nodes 1, 2, 3: 92, 93, 92; TPDO2 92; host heartbeat 59.
//   last TPDO1  59 + 40 + 3 x 132           = 495 us (slot 1), 494 (slots 2..5)
//   deadline    495 + 20                     = 515 us (the latest of the slots, for all)
//   commands    515 + 100 + 92 + 93 + 92     = 892 us (the TPDO2, 495..587, is done by 615)
// so the worst cycle is 892 us = 89.2 % of the period in every slot, slack 108 us.
TEST(BusPlan, DefaultPlanMatchesTheHandComputation) {
  const BusPlan plan = compute_bus_plan(config::DrivesConfig{});
  ASSERT_EQ(plan.buses.size(), 3u);
  EXPECT_EQ(plan.sync_overflow, 5);
  EXPECT_EQ(plan.slot_count(), 5);
  for (const BusSchedule& b : plan.buses) {
    EXPECT_EQ(b.drives, 3u);
    EXPECT_DOUBLE_EQ(b.worst_cycle_us, 892.0) << b.name;
    EXPECT_EQ(b.worst_slot, 0u);
    EXPECT_DOUBLE_EQ(b.feedback_deadline_us, 515.0);
    ASSERT_EQ(b.slots.size(), 5u);
    for (int s = 0; s < 5; ++s) {
      const CycleSlot& slot = b.slots[static_cast<std::size_t>(s)];
      EXPECT_EQ(slot.counter, s + 1);
      EXPECT_EQ(slot.tpdo2_frames, s < 3 ? 1 : 0) << "one TPDO2 per cycle, no more";
      EXPECT_DOUBLE_EQ(slot.last_feedback_us, s == 0 ? 495.0 : 494.0);
      EXPECT_DOUBLE_EQ(slot.end_us, 892.0);
    }
    // The host heartbeat goes in a cycle without TPDO2, in the compute window.
    EXPECT_TRUE(b.slots[3].host_heartbeat || b.slots[4].host_heartbeat);
    EXPECT_FALSE(b.slots[0].host_heartbeat || b.slots[1].host_heartbeat ||
                 b.slots[2].host_heartbeat);
  }
  EXPECT_TRUE(plan.acceptable());
  EXPECT_NO_THROW(check_bus_plan(plan));
  EXPECT_EQ(tpdo2_sync_start(config::DrivesConfig{}, 0), 1);
  EXPECT_EQ(tpdo2_sync_start(config::DrivesConfig{}, 2), 3);
}

TEST(BusPlan, TheOldUnstaggeredCycleDoesNotFitInThePeriod) {
  // Every TPDO2 on one SYNC, heartbeats of the drives and the host anywhere: 1159 us.
  PlanAssumptions a = plan_assumptions(config::DrivesConfig{});
  a.stagger = false;
  a.drive_heartbeats = true;
  const BusPlan plan = compute_bus_plan(config::DrivesConfig{}, a);
  EXPECT_GT(plan.buses[0].worst_cycle_us, 1000.0);
  EXPECT_FALSE(plan.acceptable());
  std::printf("[ figures ] unstaggered worst cycle %.1f us (%.1f %% of the period)\n",
              plan.buses[0].worst_cycle_us, plan.buses[0].worst_cycle_us / 10.0);
}

TEST(BusPlan, DriveHeartbeatsInOperationDoNotFitAt1kHz) {
  config::DrivesConfig c;
  c.drive_heartbeats_in_operation = true;
  const BusPlan plan = compute_bus_plan(c);
  // One heartbeat (59 us) can block the SYNC, the feedback and the commands.
  EXPECT_DOUBLE_EQ(plan.buses[0].worst_cycle_us, 892.0 + 3 * 59.0);
  EXPECT_THROW(check_bus_plan(plan), BusPlanRefused);
}

TEST(BusPlan, OneBusWithNineDrivesIsRefusedNamingWhatFits) {
  const BusPlan plan = compute_bus_plan(one_bus({1, 2, 3, 4, 5, 6, 7, 8, 9}));
  ASSERT_EQ(plan.buses.size(), 1u);
  EXPECT_FALSE(plan.acceptable());
  const BusSchedule& b = plan.buses[0];
  EXPECT_EQ(b.max_drives, 3u);
  // What fits is computed with the same model: at the reported rate it fits, a little above not.
  config::DrivesConfig at = one_bus({1, 2, 3, 4, 5, 6, 7, 8, 9}, std::floor(b.max_rate_hz));
  EXPECT_TRUE(compute_bus_plan(at).acceptable());
  at.rate_hz = std::floor(b.max_rate_hz) + 2;
  EXPECT_FALSE(compute_bus_plan(at).acceptable());
  try {
    check_bus_plan(plan);
    FAIL() << "no exception";
  } catch (const BusPlanRefused& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bus can0"), std::string::npos) << what;
    EXPECT_NE(what.find("above the 90 % limit"), std::string::npos) << what;
    EXPECT_NE(what.find("at most 3 drives per bus at 1000 Hz"), std::string::npos) << what;
    EXPECT_NE(what.find("Hz with 9 drives on this bus"), std::string::npos) << what;
  }
}

TEST(BusPlan, ACompactComputeWindowIsNamedWhenThatIsWhatWouldFit) {
  config::DrivesConfig c;
  c.compute_window_us = 150;  // 942 us: 94.2 %
  const BusPlan plan = compute_bus_plan(c);
  EXPECT_DOUBLE_EQ(plan.buses[0].worst_cycle_us, 942.0);
  EXPECT_DOUBLE_EQ(plan.buses[0].max_compute_window_us, 108.0);  // 900 - 792
  try {
    check_bus_plan(plan);
    FAIL();
  } catch (const BusPlanRefused& e) {
    EXPECT_NE(std::string(e.what()).find("a compute window of at most 108 us (now 150 us)"),
              std::string::npos)
        << e.what();
  }
}

TEST(BusPlan, SlowerBusesTakeLongerPerBit) {
  config::DrivesConfig c = one_bus({1, 2, 3});
  c.buses[0].bitrate_bit_s = 500'000;
  const BusPlan plan = compute_bus_plan(c);
  // Every bit 2 us; latency, margin and compute window stay: 2 x 732 + 160 = 1624 us, and the
  // TPDO2 (184 us now) outlasts margin + compute window (120 us): the commands wait 64 us more.
  EXPECT_DOUBLE_EQ(plan.buses[0].worst_cycle_us, 2.0 * 732.0 + 160.0 + (184.0 - 120.0));
  EXPECT_THROW(check_bus_plan(plan), BusPlanRefused);
}

TEST(BusPlan, EmcyInterferenceDelaysTheLastFeedback) {
  config::DrivesConfig c;
  c.plan_emcy_per_cycle = 1;
  const BusPlan plan = compute_bus_plan(c);
  EXPECT_DOUBLE_EQ(plan.buses[0].feedback_deadline_us, 515.0 + 132.0);
  EXPECT_FALSE(plan.acceptable());
}

TEST(BusPlan, TableShowsTheWorstCycleTimelineOfEveryBus) {
  const std::string table = format_bus_plan(compute_bus_plan(config::DrivesConfig{}));
  for (const char* text :
       {"worst cycle of can0", "worst cycle of can1", "worst cycle of can2", "SYNC (counter 1)",
        "TPDO1 node 3", "deadline margin", "compute window", "RPDO1 node 3", "TPDO2 node 1",
        "slack 108.0 us", "feedback deadline 515.0 us", "892.0 us", "89.2 %", "limit 90 %"}) {
    EXPECT_NE(table.find(text), std::string::npos) << text << "\n" << table;
  }
  std::printf("%s", table.c_str());
}

TEST(BusPlan, CycleScheduleCarriesTheDeadlinesAndHeartbeatSlots) {
  const CycleSchedule s = cycle_schedule(compute_bus_plan(config::DrivesConfig{}));
  EXPECT_EQ(s.sync_overflow, 5);
  ASSERT_EQ(s.feedback_deadline.size(), 3u);
  EXPECT_EQ(s.feedback_deadline[0], 515us);
  EXPECT_EQ(s.host_heartbeat_slots.size(), 5u);
  EXPECT_FALSE(s.drive_heartbeats);
}

TEST(BusPlan, ATunnelDelayMovesTheHostsDeadlineNotTheWire) {
  config::DrivesConfig c;
  c.tunnel_delay_us = 300;
  const BusPlan plan = compute_bus_plan(c);
  const BusPlan direct = compute_bus_plan(config::DrivesConfig{});
  EXPECT_DOUBLE_EQ(plan.buses[0].worst_cycle_us, direct.buses[0].worst_cycle_us);
  EXPECT_DOUBLE_EQ(plan.buses[0].feedback_deadline_us, 515.0);
  EXPECT_EQ(cycle_schedule(plan).feedback_deadline[0], 815us);
  EXPECT_NO_THROW(check_bus_plan(plan));
  EXPECT_NE(format_bus_plan(plan).find("waits 300 us longer"), std::string::npos);

  c.tunnel_delay_us = 485;  // 515 + 485 = 1000: still waiting when the next SYNC is due
  try {
    check_bus_plan(compute_bus_plan(c));
    FAIL() << "accepted";
  } catch (const BusPlanRefused& e) {
    EXPECT_NE(std::string(e.what()).find("a tunnel delay below 485 us"), std::string::npos)
        << e.what();
  }
}

// --- an independent check: every cycle of one bus, simulated frame by frame ---------------
//
// A small discrete-event model of the bus written for this test: frames with their
// worst-case bit times (from frame_timing, tested on its own), lowest identifier first when
// the bus is free, never preempted. The host queues SYNC at 0, receives each frame `delay` after
// it ends, queues its heartbeat when the feedback is complete (or at the deadline when a TPDO1
// is missing) and the RPDOs a compute window later. Every drive answers after its own latency.
// Over a grid of latencies, receive delays, missing frames and slots, the simulated end of the
// cycle never exceeds the plan and reaches it.

struct SimFrame {
  std::uint32_t id;
  double ready;
  double duration;
};

struct CycleOutcome {
  double end = 0;
  double last_feedback = 0;
};

CycleOutcome simulate_cycle(const config::DrivesConfig& c, const BusPlan& plan, int slot,
                            const std::vector<double>& latency, double delay, int missing) {
  const auto& nodes = c.buses[0].nodes;
  const double bit = 1e6 / c.buses[0].bitrate_bit_s;
  const PlanAssumptions& a = plan.assumptions;
  const double compute = static_cast<double>(a.compute_window.count()) * 1e-3;
  const double deadline = plan.buses[0].feedback_deadline_us;
  const auto worst = [&](std::uint32_t id, std::uint8_t n) {
    return bit * can::worst_case_frame_bits(id, n);
  };
  std::vector<SimFrame> queue;
  can::CanFrame sync;
  sync.id = 0x080;
  sync.dlc = plan.sync_overflow >= 2 ? 1 : 0;
  sync.data[0] = static_cast<std::uint8_t>(slot + 1);
  queue.push_back({0x080, 0, bit * can::exact_frame_bits(sync)});
  double t = 0;
  int tpdo1_left = static_cast<int>(nodes.size()) - (missing >= 0 ? 1 : 0);
  double last_feedback = 0;
  double end = 0;
  bool host_released = false;
  const auto release_host = [&](double at) {
    host_released = true;
    if (plan.host_heartbeat_slots[static_cast<std::size_t>(slot)]) {
      can::CanFrame hb;
      hb.id = 0x700u + c.host_node_id;
      hb.dlc = 1;
      hb.data[0] = 0x05;
      queue.push_back({hb.id, at, bit * can::exact_frame_bits(hb)});
    }
    for (const std::uint8_t n : nodes)
      queue.push_back({0x200u + n, at + compute, worst(0x200u + n, 4)});
  };
  if (tpdo1_left == 0) release_host(deadline);
  while (!queue.empty()) {
    double start = 1e300;
    for (const SimFrame& f : queue)
      start = std::min(start, std::max(t, f.ready));
    std::size_t best = queue.size();
    for (std::size_t i = 0; i < queue.size(); ++i) {
      if (queue[i].ready <= start && (best == queue.size() || queue[i].id < queue[best].id))
        best = i;
    }
    const SimFrame f = queue[best];
    queue.erase(queue.begin() + static_cast<std::ptrdiff_t>(best));
    t = start + f.duration;
    end = std::max(end, t);
    if (f.id == 0x080) {
      for (std::size_t k = 0; k < nodes.size(); ++k) {
        const std::uint8_t n = nodes[k];
        const double ready = t + latency[k];
        if (static_cast<int>(k) != missing)
          queue.push_back({0x180u + n, ready, worst(0x180u + n, 8)});
        if (tpdo2_sync_start(c, k) == slot + 1)
          queue.push_back({0x280u + n, ready, worst(0x280u + n, 4)});
      }
    } else if ((f.id & 0x780u) == 0x180u) {
      last_feedback = t;
      if (--tpdo1_left == 0) release_host(missing >= 0 ? deadline : t + delay);
    }
  }
  EXPECT_TRUE(host_released);
  return {end, last_feedback};
}

void check_against_simulation(const config::DrivesConfig& c, bool tight) {
  const BusPlan plan = compute_bus_plan(c);
  const std::size_t drives = c.buses[0].nodes.size();
  const double max_latency = static_cast<double>(c.sync_response_us);
  const std::vector<double> grid = {0.0, 0.5 * max_latency, max_latency};
  const double margin = c.feedback_margin_us;
  for (int slot = 0; slot < plan.slot_count(); ++slot) {
    const CycleSlot& planned = plan.buses[0].slots[static_cast<std::size_t>(slot)];
    double worst_end = 0;
    double worst_feedback = 0;
    std::vector<std::size_t> pick(drives, 0);
    for (;;) {
      std::vector<double> latency;
      for (std::size_t k = 0; k < drives; ++k)
        latency.push_back(grid[pick[k]]);
      for (const double delay : {0.0, margin}) {
        for (int missing = -1; missing < static_cast<int>(drives); ++missing) {
          const CycleOutcome o = simulate_cycle(c, plan, slot, latency, delay, missing);
          ASSERT_LE(o.end, planned.end_us + 1e-6) << "slot " << slot;
          ASSERT_LE(o.last_feedback, planned.last_feedback_us + 1e-6) << "slot " << slot;
          worst_end = std::max(worst_end, o.end);
          worst_feedback = std::max(worst_feedback, o.last_feedback);
        }
      }
      std::size_t k = 0;
      while (k < drives && ++pick[k] == grid.size())
        pick[k++] = 0;
      if (k == drives) break;
    }
    if (!tight) continue;
    EXPECT_NEAR(worst_end, planned.end_us, 1e-6) << "the plan's bound is reached, slot " << slot;
    EXPECT_NEAR(worst_feedback, planned.last_feedback_us, 1e-6) << "slot " << slot;
  }
}

TEST(BusPlan, WorstCycleBoundsAndReachesABruteForceSimulationOfTheDefaultBus) {
  check_against_simulation(one_bus({1, 2, 3}), true);
}

TEST(BusPlan, WorstCycleBoundsABruteForceSimulationOfOtherPlans) {
  config::DrivesConfig four = one_bus({4, 9, 2, 7}, 800);
  four.tpdo2_every = 3;  // more drives than slots: two TPDO2 in one cycle
  four.compute_window_us = 40;
  check_against_simulation(four, true);
  config::DrivesConfig every = one_bus({1, 2}, 500);
  every.tpdo2_every = 1;         // no stagger, no SYNC counter
  every.sync_response_us = 150;  // a TPDO2 can get ahead of a slow drive's TPDO1: not tight
  check_against_simulation(every, false);
}

}  // namespace
}  // namespace krhr::canopen
