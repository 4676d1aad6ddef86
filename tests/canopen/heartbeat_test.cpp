#include "control/canopen/heartbeat.hpp"

#include <gtest/gtest.h>

#include <chrono>

namespace krhr::canopen {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

TEST(HeartbeatConsumer, DetectsALostHeartbeatWithinThreePeriods) {
  const nanoseconds period = 10ms;
  HeartbeatConsumer hb(period, 2);
  nanoseconds t = 5s;
  hb.arm(t);
  for (int i = 0; i < 10; ++i) {  // regular heartbeats: never lost
    t += period;
    hb.on_heartbeat(NmtState::kOperational, t);
    EXPECT_FALSE(hb.check(t + 1ms));
  }
  const nanoseconds last = t;
  nanoseconds detected{0};
  for (nanoseconds now = last; now <= last + 5 * period; now += 1ms) {  // checked every 1 ms
    if (hb.check(now)) {
      detected = now;
      break;
    }
  }
  ASSERT_GT(detected.count(), 0) << "loss never detected";
  EXPECT_GT(detected - last, 2 * period);  // not before the configured 2 periods...
  EXPECT_LE(detected - last, 3 * period);  // ...and within 3
  EXPECT_TRUE(hb.lost());
  EXPECT_FALSE(hb.check(detected + 1ms)) << "reported once";
}

TEST(HeartbeatConsumer, ANodeThatNeverSpeaksIsLostAfterArming) {
  HeartbeatConsumer hb(10ms, 2);
  hb.arm(1s);
  EXPECT_FALSE(hb.check(1s + 20ms));
  EXPECT_TRUE(hb.check(1s + 21ms));
}

TEST(HeartbeatConsumer, ReturnOfTheHeartbeatEndsTheLossAndIsReported) {
  HeartbeatConsumer hb(10ms, 2);
  hb.arm(0s);
  EXPECT_TRUE(hb.check(30ms));
  EXPECT_TRUE(hb.on_heartbeat(NmtState::kPreOperational, 31ms));
  EXPECT_FALSE(hb.lost());
  EXPECT_EQ(hb.state(), NmtState::kPreOperational);
  EXPECT_FALSE(hb.on_heartbeat(NmtState::kOperational, 41ms));
}

TEST(HeartbeatConsumer, UnarmedSupervisionNeverReportsLoss) {
  HeartbeatConsumer hb(10ms, 2);
  EXPECT_FALSE(hb.check(1h));
}

TEST(HeartbeatProducer, SendsOneFramePerPeriodOnTheCycleGrid) {
  HeartbeatProducer hb(127, 10ms);
  int frames = 0;
  for (nanoseconds t = 0ms; t < 100ms; t += 1ms)
    frames += hb.due(t) ? 1 : 0;
  EXPECT_EQ(frames, 10);
  const can::CanFrame f = hb.frame();
  EXPECT_EQ(f.id, 0x77Fu);
  EXPECT_EQ(f.dlc, 1);
  EXPECT_EQ(f.data[0], 0x05);  // operational
}

TEST(HeartbeatProducer, ResumesAPeriodAfterAStallInsteadOfBursting) {
  HeartbeatProducer hb(1, 10ms);
  EXPECT_TRUE(hb.due(0ms));
  EXPECT_TRUE(hb.due(55ms));  // late: one frame, not five
  EXPECT_FALSE(hb.due(56ms));
  EXPECT_FALSE(hb.due(64ms));
  EXPECT_TRUE(hb.due(65ms));
}

}  // namespace
}  // namespace krhr::canopen
