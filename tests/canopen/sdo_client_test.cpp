#include "control/canopen/sdo_client.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <deque>
#include <string>
#include <vector>

#include "tests/canopen/fake_can_bus.hpp"

namespace krhr::canopen {
namespace {

using test::FakeCanBus;
using test::ManualClock;
using Bytes = std::array<std::uint8_t, 8>;

// An SDO server that plays a fixed script: each request must equal the next expected bytes
// (written out by hand from CiA 301); the scripted answer (if any) is sent back at once.
class ScriptedServer final : public test::FakeNode {
 public:
  struct Step {
    Bytes request;
    bool answer = true;
    Bytes response{};
  };
  explicit ScriptedServer(std::uint8_t node) : node_(node) {}
  void expect(Bytes request, Bytes response) { script_.push_back({request, true, response}); }
  void expect_silence(Bytes request) { script_.push_back({request, false, {}}); }

  void on_frame(FakeCanBus& bus, const can::CanFrame& f) override {
    if (f.id != 0x600u + node_) return;
    EXPECT_EQ(f.dlc, 8);
    received.push_back(f.data);
    if (script_.empty()) {
      ADD_FAILURE() << "unexpected request 0x" << std::hex << int{f.data[0]};
      return;
    }
    const Step step = script_.front();
    script_.pop_front();
    EXPECT_EQ(f.data, step.request) << "request " << received.size();
    if (!step.answer) return;
    can::CanFrame r;
    r.id = 0x580u + node_;
    r.dlc = 8;
    r.data = step.response;
    bus.push_rx(r);
  }
  [[nodiscard]] bool done() const { return script_.empty(); }
  std::vector<Bytes> received;

