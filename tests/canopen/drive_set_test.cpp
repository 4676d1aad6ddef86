#include "control/canopen/drive_set.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "tests/canopen/fake_drive.hpp"
#include "tests/support/alloc_counter.hpp"

namespace krhr::canopen {
namespace {

using namespace std::chrono_literals;
using test::FakeCanBus;
using test::FakeDrive;
using test::ManualClock;

constexpr double kPi = std::numbers::pi;

// The default plan: can0..can2, nodes 1..3 each, 1 kHz, TPDO2 every 5th SYNC, staggered by
// SYNC start values 1..3 (as bring-up writes them).
class DriveSetTest : public ::testing::Test {
 protected:
  DriveSetTest() { build(); }

  void build() {
    buses.clear();
    drives.clear();
    bus_ptrs.clear();
    for (int b = 0; b < 3; ++b) {
      buses.push_back(std::make_unique<FakeCanBus>("can" + std::to_string(b), clock));
      for (std::uint8_t n = 1; n <= 3; ++n) {
        auto d = std::make_unique<FakeDrive>(n);
        d->nmt = NmtState::kOperational;
        d->od[FakeDrive::key(0x1801, 2)].value = 5;
        d->od[FakeDrive::key(0x1801, 6)].value = n;
        d->heartbeat_every_syncs = 10;
        buses.back()->nodes.push_back(d.get());
        drives.push_back(std::move(d));
      }
      bus_ptrs.push_back(buses.back().get());
    }
    set = std::make_unique<DriveSet>(bus_ptrs, config, clock);
  }

  // Advances to the start of the next 1 ms period, whatever the wait consumed.
  void next_period(std::chrono::nanoseconds cycle_start) {
    clock.advance(cycle_start + 1ms - clock.now());
  }

  CollectResult run_cycle() {
    const auto start = clock.now();
    set->begin_cycle();
    const CollectResult r = set->collect_feedback();
    (void)set->send_commands(zero_torques);
    next_period(start);
    return r;
  }

  bool has_event(DriveEventKind kind, int drive = -2) const {
    for (const DriveEvent& e : set->events().items()) {
      if (e.kind == kind && (drive == -2 || e.drive == drive)) return true;
    }
    return false;
  }

