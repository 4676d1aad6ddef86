// Injected faults of the simulated drive and the frames they produce.
#include "control/sim/drive_faults.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <utility>
#include <vector>

#include "tests/sim/drive_test_bench.hpp"

namespace krhr::sim::test {
namespace {

using namespace std::chrono_literals;

TEST(DriveFaults, BuildsEmcyFramesAsCodeRegisterAndFiveManufacturerBytes) {
  EXPECT_EQ(make_emcy_frame(0x085, 0x2310, 0x03, {1, 2, 3, 4, 5}),
            frame(0x085, {0x10, 0x23, 0x03, 1, 2, 3, 4, 5}));
}

TEST(DriveFaults, KeepsAFaultUntilResetAndAWarningOnlyWhileItsCauseLasts) {
  DriveErrors errors;
  EXPECT_TRUE(errors.raise(ErrorSource::kGeneric, {0x1000, 0x80, {}, false}));
  EXPECT_FALSE(errors.raise(ErrorSource::kGeneric, {0x1000, 0x80, {}, false})) << "no repeat";
  EXPECT_TRUE(errors.raise(ErrorSource::kOvercurrent, {0x2310, 0x02, {}, true}));
  EXPECT_EQ(errors.error_register(), 0x83);
  EXPECT_EQ(errors.error_code(), 0x2310) << "the fault wins over the newer-or-older warning";
  EXPECT_TRUE(errors.resolve(ErrorSource::kGeneric));
  EXPECT_FALSE(errors.resolve(ErrorSource::kOvercurrent)) << "faults latch";
  EXPECT_TRUE(errors.fault_active());
  EXPECT_FALSE(errors.fault_cause_present());
  EXPECT_TRUE(errors.reset_faults());
  EXPECT_EQ(errors.error_register(), 0);
  EXPECT_EQ(errors.error_code(), 0);
}

TEST(SimDriveFaults, OvercurrentSendsEmcy2310AndFaultsTheDrive) {
  DriveBench bench(quiet_config());
  bench.enable_torque_mode();
  bench.rpdo1(0x0F, 1000);
  bench.sync();
  ASSERT_GT(bench.drive().applied_torque_Nm(), 0.5);
  bench.drain();

  bench.drive().set_fault(InjectedFault::kOvercurrent, true);
  auto frames = bench.drain();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], frame(0x081, {0x10, 0x23, 0x03, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.drive().applied_torque_Nm(), 0.0);
  bench.advance(1ms);
  bench.drain();
  bench.sync();
  const auto tpdo2 = bench.drain(0x281);
  ASSERT_EQ(tpdo2.size(), 1u);
  EXPECT_TRUE(matches(static_cast<std::uint16_t>(le(tpdo2[0], 0, 2)), kFault));
  EXPECT_EQ(bench.read(0x603F), 0x2310u);
  EXPECT_EQ(bench.read(0x1001), 0x03u);

  bench.controlword(0x80);
  EXPECT_TRUE(matches(bench.statusword(), kFault)) << "reset refused while overcurrent lasts";
  bench.controlword(0x00);
  bench.drive().set_fault(InjectedFault::kOvercurrent, false);
  EXPECT_TRUE(bench.drain().empty()) << "a latched fault sends nothing when its cause goes";
  bench.send(bench.sdo_request(0x2B, 0x6040, 0, 0x80));
  frames = bench.drain();
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0], frame(0x081, {0x00, 0x00, 0x00, 0, 0, 0, 0, 0})) << "error reset";
  EXPECT_EQ(frames[1].id, 0x581u) << "then the SDO answer";
  EXPECT_TRUE(matches(bench.statusword(), kSwitchOnDisabled));
  EXPECT_EQ(bench.read(0x603F), 0u);
  EXPECT_EQ(bench.read(0x1001), 0u);
}

TEST(SimDriveFaults, GenericErrorIsAWarningUnlessItCausesAFault) {
  DriveBench bench(quiet_config());
  bench.enable_torque_mode();
  bench.drive().raise_error(DriveError{0x4210, 0x08, {0xDE, 0xAD, 0xBE, 0xEF, 0x01}, false});
  auto frames = bench.drain();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], frame(0x081, {0x10, 0x42, 0x09, 0xDE, 0xAD, 0xBE, 0xEF, 0x01}));
  const std::uint16_t sw = bench.statusword();
  EXPECT_TRUE(matches(sw, kOperationEnabled));
  EXPECT_NE(sw & 0x0080, 0) << "warning";
  EXPECT_EQ(bench.read(0x603F), 0x4210u);
  EXPECT_EQ(bench.read(0x1001), 0x09u);
  bench.drain();
  bench.drive().clear_error();
  frames = bench.drain();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], frame(0x081, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.statusword() & 0x0080, 0);

  bench.drive().raise_error(DriveError{0x5000, 0x01, {}, true});
  EXPECT_EQ(le(bench.drain().at(0), 0, 2), 0x5000u);
  EXPECT_TRUE(matches(bench.statusword(), kFaultReactionActive));
}

TEST(SimDriveFaults, SilenceStopsEveryFrameInAndOut) {
  SimDriveConfig config = quiet_config();
  DriveBench bench(config);
  ASSERT_EQ(bench.write_u16(0x1017, 0, 10), 0u);
  bench.start();
  bench.drain();
  bench.drive().set_fault(InjectedFault::kSilence, true);
  bench.sync();
  bench.send(bench.sdo_request(0x40, 0x1000, 0));
  bench.advance(100ms);
  bench.nmt(0x02);
  bench.drive().set_fault(InjectedFault::kOvercurrent, true);
  EXPECT_TRUE(bench.drain().empty());
  bench.drive().set_fault(InjectedFault::kOvercurrent, false);
  bench.drive().set_fault(InjectedFault::kSilence, false);
  EXPECT_EQ(bench.drive().nmt_state(), NmtState::kOperational) << "the stop was not received";
  bench.sync();
  EXPECT_EQ(bench.drain().size(), 2u);
  bench.advance(10ms);
  EXPECT_EQ(bench.drain(0x701).size(), 1u);
}

