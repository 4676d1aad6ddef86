#include "control/canopen/nmt.hpp"

#include <gtest/gtest.h>

#include "control/canopen/sync_producer.hpp"
#include "tests/canopen/fake_can_bus.hpp"

namespace krhr::canopen {
namespace {

TEST(Nmt, CommandFramesCarryTheCommandSpecifierAndTheNode) {
  const struct {
    NmtCommand command;
    std::uint8_t cs;
  } cases[] = {{NmtCommand::kStart, 0x01},
               {NmtCommand::kStop, 0x02},
               {NmtCommand::kEnterPreOperational, 0x80},
               {NmtCommand::kResetNode, 0x81},
               {NmtCommand::kResetCommunication, 0x82}};
  for (const auto& c : cases) {
    const can::CanFrame f = make_nmt_frame(c.command, 7);
    EXPECT_EQ(f.id, 0x000u);
    EXPECT_EQ(f.dlc, 2);
    EXPECT_EQ(f.data[0], c.cs);
    EXPECT_EQ(f.data[1], 7);
  }
  EXPECT_EQ(make_nmt_frame(NmtCommand::kStart, kNmtAllNodes).data[1], 0);
}

TEST(Nmt, HeartbeatBytesDecodeToNodeStates) {
  EXPECT_EQ(nmt_state_from_byte(0x00), NmtState::kBootUp);
  EXPECT_EQ(nmt_state_from_byte(0x04), NmtState::kStopped);
  EXPECT_EQ(nmt_state_from_byte(0x05), NmtState::kOperational);
  EXPECT_EQ(nmt_state_from_byte(0x7F), NmtState::kPreOperational);
  EXPECT_EQ(nmt_state_from_byte(0x85), NmtState::kOperational);  // node-guarding toggle bit
  EXPECT_EQ(nmt_state_from_byte(0x33), NmtState::kUnknown);
  EXPECT_EQ(to_string(NmtState::kPreOperational), "pre-operational");
  EXPECT_EQ(to_string(NmtCommand::kResetCommunication), "reset communication");
}

TEST(Nmt, HeartbeatFrameIsOneByteOn0x700PlusNode) {
  const can::CanFrame f = make_heartbeat_frame(3, NmtState::kPreOperational);
  EXPECT_EQ(f.id, 0x703u);
  EXPECT_EQ(f.dlc, 1);
  EXPECT_EQ(f.data[0], 0x7F);
}

TEST(SyncProducer, SendsAnEmptyFrameOn0x080AndCountsFailures) {
  test::ManualClock clock;
  test::FakeCanBus bus("can0", clock);
  SyncProducer sync;
  EXPECT_EQ(sync.produce(bus), can::SendResult::kOk);
  ASSERT_EQ(bus.sent.size(), 1u);
  EXPECT_EQ(bus.sent[0].id, 0x080u);
  EXPECT_EQ(bus.sent[0].dlc, 0);
  bus.send_result = can::SendResult::kTxQueueFull;
  EXPECT_EQ(sync.produce(bus), can::SendResult::kTxQueueFull);
  EXPECT_EQ(sync.sent(), 1u);
  EXPECT_EQ(sync.failed(), 1u);
}

}  // namespace
}  // namespace krhr::canopen