 private:
  std::uint8_t node_;
  std::deque<Step> script_;
};

class SdoClientTest : public ::testing::Test {
 protected:
  SdoClientTest() : bus("can1", clock), server(5) { bus.nodes.push_back(&server); }
  ManualClock clock;
  FakeCanBus bus;
  ScriptedServer server;
  SdoClient sdo{bus, 5, clock, std::chrono::milliseconds(100)};
};

TEST_F(SdoClientTest, ExpeditedUploadReturnsTheIndicatedBytes) {
  // 0x40 initiate upload 0x6061:00; answer 0x4F = expedited, size indicated, 1 byte.
  server.expect({0x40, 0x61, 0x60, 0x00, 0, 0, 0, 0}, {0x4F, 0x61, 0x60, 0x00, 0x0A, 0, 0, 0});
  EXPECT_EQ(sdo.read<std::int8_t>(0x6061, 0), 10);
  // 0x4B = 2 bytes.
  server.expect({0x40, 0x17, 0x10, 0x00, 0, 0, 0, 0}, {0x4B, 0x17, 0x10, 0x00, 0x0A, 0x00, 0, 0});
  EXPECT_EQ(sdo.read<std::uint16_t>(0x1017, 0), 10);
  // 0x43 = 4 bytes, little-endian.
  server.expect({0x40, 0xA9, 0x60, 0x00, 0, 0, 0, 0},
                {0x43, 0xA9, 0x60, 0x00, 0x00, 0x47, 0xB4, 0xFD});
  EXPECT_EQ(sdo.read<std::uint32_t>(0x60A9, 0), 0xFDB44700u);
  EXPECT_TRUE(server.done());
}

TEST_F(SdoClientTest, ExpeditedDownloadEncodesTheSizeInTheCommandByte) {
  // 0x2F = 1 byte, 0x2B = 2 bytes, 0x23 = 4 bytes; answer 0x60.
  server.expect({0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0}, {0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0});
  sdo.write<std::int8_t>(0x6060, 0, 10);
  server.expect({0x2B, 0x5A, 0x60, 0x00, 0xFE, 0xFF, 0, 0}, {0x60, 0x5A, 0x60, 0x00, 0, 0, 0, 0});
  sdo.write<std::int16_t>(0x605A, 0, -2);
  server.expect({0x23, 0x00, 0x18, 0x01, 0x81, 0x01, 0x00, 0xC0},
                {0x60, 0x00, 0x18, 0x01, 0, 0, 0, 0});
  sdo.write<std::uint32_t>(0x1800, 1, 0xC0000181u);
  EXPECT_TRUE(server.done());
}

TEST_F(SdoClientTest, SegmentedUploadAlternatesTheToggleBitAndJoinsTheSegments) {
  // "EPOS4 50/8" (10 bytes) from 0x1008:00: initiate answer 0x41 (segmented, size 10), then
  // segment requests 0x60 (t=0) and 0x70 (t=1); the last answer 0x19: t=1, n=4 unused, c=1.
  server.expect({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}, {0x41, 0x08, 0x10, 0x00, 10, 0, 0, 0});
  server.expect({0x60, 0, 0, 0, 0, 0, 0, 0}, {0x00, 'E', 'P', 'O', 'S', '4', ' ', '5'});
  server.expect({0x70, 0, 0, 0, 0, 0, 0, 0}, {0x19, '0', '/', '8', 0, 0, 0, 0});
  const std::vector<std::uint8_t> v = sdo.upload(0x1008, 0);
  EXPECT_EQ(std::string(v.begin(), v.end()), "EPOS4 50/8");
  EXPECT_TRUE(server.done());
}

TEST_F(SdoClientTest, SegmentedDownloadSendsSevenBytesPerSegmentWithToggle) {
  // 9 bytes: initiate 0x21 with size 9; segment 1: 0x00 (t=0, n=0, c=0) + 7 bytes;
  // segment 2: 0x1B (t=1, n=5, c=1) + 2 bytes. Answers 0x60, 0x20, 0x30.
  server.expect({0x21, 0x01, 0x20, 0x01, 9, 0, 0, 0}, {0x60, 0x01, 0x20, 0x01, 0, 0, 0, 0});
  server.expect({0x00, 1, 2, 3, 4, 5, 6, 7}, {0x20, 0, 0, 0, 0, 0, 0, 0});
  server.expect({0x1B, 8, 9, 0, 0, 0, 0, 0}, {0x30, 0, 0, 0, 0, 0, 0, 0});
  const std::vector<std::uint8_t> data{1, 2, 3, 4, 5, 6, 7, 8, 9};
  sdo.download(0x2001, 1, data);
  EXPECT_TRUE(server.done());
}

TEST_F(SdoClientTest, WrongToggleBitIsAbortedWith05030000) {
  server.expect({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}, {0x41, 0x08, 0x10, 0x00, 14, 0, 0, 0});
  server.expect({0x60, 0, 0, 0, 0, 0, 0, 0}, {0x10, 'a', 'b', 'c', 'd', 'e', 'f', 'g'});  // t=1
  server.expect_silence({0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x03, 0x05});
  try {
    (void)sdo.upload(0x1008, 0);
    FAIL() << "no exception";
  } catch (const SdoError& e) {
    EXPECT_EQ(e.abort_code(), 0x05030000u);
    EXPECT_NE(std::string(e.what()).find("toggle bit not alternated"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(server.done());
}

TEST_F(SdoClientTest, AbortFromTheServerIsDecodedToTheCiA301Text) {
  server.expect({0x40, 0x34, 0x12, 0x02, 0, 0, 0, 0},
                {0x80, 0x34, 0x12, 0x02, 0x00, 0x00, 0x02, 0x06});
  try {
    (void)sdo.read<std::uint32_t>(0x1234, 2);
    FAIL() << "no exception";
  } catch (const SdoError& e) {
    EXPECT_EQ(e.abort_code(), 0x06020000u);
    const std::string what = e.what();
    EXPECT_NE(what.find("node 5 on can1, object 0x1234:02"), std::string::npos) << what;
    EXPECT_NE(what.find("0x06020000"), std::string::npos) << what;
    EXPECT_NE(what.find("object does not exist in the object dictionary"), std::string::npos)
        << what;
  }
}

TEST_F(SdoClientTest, TimeoutSendsAbort05040000AndReportsIt) {
  server.expect_silence({0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0});
  server.expect_silence({0x80, 0x41, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05});
  const auto start = clock.now();
  try {
    (void)sdo.read<std::uint16_t>(0x6041, 0);
    FAIL() << "no exception";
  } catch (const SdoError& e) {
    EXPECT_EQ(e.abort_code(), 0x05040000u);
    const std::string what = e.what();
    EXPECT_NE(what.find("no answer within 100 ms"), std::string::npos) << what;
    EXPECT_NE(what.find("SDO protocol timed out"), std::string::npos) << what;
  }
  EXPECT_EQ(clock.now() - start, std::chrono::milliseconds(100));
  EXPECT_TRUE(server.done());
}

TEST_F(SdoClientTest, SizeDifferentFromTheRequestedTypeIsRefused) {
  server.expect({0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0}, {0x4F, 0x41, 0x60, 0x00, 0x40, 0, 0, 0});
  EXPECT_THROW((void)sdo.read<std::uint16_t>(0x6041, 0), SdoError);
}

TEST_F(SdoClientTest, AnExpeditedAnswerWithoutTheSizeBitIsReadAsTheTypeFixes) {
  // 0x42: expedited, size not indicated: 4 data bytes, of which the type says how many count
  // (node-canopen answers 4-byte objects this way; CiA 301 allows it for any size).
  server.expect({0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0}, {0x42, 0x41, 0x60, 0x00, 0x37, 0x02, 0, 0});
  EXPECT_EQ(sdo.read<std::uint16_t>(0x6041, 0), 0x0237);
  server.expect({0x40, 0x61, 0x60, 0x00, 0, 0, 0, 0}, {0x42, 0x61, 0x60, 0x00, 0x0A, 0, 0, 0});
  EXPECT_EQ(sdo.read<std::int8_t>(0x6061, 0), 10);
  server.expect({0x40, 0x76, 0x60, 0x00, 0, 0, 0, 0}, {0x42, 0x76, 0x60, 0x00, 0x01, 0x02, 0, 0});
  EXPECT_EQ(sdo.read<std::uint32_t>(0x6076, 0), 0x0201u);
  bool size_known = true;
  server.expect({0x40, 0x76, 0x60, 0x00, 0, 0, 0, 0}, {0x42, 0x76, 0x60, 0x00, 0x01, 0x02, 0, 0});
  EXPECT_EQ(sdo.upload(0x6076, 0, &size_known).size(), 4u);
  EXPECT_FALSE(size_known);
  EXPECT_TRUE(server.done());
}

TEST_F(SdoClientTest, FramesOfOtherNodesGoToTheSinkNotToTheTransfer) {
  std::vector<can::CanFrame> others;
  sdo.set_frame_sink([&](const can::CanFrame& f) { others.push_back(f); });
  bus.push_rx(test::frame(0x701, {0x7F}));
  bus.push_rx(test::frame(0x586, {0x4F, 0x61, 0x60, 0x00, 0x01, 0, 0, 0}));  // another server
  server.expect({0x40, 0x61, 0x60, 0x00, 0, 0, 0, 0}, {0x4F, 0x61, 0x60, 0x00, 0x0A, 0, 0, 0});
  EXPECT_EQ(sdo.read<std::int8_t>(0x6061, 0), 10);
  ASSERT_EQ(others.size(), 2u);
  EXPECT_EQ(others[0].id, 0x701u);
  EXPECT_EQ(others[1].id, 0x586u);
}

TEST_F(SdoClientTest, AnswerForAnotherObjectIsAborted) {
  server.expect({0x40, 0x61, 0x60, 0x00, 0, 0, 0, 0}, {0x4F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0});
  server.expect_silence({0x80, 0x61, 0x60, 0x00, 0x00, 0x00, 0x00, 0x08});
  EXPECT_THROW((void)sdo.read<std::int8_t>(0x6061, 0), SdoError);
  EXPECT_TRUE(server.done());
}

TEST_F(SdoClientTest, UnsendableRequestIsReported) {
  bus.send_result = can::SendResult::kBusOff;
  try {
    (void)sdo.read<std::int8_t>(0x6061, 0);
    FAIL() << "no exception";
  } catch (const SdoError& e) {
    EXPECT_NE(std::string(e.what()).find("bus-off"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace krhr::canopen