TEST(SimDriveFaults, HeartbeatLossStopsOnlyTheHeartbeats) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u16(0x1017, 0, 10), 0u);
  bench.start();
  bench.drain();
  bench.drive().set_fault(InjectedFault::kHeartbeatLoss, true);
  bench.advance(100ms);
  EXPECT_TRUE(bench.drain(0x701).empty());
  bench.sync();
  EXPECT_EQ(bench.drain().size(), 2u) << "PDOs still flow";
  EXPECT_EQ(bench.read(0x1000), 0x00020192u) << "SDO still answers";
  bench.drive().set_fault(InjectedFault::kHeartbeatLoss, false);
  bench.advance(100ms);
  EXPECT_EQ(bench.drain(0x701).size(), 10u);
}

TEST(SimDriveFaults, StuckPositionFreezesTheEncoderAndLosesTheCountsMeanwhile) {
  DriveBench bench(quiet_config());
  bench.start();
  constexpr double kCount = 2.0 * 3.14159265358979323846 / 16384.0;
  const auto feedback = [&] {
    bench.drain();
    bench.sync();
    const auto f = bench.drain(0x181).at(0);
    return std::pair{static_cast<std::int32_t>(le(f, 0, 4)),
                     static_cast<std::int32_t>(le(f, 4, 4))};
  };
  bench.drive().set_motor_state(100.5 * kCount, 10.0);
  EXPECT_EQ(feedback().first, 100);
  bench.drive().set_fault(InjectedFault::kStuckPosition, true);
  bench.drive().set_motor_state(300.5 * kCount, 10.0);
  EXPECT_EQ(feedback(), (std::pair{100, 0})) << "frozen, velocity 0";
  bench.drive().set_fault(InjectedFault::kStuckPosition, false);
  bench.drive().set_motor_state(310.5 * kCount, 10.0);
  const auto [position, velocity] = feedback();
  EXPECT_EQ(position, 110) << "200 counts lost";
  EXPECT_EQ(velocity, 95);
}

TEST(SimDriveFaults, EncoderNoiseAddsReproducibleSpuriousCountsThatTheVelocitySeesToo) {
  const auto run = [] {
    DriveBench bench(quiet_config());
    bench.disable_unused_pdos();  // as the station does: only synchronous TPDOs sample
    bench.start();
    std::vector<std::pair<std::int32_t, std::int32_t>> out;
    bench.drive().set_motor_state(0.0, 0.0);
    for (int i = 0; i < 40; ++i) {
      if (i == 10) bench.drive().set_encoder_noise(24.0);
      if (i == 30) bench.drive().set_encoder_noise(0.0);
      bench.drain();
      bench.advance(1ms);
      bench.sync();
      const auto f = bench.drain(0x181).at(0);
      out.emplace_back(static_cast<std::int32_t>(le(f, 0, 4)),
                       static_cast<std::int32_t>(le(f, 4, 4)));
    }
    return out;
  };
  const auto a = run();
  EXPECT_EQ(a, run()) << "a fixed seed: the same noise every run";
  int noisy = 0;
  for (int i = 0; i < 40; ++i) {
    const bool on = i >= 10 && i < 30;
    if (!on) {
      EXPECT_EQ(a[static_cast<std::size_t>(i)].first, 0) << i;
      continue;
    }
    noisy += a[static_cast<std::size_t>(i)].first != 0 ? 1 : 0;
    EXPECT_LT(std::abs(a[static_cast<std::size_t>(i)].first), 6 * 24) << i;
    // Velocity (rpm, the default unit): the change of the spurious counts over the 1 ms sample
    // period.
    const double counts =
        a[static_cast<std::size_t>(i)].first - a[static_cast<std::size_t>(i - 1)].first;
    EXPECT_NEAR(a[static_cast<std::size_t>(i)].second, counts / 16384.0 / 1e-3 * 60.0, 1.0) << i;
  }
  EXPECT_GE(noisy, 15);
}

TEST(SimDriveFaults, TorqueSaturationClampsTheAppliedTorqueAndSetsTheInternalLimitBit) {
  DriveBench bench(quiet_config());
  bench.enable_torque_mode();
  bench.rpdo1(0x000F, 500);
  bench.sync();
  EXPECT_EQ(bench.drive().applied_torque_permille(), 500);
  bench.drive().set_torque_saturation(20);
  EXPECT_EQ(bench.drive().applied_torque_permille(), 20);
  EXPECT_NE(bench.drive().statusword() & 0x0800, 0) << "internal limit active";
  bench.rpdo1(0x000F, -500);
  bench.sync();
  EXPECT_EQ(bench.drive().applied_torque_permille(), -20);
  bench.drive().set_torque_saturation(0);
  EXPECT_EQ(bench.drive().applied_torque_permille(), -500);
  EXPECT_EQ(bench.drive().statusword() & 0x0800, 0);
}

TEST(SimDriveFaults, ReportsWhichFaultsAreInjected) {
  DriveBench bench(quiet_config());
  EXPECT_FALSE(bench.drive().fault_injected(InjectedFault::kStuckPosition));
  bench.drive().set_fault(InjectedFault::kStuckPosition, true);
  EXPECT_TRUE(bench.drive().fault_injected(InjectedFault::kStuckPosition));
}

}  // namespace
}  // namespace krhr::sim::test
