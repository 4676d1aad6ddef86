// The station on simulated buses with real timing: the cycle fits the bus plan, feedback
// arrives before the plan's deadline, late feedback is counted and used, and the --can-trace
// file looks like one taken on a real bus. Everything runs on simulated time (stepped).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "control/can/can_trace.hpp"
#include "control/can/frame_timing.hpp"
#include "tests/station/station_fixture.hpp"

namespace {

using namespace std::chrono_literals;
using krhr::controller::Mode;
using krhr::test::default_sim_settings;

TEST(StationBusTiming, ThreeSecondsAtTheDefaultPlanBringNoLateFeedbackAndNoFault) {
  krhr::rt::Station station(default_sim_settings());
  station.run_for(3.0);
  const krhr::rt::StateSnapshot s = station.channels().state.load();
  EXPECT_EQ(s.mode, Mode::kHold);
  EXPECT_EQ(s.fault_code, 0);
  auto& drives = station.drives();
  for (std::size_t i = 0; i < drives.size(); ++i) {
    const auto& fb = drives.feedback(i);
    EXPECT_EQ(fb.late_frames, 0u) << "drive " << i;
    EXPECT_EQ(fb.stale_cycles, 0u) << "drive " << i;
    EXPECT_FALSE(fb.host_fault()) << "drive " << i;
    EXPECT_FALSE(fb.drive_fault()) << "drive " << i;
  }
  const krhr::canopen::BusPlan& plan = station.bus_plan();
  ASSERT_EQ(drives.bus_count(), 3u);
  ASSERT_EQ(s.bus_timing_count, 3);
  for (std::size_t b = 0; b < 3; ++b) {
    const auto& t = drives.bus_timing(b);
    EXPECT_EQ(t.late_frames, 0u);
    EXPECT_EQ(t.complete_cycles, 3000u) << "every cycle complete before its deadline";
    EXPECT_EQ(t.deadline, 515us) << "the plan's worst-case arrival + margin";
    // SYNC (58 us at least) + drive latency (40 us) + three TPDO1s (111 us at least each).
    EXPECT_GE(t.max_arrival, 58us + 40us + 3 * 111us);
    EXPECT_LE(t.max_arrival, t.deadline);
    EXPECT_LE(1e-3 * static_cast<double>(t.max_arrival.count()),
              plan.buses[b].slots[0].last_feedback_us);
    EXPECT_DOUBLE_EQ(s.bus_timing[b].feedback_deadline_us, 515.0);
    EXPECT_DOUBLE_EQ(s.bus_timing[b].worst_cycle_us, plan.buses[b].worst_cycle_us);
    EXPECT_EQ(s.bus_timing[b].late_frames, 0u);
    EXPECT_GT(s.bus_timing[b].last_feedback_us, 0.0);
    std::printf(
        "[ figures ] %s: last feedback PDO at most %.1f us after SYNC (latest of the last 100 "
        "cycles %.1f us); deadline %.1f us; plan's worst case %.1f us; bus load %.1f %%\n",
        plan.buses[b].name.c_str(), 1e-3 * static_cast<double>(t.max_arrival.count()),
        s.bus_timing[b].last_feedback_us, 1e-3 * static_cast<double>(t.deadline.count()),
        plan.buses[b].slots[0].last_feedback_us, 100.0 * s.bus_load[b]);
  }
}

TEST(StationBusTiming, FeedbackLaterThanTheDeadlineIsCountedUsedAndFaultsOnlyWhenItPersists) {
  krhr::rt::Station station(default_sim_settings());
  station.run_for(0.2);
  ASSERT_EQ(station.channels().state.load().mode, Mode::kHold);
  // Every 10th TPDO1 of can0 node 3 (drive 2) is held back 450 us: it then ends near 700 us,
  // past the 515 us deadline and before the next SYNC.
  std::uint64_t tpdo1 = 0;
  std::uint64_t held = 0;
  station.sim()->virtual_buses()[0]->set_hook([&](const krhr::can::CanFrame& f) {
    if (f.id != 0x183 || ++tpdo1 % 10 != 0) return krhr::can::HookDecision{};
    ++held;
    return krhr::can::HookDecision{krhr::can::HookAction::kDelay, 450us};
  });
  station.run_for(1.0);
  auto& drives = station.drives();
  EXPECT_EQ(held, 100u);
  // The last one may still be on its way.
  EXPECT_GE(drives.feedback(2).late_frames, held - 1);
  EXPECT_LE(drives.feedback(2).late_frames, held);
  EXPECT_EQ(drives.bus_timing(0).late_frames, drives.feedback(2).late_frames);
  EXPECT_EQ(drives.feedback(2).stale_cycles, held) << "each was missing from its own cycle";
  EXPECT_EQ(drives.bus_timing(1).late_frames, 0u);
  EXPECT_EQ(station.channels().state.load().mode, Mode::kHold) << "one cycle late: held";
  EXPECT_FALSE(drives.feedback(2).feedback_lost);

  // Every TPDO1 of that drive late: it cannot be used for control; fault after 5 cycles.
  station.sim()->virtual_buses()[0]->set_hook([](const krhr::can::CanFrame& f) {
    return f.id == 0x183 ? krhr::can::HookDecision{krhr::can::HookAction::kDelay, 450us}
                         : krhr::can::HookDecision{};
  });
  station.run_cycles(10);
  const auto s = station.channels().state.load();
  EXPECT_EQ(s.mode, Mode::kFault);
  EXPECT_EQ(s.fault_code, static_cast<std::uint16_t>(krhr::controller::FaultCode::kDriveSilent));
  EXPECT_TRUE(drives.feedback(2).feedback_lost);
}

TEST(StationBusTiming, ThePlanIsRefusedWhenItsWorstCycleIsAboveNinetyPercent) {
  auto settings = default_sim_settings();
  settings.drives.compute_window_us = 150;  // 942 us of 1000
  try {
    krhr::rt::Station station(settings);
    FAIL() << "accepted";
  } catch (const krhr::canopen::BusPlanRefused& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("94.2 %"), std::string::npos) << what;
    EXPECT_NE(what.find("compute window of at most 108 us"), std::string::npos) << what;
  }
}

