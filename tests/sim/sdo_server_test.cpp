#include "control/sim/sdo_server.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace krhr::sim {
namespace {

using namespace std::chrono_literals;

const std::string kLongName = "Simulated EPOS4 50/5 node";  // 25 bytes: 4 segments

std::vector<ObjectEntry> entries() {
  return {
      {0x1000, 0, DataType::kU32, Access::kConst, PdoMapping::kNone, 0x00020192, 0, 0, {}},
      {0x1008, 0, DataType::kVisibleString, Access::kConst, PdoMapping::kNone, 0, 0, 0, kLongName},
      {0x1009, 0, DataType::kVisibleString, Access::kConst, PdoMapping::kNone, 0, 0, 0, ""},
      {0x1017, 0, DataType::kU16, Access::kRw, PdoMapping::kNone, 0, 0, 65535, {}},
      {0x6060, 0, DataType::kI8, Access::kRw, PdoMapping::kNone, 0, -128, 127, {}},
      {0x6064, 0, DataType::kI32, Access::kRo, PdoMapping::kNone, 0xFFFFFFFE, 0, 0, {}},
      {0x60A9, 0, DataType::kU32, Access::kRw, PdoMapping::kNone, 0, 0, 0xFFFFFFFF, {}},
  };
}

can::CanFrame req(std::vector<std::uint8_t> b) {
  can::CanFrame f;
  f.id = 0x601;
  f.dlc = 8;
  for (std::size_t i = 0; i < b.size(); ++i)
    f.data[i] = b[i];
  return f;
}

std::uint32_t abort_code(const can::CanFrame& r) {
  return static_cast<std::uint32_t>(r.data[4] | (r.data[5] << 8) | (r.data[6] << 16) |
                                    (static_cast<std::uint32_t>(r.data[7]) << 24));
}

class SdoServerTest : public ::testing::Test {
 protected:
  SdoServerTest() : od_(entries()), server_(od_) {}
  can::CanFrame ask(const can::CanFrame& request) {
    can::CanFrame response;
    EXPECT_TRUE(server_.handle(request, response)) << "expected an answer";
    EXPECT_EQ(response.dlc, 8);
    return response;
  }
  ObjectDictionary od_;
  SdoServer server_;
};

TEST_F(SdoServerTest, UploadsFourTwoAndOneByteObjectsExpeditedWithTheSizeIndicated) {
  can::CanFrame r = ask(req({0x40, 0x00, 0x10, 0x00}));
  EXPECT_EQ(r.data[0], 0x43);  // scs 2, n 0, e 1, s 1
  EXPECT_EQ(r.data[1], 0x00);
  EXPECT_EQ(r.data[2], 0x10);
  EXPECT_EQ(r.data[3], 0x00);
  EXPECT_EQ(r.data[4], 0x92);
  EXPECT_EQ(r.data[5], 0x01);
  EXPECT_EQ(r.data[6], 0x02);
  EXPECT_EQ(r.data[7], 0x00);

  r = ask(req({0x40, 0x17, 0x10, 0x00}));
  EXPECT_EQ(r.data[0], 0x4B);  // n = 2
  r = ask(req({0x40, 0x60, 0x60, 0x00}));
  EXPECT_EQ(r.data[0], 0x4F);  // n = 3
  r = ask(req({0x40, 0x64, 0x60, 0x00}));
  EXPECT_EQ(r.data[0], 0x43);
  EXPECT_EQ(r.data[4], 0xFE);
  EXPECT_EQ(r.data[7], 0xFF);
}

TEST_F(SdoServerTest, UploadsATextInSegmentsWithAlternatingToggleBits) {
  can::CanFrame r = ask(req({0x40, 0x08, 0x10, 0x00}));
  ASSERT_EQ(r.data[0], 0x41);  // segmented, size indicated
  ASSERT_EQ(r.data[4], kLongName.size());
  std::string text;
  bool toggle = false;
  for (int segment = 0; segment < 4; ++segment) {
    r = ask(req({static_cast<std::uint8_t>(0x60 | (toggle ? 0x10 : 0x00))}));
    const bool last = segment == 3;
    const int n = last ? static_cast<int>(kLongName.size()) - 21 : 7;
    EXPECT_EQ(r.data[0], (toggle ? 0x10 : 0x00) | ((7 - n) << 1) | (last ? 1 : 0));
    text.append(r.data.begin() + 1, r.data.begin() + 1 + n);
    toggle = !toggle;
  }
  EXPECT_EQ(text, kLongName);
  EXPECT_FALSE(server_.transfer_in_progress());
}

TEST_F(SdoServerTest, UploadsAnEmptyTextAsOneEmptyLastSegment) {
  can::CanFrame r = ask(req({0x40, 0x09, 0x10, 0x00}));
  ASSERT_EQ(r.data[0], 0x41);
  EXPECT_EQ(r.data[4], 0);
  r = ask(req({0x60}));
  EXPECT_EQ(r.data[0], 0x0F);  // toggle 0, n = 7, c = 1
}

TEST_F(SdoServerTest, AbortsASegmentWhoseToggleBitDidNotAlternate) {
  (void)ask(req({0x40, 0x08, 0x10, 0x00}));
  (void)ask(req({0x60}));
  const can::CanFrame r = ask(req({0x60}));  // toggle should be 1 now
  EXPECT_EQ(r.data[0], 0x80);
  EXPECT_EQ(r.data[1], 0x08);
  EXPECT_EQ(r.data[2], 0x10);
  EXPECT_EQ(abort_code(r), 0x05030000u);
  EXPECT_FALSE(server_.transfer_in_progress());
}

TEST_F(SdoServerTest, DownloadsExpeditedWithAndWithoutTheSizeIndicated) {
  can::CanFrame r = ask(req({0x2B, 0x17, 0x10, 0x00, 0xE8, 0x03}));
  EXPECT_EQ(r.data[0], 0x60);
  EXPECT_EQ(r.data[1], 0x17);
  EXPECT_EQ(r.data[2], 0x10);
  EXPECT_EQ(od_.value(od_.find(0x1017, 0)), 1000u);
  r = ask(req({0x22, 0x17, 0x10, 0x00, 0xF4, 0x01, 0xAA, 0xBB}));  // e = 1, s = 0
  EXPECT_EQ(r.data[0], 0x60);
  EXPECT_EQ(od_.value(od_.find(0x1017, 0)), 500u);
}

TEST_F(SdoServerTest, AbortsAnExpeditedDownloadOfTheWrongSize) {
  const can::CanFrame r = ask(req({0x23, 0x17, 0x10, 0x00, 0x01, 0x00, 0x00, 0x00}));
  EXPECT_EQ(r.data[0], 0x80);
  EXPECT_EQ(abort_code(r), 0x06070010u);
}

TEST_F(SdoServerTest, DownloadsInSegmentsAndWritesOnTheLastOne) {
  can::CanFrame r = ask(req({0x21, 0xA9, 0x60, 0x00, 0x04, 0x00, 0x00, 0x00}));
  ASSERT_EQ(r.data[0], 0x60);
  r = ask(req({0x00 | (5 << 1) | 0, 0x00, 0x47}));  // toggle 0, 2 bytes, more to come
  EXPECT_EQ(r.data[0], 0x20);
  EXPECT_EQ(od_.value(od_.find(0x60A9, 0)), 0u) << "nothing written before the last segment";
  r = ask(req({0x10 | (5 << 1) | 1, 0xB4, 0xFD}));  // toggle 1, 2 bytes, last
  EXPECT_EQ(r.data[0], 0x30);
  EXPECT_EQ(od_.value(od_.find(0x60A9, 0)), 0xFDB44700u);
}

TEST_F(SdoServerTest, AbortsSegmentedDownloadsThatDoNotFitTheObject) {
  can::CanFrame r = ask(req({0x21, 0x17, 0x10, 0x00, 0x04, 0x00, 0x00, 0x00}));
  EXPECT_EQ(abort_code(r), 0x06070012u) << "indicated size above the object's";
  r = ask(req({0x21, 0xA9, 0x60, 0x00, 0x02, 0x00, 0x00, 0x00}));
  EXPECT_EQ(abort_code(r), 0x06070013u) << "indicated size below the object's";

  (void)ask(req({0x21, 0xA9, 0x60, 0x00, 0x04, 0x00, 0x00, 0x00}));
  r = ask(req({0x00 | (0 << 1) | 1, 1, 2, 3, 4, 5, 6, 7}));  // 7 bytes for a 4-byte object
  EXPECT_EQ(abort_code(r), 0x06070012u);

  (void)ask(req({0x21, 0xA9, 0x60, 0x00, 0x04, 0x00, 0x00, 0x00}));
  r = ask(req({0x00 | (5 << 1) | 1, 1, 2}));  // ends after 2 of 4 bytes
  EXPECT_EQ(abort_code(r), 0x06070013u);

  (void)ask(req({0x20, 0xA9, 0x60, 0x00}));  // size not indicated
  r = ask(req({0x00 | (4 << 1) | 1, 1, 2, 3}));
  EXPECT_EQ(abort_code(r), 0x06070010u);
}

TEST_F(SdoServerTest, AbortsADownloadSegmentWithTheWrongToggle) {
  (void)ask(req({0x21, 0xA9, 0x60, 0x00, 0x04, 0x00, 0x00, 0x00}));
  const can::CanFrame r = ask(req({0x10 | (3 << 1) | 1, 1, 2, 3, 4}));
  EXPECT_EQ(abort_code(r), 0x05030000u);
}

TEST_F(SdoServerTest, AbortsSegmentsOutsideATransferAndUnknownCommands) {
  can::CanFrame r = ask(req({0x60}));
  EXPECT_EQ(abort_code(r), 0x05040001u);
  r = ask(req({0x00, 1, 2, 3}));
  EXPECT_EQ(abort_code(r), 0x05040001u);
  r = ask(req({0xA0, 0x08, 0x10, 0x00, 0x7F}));  // block upload
  EXPECT_EQ(abort_code(r), 0x05040001u);
  r = ask(req({0xC2, 0x17, 0x10, 0x00, 0x02}));  // block download
  EXPECT_EQ(abort_code(r), 0x05040001u);
  r = ask(req({0xE0}));
  EXPECT_EQ(abort_code(r), 0x05040001u);
  can::CanFrame short_request = req({0x40, 0x00, 0x10, 0x00});
  short_request.dlc = 4;
  r = ask(short_request);
  EXPECT_EQ(abort_code(r), 0x05040001u);
}

TEST_F(SdoServerTest, AbortsForMissingObjectsSubindicesAndReadOnlyTargets) {
  EXPECT_EQ(abort_code(ask(req({0x40, 0x00, 0x20, 0x00}))), 0x06020000u);
  EXPECT_EQ(abort_code(ask(req({0x40, 0x00, 0x10, 0x01}))), 0x06090011u);
  EXPECT_EQ(abort_code(ask(req({0x23, 0x00, 0x10, 0x00, 1, 2, 3, 4}))), 0x06010002u);
  EXPECT_EQ(abort_code(ask(req({0x21, 0x08, 0x10, 0x00, 4}))), 0x06010002u);
}

TEST_F(SdoServerTest, StaysSilentOnAClientAbortAndForgetsTheTransfer) {
  (void)ask(req({0x40, 0x08, 0x10, 0x00}));
  ASSERT_TRUE(server_.transfer_in_progress());
  can::CanFrame response;
  EXPECT_FALSE(server_.handle(req({0x80, 0x08, 0x10, 0x00, 0, 0, 0x04, 0x05}), response));
  EXPECT_FALSE(server_.transfer_in_progress());
}

TEST_F(SdoServerTest, AbortsASegmentedTransferLeftIdleBeyondTheTimeout) {
  server_.set_timeout(100ms);
  (void)ask(req({0x40, 0x08, 0x10, 0x00}));
  can::CanFrame response;
  EXPECT_FALSE(server_.advance_time(60ms, response));
  (void)ask(req({0x60}));  // activity restarts the timer
  EXPECT_FALSE(server_.advance_time(60ms, response));
  ASSERT_TRUE(server_.advance_time(60ms, response));
  EXPECT_EQ(response.data[0], 0x80);
  EXPECT_EQ(response.data[1], 0x08);
  EXPECT_EQ(abort_code(response), 0x05040000u);
  EXPECT_FALSE(server_.transfer_in_progress());
  EXPECT_FALSE(server_.advance_time(1s, response));
}

}  // namespace
}  // namespace krhr::sim