  ManualClock clock;
  config::DrivesConfig config;
  std::vector<std::unique_ptr<FakeCanBus>> buses;
  std::vector<std::unique_ptr<FakeDrive>> drives;
  std::vector<can::CanBus*> bus_ptrs;
  std::unique_ptr<DriveSet> set;
  std::array<double, 9> zero_torques{};
};

TEST_F(DriveSetTest, BeginCycleSendsSyncOnEveryBusFirst) {
  set->begin_cycle();
  for (const auto& b : buses) {
    ASSERT_GE(b->sent.size(), 1u);
    EXPECT_EQ(b->sent[0].id, 0x080u);
    EXPECT_EQ(b->sent[0].dlc, 1) << "with the SYNC counter (0x1019 = tpdo2_every)";
    EXPECT_EQ(b->sent[0].data[0], 1);
  }
}

TEST_F(DriveSetTest, TheSyncCounterRunsOneToFiveAndStaggersTpdo2) {
  for (int cycle = 1; cycle <= 15; ++cycle) {
    (void)run_cycle();
    EXPECT_EQ(set->sync_counter(), (cycle - 1) % 5 + 1);
    int status = 0;
    for (std::size_t i = 0; i < 3; ++i)  // the drives of can0
      status += set->feedback(i).status_fresh ? 1 : 0;
    EXPECT_EQ(status, (cycle - 1) % 5 < 3 ? 1 : 0)
        << "one TPDO2 per cycle at most, cycle " << cycle;
    if ((cycle - 1) % 5 < 3) {
      EXPECT_TRUE(set->feedback(static_cast<std::size_t>((cycle - 1) % 5)).status_fresh);
    }
  }
}

TEST_F(DriveSetTest, FreshFeedbackIsDecodedToSiUnits) {
  drives[4]->position = 4096;    // a quarter turn
  drives[4]->velocity = -60000;  // -60 rpm
  drives[4]->torque_actual = -1000;
  for (int i = 0; i < 2; ++i)
    (void)run_cycle();  // drive 4 = can1 node 2: TPDO2 at SYNC counter 2
  const DriveFeedback& fb = set->feedback(4);
  EXPECT_TRUE(fb.fresh);
  EXPECT_TRUE(fb.status_fresh);
  EXPECT_DOUBLE_EQ(fb.position_rad, kPi / 2);
  EXPECT_DOUBLE_EQ(fb.velocity_rad_s, -2 * kPi);
  EXPECT_DOUBLE_EQ(fb.torque_Nm, -0.513);
  EXPECT_EQ(fb.state, Cia402State::kSwitchOnDisabled);
  EXPECT_EQ(set->controlwords()[4], 0x06);  // disabled request: shutdown
  EXPECT_EQ(fb.fresh_cycles, 2u);
  EXPECT_EQ(fb.stale_cycles, 0u);
}

TEST_F(DriveSetTest, AllFreshFeedbackNeedsNoWaiting) {
  const auto start = clock.now();
  set->begin_cycle();
  EXPECT_EQ(set->collect_feedback(), CollectResult::kAllFresh);
  EXPECT_EQ(clock.now(), start);
}

TEST_F(DriveSetTest, MissingPdoWaitsOnlyUntilTheDeadlineOfTheBusPlan) {
  drives[7]->send_tpdo1 = false;
  const auto start = clock.now();
  set->begin_cycle();
  EXPECT_EQ(set->collect_feedback(), CollectResult::kHolding);
  // The plan's worst-case arrival of the last TPDO1 plus the margin (bus_plan_test): SYNC with
  // counter 59 us + drive latency 40 us + 3 x 132 us + 20 us = 515 us.
  EXPECT_EQ(clock.now() - start, 515us);
  EXPECT_EQ(set->bus_timing(2).deadline, 515us);
  EXPECT_FALSE(set->feedback(7).fresh);
  EXPECT_TRUE(set->feedback(6).fresh);
  EXPECT_TRUE(set->feedback(8).fresh);
}

TEST_F(DriveSetTest, MissingPdoHoldsTheLastFeedbackForFiveCyclesThenFaults) {
  drives[2]->position = 1000;
  (void)run_cycle();
  drives[2]->send_tpdo1 = false;
  drives[2]->position = 2000;  // not sent
  for (int missed = 1; missed <= 5; ++missed) {
    EXPECT_EQ(run_cycle(), CollectResult::kHolding) << missed;
    const DriveFeedback& fb = set->feedback(2);
    EXPECT_FALSE(fb.fresh);
    EXPECT_EQ(fb.missed_cycles, static_cast<std::uint32_t>(missed));
    EXPECT_EQ(fb.position_counts, 1000) << "last feedback held";
    EXPECT_FALSE(fb.feedback_lost);
  }
  EXPECT_EQ(run_cycle(), CollectResult::kFault);
  EXPECT_TRUE(set->feedback(2).feedback_lost);
  EXPECT_TRUE(has_event(DriveEventKind::kFeedbackLost, 2));
  EXPECT_EQ(run_cycle(), CollectResult::kFault);
  EXPECT_FALSE(has_event(DriveEventKind::kFeedbackLost)) << "reported once";
  EXPECT_EQ(set->feedback(2).stale_cycles, 7u);
  EXPECT_EQ(set->feedback(2).fresh_cycles, 1u);
  EXPECT_EQ(set->feedback(1).fresh_cycles, 8u);
  // Back again: fresh, but the fault stays latched until fault_reset().
  drives[2]->send_tpdo1 = true;
  EXPECT_EQ(run_cycle(), CollectResult::kFault);
  EXPECT_EQ(set->feedback(2).position_counts, 2000);
  set->fault_reset();
  EXPECT_EQ(run_cycle(), CollectResult::kAllFresh);
}

TEST_F(DriveSetTest, TpdoArrivingAfterItsDeadlineIsCountedLateAndHeldForTheNextCycle) {
  (void)run_cycle();
  can::CanFrame late;
  late.id = 0x181;  // drive 0
  late.dlc = 8;
  late.data[0] = 0x55;
  buses[0]->push_rx(late);  // after the previous collect: late
  drives[0]->send_tpdo1 = false;
  set->begin_cycle();
  EXPECT_EQ(set->feedback(0).late_frames, 1u);
  EXPECT_EQ(set->bus_timing(0).late_frames, 1u);
  EXPECT_FALSE(set->feedback(0).fresh);
  EXPECT_EQ(set->feedback(0).position_counts, 0x55) << "the late values are the held ones";
  EXPECT_EQ(set->collect_feedback(), CollectResult::kHolding);
  EXPECT_EQ(set->feedback(0).position_counts, 0x55);
  EXPECT_EQ(set->feedback(0).missed_cycles, 1u) << "its own cycle still missed it";
  drives[0]->send_tpdo1 = true;
  (void)set->send_commands(zero_torques);
  next_period(clock.now() - 515us);
  (void)run_cycle();
  EXPECT_TRUE(set->feedback(0).fresh);
  EXPECT_EQ(set->feedback(0).position_counts, 0);
  EXPECT_EQ(set->feedback(0).late_frames, 1u);
}

TEST_F(DriveSetTest, ADriveAlwaysLateFaultsAfterTheAllowedCyclesNamingLateness) {
  drives[5]->send_tpdo1 = false;
  for (int k = 0; k < 8; ++k) {
    const auto start = clock.now();
    set->begin_cycle();
    const CollectResult r = set->collect_feedback();
    // Its TPDO1 comes, but only after the deadline: the next cycle takes it as late.
    can::CanFrame f;
    f.id = 0x183;  // can1 node 3 = drive 5
    f.dlc = 8;
    f.data[0] = static_cast<std::uint8_t>(k);
    buses[1]->push_rx(f);
    (void)set->send_commands(zero_torques);
    next_period(start);
    if (k < 5) {
      EXPECT_NE(r, CollectResult::kFault) << k;
    }
    if (k == 5) {
      EXPECT_EQ(r, CollectResult::kFault);
      bool named = false;
      for (const DriveEvent& e : set->events().items()) {
        if (e.kind == DriveEventKind::kFeedbackLost && e.drive == 5)
          named = e.text.find("late") != std::string_view::npos;
      }
      EXPECT_TRUE(named) << "the fault says the feedback was late, not missing";
    }
  }
  EXPECT_EQ(set->feedback(5).late_frames, 7u);
  EXPECT_TRUE(set->feedback(5).feedback_lost);
  EXPECT_EQ(set->feedback(5).position_counts, 6) << "the latest late values";
}

TEST_F(DriveSetTest, MeasuresWhenTheLastFeedbackOfEachBusArrived) {
  (void)run_cycle();
  for (std::size_t b = 0; b < 3; ++b) {
    // The fake bus tells no arrival time: the host's clock when read, here the cycle start.
    EXPECT_EQ(set->bus_timing(b).last_arrival, 0ns);
    EXPECT_EQ(set->bus_timing(b).max_arrival, 0ns);
    EXPECT_EQ(set->bus_timing(b).complete_cycles, 1u);
  }
  drives[0]->send_tpdo1 = false;
  (void)run_cycle();
  EXPECT_EQ(set->bus_timing(0).complete_cycles, 1u);
  EXPECT_EQ(set->bus_timing(1).complete_cycles, 2u);
}

TEST_F(DriveSetTest, EmcyBootUpAndBusConditionsBecomeEvents) {
  set->begin_cycle();
  buses[1]->push_rx(test::frame(0x082, {0x11, 0x86, 0x01, 0, 0, 0, 0, 0}));
  buses[2]->push_rx(test::frame(0x703, {0x00}));
  buses[0]->push_event({can::BusEventKind::kErrorPassive, 7});
  (void)set->collect_feedback();
  ASSERT_GE(set->events().size(), 3u);
  bool emcy = false, boot = false, bus = false;
  for (const DriveEvent& e : set->events().items()) {
    if (e.kind == DriveEventKind::kEmcy) {
      emcy = true;
      EXPECT_EQ(e.drive, 4);  // can1 node 2
      EXPECT_EQ(e.node_id, 2);
      EXPECT_EQ(e.code, 0x8611u);
      EXPECT_EQ(e.detail, 0x01u);
      EXPECT_EQ(e.text, "following error");
    } else if (e.kind == DriveEventKind::kBootUp) {
      boot = true;
      EXPECT_EQ(e.drive, 8);
    } else if (e.kind == DriveEventKind::kBus) {
      bus = true;
      EXPECT_EQ(e.bus, 0);
      EXPECT_EQ(e.code, static_cast<std::uint32_t>(can::BusEventKind::kErrorPassive));
      EXPECT_EQ(e.text, "error passive");
    }
  }
  EXPECT_TRUE(emcy && boot && bus);
  EXPECT_TRUE(set->feedback(8).rebooted);
}

TEST_F(DriveSetTest, BusOffIsReportedAndNotWaitedOn) {
  buses[1]->push_event({can::BusEventKind::kBusOff, 0});
  for (auto* d : {drives[3].get(), drives[4].get(), drives[5].get()})
    d->send_tpdo1 = false;
  const auto start = clock.now();
  set->begin_cycle();
  (void)set->collect_feedback();
  EXPECT_TRUE(set->bus_fault());
  EXPECT_EQ(clock.now(), start) << "nothing to wait for on a bus that is off";
  buses[1]->push_event({can::BusEventKind::kBusRestarted, 0});
  set->begin_cycle();
  EXPECT_FALSE(set->bus_fault());
}

TEST_F(DriveSetTest, DriveHeartbeatsAreNotWatchedWhenTheyAreOffInOperation) {
  drives[5]->heartbeat_every_syncs = 0;
  for (int i = 0; i < 60; ++i)
    (void)run_cycle();
  EXPECT_FALSE(set->feedback(5).heartbeat_lost) << "the feedback PDOs supervise the drive";
}

TEST_F(DriveSetTest, HeartbeatLossIsDetectedWithinThreePeriods) {
  config.drive_heartbeats_in_operation = true;
  build();
  for (int i = 0; i < 30; ++i) {
    (void)run_cycle();
    EXPECT_FALSE(has_event(DriveEventKind::kHeartbeatLost));
  }
  EXPECT_EQ(set->feedback(5).nmt, NmtState::kOperational);
  drives[5]->heartbeat_every_syncs = 0;  // last heartbeat was on SYNC 30
  int detected_after = -1;
  for (int k = 1; k <= 40 && detected_after < 0; ++k) {
    (void)run_cycle();
    if (has_event(DriveEventKind::kHeartbeatLost, 5)) detected_after = k;
  }
  ASSERT_GT(detected_after, 0);
  EXPECT_GT(detected_after, 20);  // 2 periods of 10 ms allowed...
  EXPECT_LE(detected_after, 30);  // ...detected within 3
  EXPECT_TRUE(set->feedback(5).heartbeat_lost);
}

TEST_F(DriveSetTest, HostHeartbeatGoesOutOncePerPeriodOnEveryBusInCyclesWithoutTpdo2) {
  for (int i = 0; i < 100; ++i)
    (void)run_cycle();
  for (const auto& b : buses) {
    int n = 0;
    std::uint8_t counter = 0;
    int cycle = 0;
    int previous_cycle = -1;
    for (std::size_t k = 0; k < b->sent.size(); ++k) {
      const can::CanFrame& f = b->sent[k];
      if (f.id == 0x080) {
        counter = f.data[0];
        ++cycle;
      }
      if (f.id != 0x77F) continue;
      ++n;
      EXPECT_GE(counter, 4) << "SYNC counter 4 or 5: no TPDO2 in that cycle";
      if (previous_cycle >= 0) {
        EXPECT_EQ(cycle - previous_cycle, 10) << "every 10th cycle";
      }
      previous_cycle = cycle;
      // After the feedback, before the commands of its cycle.
      ASSERT_LT(k + 1, b->sent.size());
      EXPECT_EQ(b->sent[k + 1].id & 0x780u, 0x200u);
    }
    EXPECT_EQ(n, 10);
  }
}

TEST_F(DriveSetTest, CommandsAreOneRpdoPerDriveWithControlwordAndPerMilleTorque) {
  set->begin_cycle();
  (void)set->collect_feedback();
  std::array<double, 9> torque{};
  std::array<std::uint16_t, 9> cw{};
  for (std::size_t i = 0; i < 9; ++i) {
    torque[i] = 0.0513 * static_cast<double>(i);  // 100 per mille steps
    cw[i] = static_cast<std::uint16_t>(0x0F + i);
  }
  torque[8] = -1.03;
  EXPECT_EQ(set->send_commands(torque, cw), SendResult::kOk);
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(drives[i]->pending_cw, 0x0F + i);
    EXPECT_EQ(drives[i]->last_torque, i == 8 ? -2008 : static_cast<std::int16_t>(100 * i)) << i;
  }
  const can::CanFrame& f = buses[2]->sent.back();
  EXPECT_EQ(f.id, 0x203u);
  EXPECT_EQ(f.dlc, 4);
}

TEST_F(DriveSetTest, BadCommandsAreRefusedOrZeroed) {
  std::array<double, 3> short_span{};
  const auto rpdos_before = drives[0]->rpdos;
  EXPECT_EQ(set->send_commands(short_span), SendResult::kBadInput);
  EXPECT_EQ(drives[0]->rpdos, rpdos_before);
  std::array<double, 9> torque{};
  torque[1] = std::nan("");
  drives[1]->last_torque = 77;
  EXPECT_EQ(set->send_commands(torque), SendResult::kBadInput);
  EXPECT_EQ(drives[1]->last_torque, 0);
}

TEST_F(DriveSetTest, FailedSendIsCountedAndReported) {
  set->begin_cycle();
  buses[0]->send_result = can::SendResult::kTxQueueFull;
  EXPECT_EQ(set->send_commands(zero_torques), SendResult::kSendFailed);
  EXPECT_EQ(set->send_failures(), 3u);
  EXPECT_TRUE(has_event(DriveEventKind::kSendFailed, 0));
}

TEST_F(DriveSetTest, EnableIsRefusedUntilPositionsAreReferencedAtTheParkingPose) {
  EXPECT_EQ(set->enable(), EnableResult::kPositionsUnknown);
  EXPECT_FALSE(set->reference_at_parking_pose()) << "no feedback yet";
  drives[1]->position = 123456;
  (void)run_cycle();
  ASSERT_TRUE(set->reference_at_parking_pose());
  EXPECT_TRUE(set->positions_referenced());
  EXPECT_DOUBLE_EQ(set->feedback(1).position_rad, 1.22193054);  // parking pose th_12
  drives[1]->position = 123456 + 4096;
  (void)run_cycle();
  EXPECT_NEAR(set->feedback(1).position_rad, 1.22193054 + kPi / 2, 1e-12);
  EXPECT_EQ(set->enable(), EnableResult::kOk);
}

TEST_F(DriveSetTest, ReferencedPositionIsContinuousAcrossTheCounterWrap) {
  drives[0]->position = 2'147'483'000;
  (void)run_cycle();
  set->set_position_reference(0, 2'147'483'000, 0.5);
  drives[0]->position = static_cast<std::int32_t>(2'147'483'000u + 1000u);  // wraps negative
  (void)run_cycle();
  EXPECT_NEAR(set->feedback(0).position_rad, 0.5 + 1000 * 2 * kPi / 16384, 1e-12);
}

TEST_F(DriveSetTest, EnableRunsTheCiA402SequenceThroughTheRpdo) {
  (void)run_cycle();
  ASSERT_TRUE(set->reference_at_parking_pose());
  ASSERT_EQ(set->enable(), EnableResult::kOk);
  int cycles = 0;
  while (!set->feedback(8).enabled() && cycles < 100) {
    (void)run_cycle();
    ++cycles;
  }
  for (std::size_t i = 0; i < 9; ++i)
    EXPECT_TRUE(set->feedback(i).enabled()) << i;
  EXPECT_LE(cycles, 20) << "three transitions, statusword every 5th cycle";
  EXPECT_EQ(set->controlwords()[0], 0x0F);
}

TEST_F(DriveSetTest, DriveFaultIsResetByABit7EdgeAndNeedsANewEnable) {
  (void)run_cycle();
  ASSERT_TRUE(set->reference_at_parking_pose());
  ASSERT_EQ(set->enable(), EnableResult::kOk);
  for (int i = 0; i < 20; ++i)
    (void)run_cycle();
  ASSERT_TRUE(set->feedback(3).enabled());
  drives[3]->fault();
  CollectResult r = CollectResult::kAllFresh;
  for (int i = 0; i < 6 && r != CollectResult::kFault; ++i)
    r = run_cycle();
  EXPECT_EQ(r, CollectResult::kFault);
  EXPECT_TRUE(set->feedback(3).drive_fault());
  EXPECT_TRUE(has_event(DriveEventKind::kStateChange, 3));
  EXPECT_EQ(set->controlwords()[3], 0x00);

  set->fault_reset();
  (void)run_cycle();
  EXPECT_EQ(drives[3]->pending_cw, 0x80) << "rising edge after 0x00";
  for (int i = 0; i < 10; ++i)
    (void)run_cycle();
  EXPECT_FALSE(set->feedback(3).drive_fault());
  EXPECT_FALSE(set->feedback(3).enabled()) << "no motion resumes by itself";
  ASSERT_EQ(set->enable(), EnableResult::kOk);
  for (int i = 0; i < 20; ++i)
    (void)run_cycle();
  EXPECT_TRUE(set->feedback(3).enabled());
}

TEST_F(DriveSetTest, TheCycleAllocatesNothing) {
  for (auto& b : buses)
    b->record_sent = false;
  (void)run_cycle();
  ASSERT_TRUE(set->reference_at_parking_pose());
  ASSERT_EQ(set->enable(), EnableResult::kOk);
  for (int i = 0; i < 50; ++i)
    (void)run_cycle();
  drives[2]->send_tpdo1 = false;  // include the holding and fault paths
  buses[0]->push_rx(test::frame(0x081, {0x10, 0x23, 0x02, 0, 0, 0, 0, 0}));
  const krhr::test::AllocationCounter counter;
  std::uint64_t events = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto start = clock.now();
    set->begin_cycle();
    (void)set->collect_feedback();
    events += set->events().size();
    (void)set->send_commands(zero_torques);
    next_period(start);
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_GT(events, 0u);
}

TEST(DriveSetConstruction, RefusesBusesThatDoNotMatchTheConfiguration) {
  ManualClock clock;
  FakeCanBus a("can0", clock), b("vcan1", clock), c("can2", clock);
  std::vector<can::CanBus*> buses{&a, &b, &c};
  const config::DrivesConfig config;
  EXPECT_THROW((void)DriveSet(buses, config, clock), std::invalid_argument);
  buses.pop_back();
  EXPECT_THROW((void)DriveSet(buses, config, clock), std::invalid_argument);
}

}  // namespace
}  // namespace krhr::canopen