TEST(StationBusTiming, TheSimulatedTraceLooksLikeOneTakenOnARealBus) {
  const auto path = std::filesystem::temp_directory_path() / "krhr_station_bus_trace.log";
  {
    auto settings = default_sim_settings();
    settings.can_trace_path = path.string();
    krhr::rt::Station station(settings);
    station.run_for(0.1);
  }
  std::ifstream in(path);
  std::string line;
  std::map<std::string, std::vector<krhr::can::CandumpRecord>> buses;
  while (std::getline(in, line))
    buses[krhr::can::parse_candump_line(line).interface_name].push_back(
        krhr::can::parse_candump_line(line));
  ASSERT_EQ(buses.size(), 3u);
  for (const auto& [name, records] : buses) {
    ASSERT_GT(records.size(), 100u * 7) << name << ": SYNC, TPDOs and RPDOs of 100 cycles";
    std::size_t tpdo_after_sync = 0;
    for (std::size_t i = 1; i < records.size(); ++i) {
      const auto& f = records[i].frame;
      const auto gap = records[i].time - records[i - 1].time;
      // Each frame ends at least its own bit time after the previous one ended.
      ASSERT_GE(gap, krhr::can::frame_duration(f, 1'000'000)) << name << " line " << i;
      if ((f.id & 0x780u) == 0x180u && records[i - 1].frame.id == 0x080u) {
        // The first TPDO1 after a SYNC: the drive's 40 us latency, then its own bits.
        EXPECT_GE(gap, 40us + krhr::can::frame_duration(f, 1'000'000)) << name;
        ++tpdo_after_sync;
      }
    }
    EXPECT_GE(tpdo_after_sync, 100u) << name;
  }
  std::filesystem::remove(path);
}

}  // namespace
