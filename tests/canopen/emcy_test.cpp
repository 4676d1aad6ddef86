#include "control/canopen/emcy.hpp"

#include <gtest/gtest.h>

#include "tests/canopen/fake_can_bus.hpp"

namespace krhr::canopen {
namespace {

using test::frame;

TEST(Emcy, DecodesCodeRegisterAndManufacturerBytes) {
  const auto e = decode_emcy(frame(0x083, {0x10, 0x23, 0x03, 1, 2, 3, 4, 5}));
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->node_id, 3);
  EXPECT_EQ(e->error_code, 0x2310);
  EXPECT_EQ(e->error_register, 0x03);
  EXPECT_EQ(e->manufacturer[0], 1);
  EXPECT_EQ(e->manufacturer[4], 5);
  EXPECT_EQ(emcy_code_text(e->error_code), "continuous overcurrent (device output side)");
  EXPECT_EQ(error_register_text(e->error_register), "generic error");
}

TEST(Emcy, SyncAndShortFramesAreNoEmcy) {
  EXPECT_FALSE(decode_emcy(frame(0x080, {})).has_value());
  EXPECT_FALSE(decode_emcy(frame(0x081, {0x10, 0x23})).has_value());
  // CiA 301: exactly 8 bytes; a shorter or longer frame on the COB-ID is not trusted.
  EXPECT_FALSE(decode_emcy(frame(0x081, {0x10, 0x23, 0x03, 0, 0, 0, 0})).has_value());
  EXPECT_TRUE(is_emcy_cob_id(frame(0x081, {0x10, 0x23, 0x03, 0, 0, 0, 0})));
  EXPECT_FALSE(is_emcy_cob_id(frame(0x080, {})));
  EXPECT_FALSE(is_emcy_cob_id(frame(0x100, {0, 0, 0, 0, 0, 0, 0, 0})));
  EXPECT_FALSE(decode_emcy(frame(0x181, {0x10, 0x23, 0, 0, 0, 0, 0, 0})).has_value());
}

TEST(Emcy, CommonCiA402CodesHaveTheirOwnText) {
  EXPECT_EQ(emcy_code_text(0x0000), "error reset or no error");
  EXPECT_EQ(emcy_code_text(0x3210), "DC link overvoltage");
  EXPECT_EQ(emcy_code_text(0x4210), "excess temperature of the device");
  EXPECT_EQ(emcy_code_text(0x8611), "following error");
  EXPECT_EQ(emcy_code_text(0x8130), "life guard or heartbeat error");
  EXPECT_EQ(emcy_code_text(0x8120), "CAN in error passive mode");
  EXPECT_EQ(emcy_code_text(0x8140), "recovered from bus-off");
  EXPECT_EQ(emcy_code_text(0x5530), "data storage: non-volatile memory (EEPROM) error");
  EXPECT_EQ(emcy_code_text(0x8210), "PDO not processed due to length error");
}

TEST(Emcy, OtherCodesFallBackToTheirCiA301Class) {
  EXPECT_EQ(emcy_code_text(0x2399), "current, device output side");
  EXPECT_EQ(emcy_code_text(0x3130), "mains voltage");
  EXPECT_EQ(emcy_code_text(0x4399), "temperature");
  EXPECT_EQ(emcy_code_text(0x5123), "device hardware");
  EXPECT_EQ(emcy_code_text(0x6201), "user software");
  EXPECT_EQ(emcy_code_text(0x8199), "communication");
  EXPECT_EQ(emcy_code_text(0x8700), "monitoring");
  EXPECT_EQ(emcy_code_text(0x9000), "external error");
  EXPECT_EQ(emcy_code_text(0xF001), "additional functions");
  EXPECT_EQ(emcy_code_text(0xFF42), "device specific");
  EXPECT_EQ(emcy_code_text(0xA000), "unknown error code");
}

TEST(Emcy, ErrorRegisterBitsHaveTheirCiA301Names) {
  EXPECT_EQ(error_register_text(0x00), "no error");
  EXPECT_EQ(error_register_text(0x02), "current");
  EXPECT_EQ(error_register_text(0x08), "temperature");
  EXPECT_EQ(error_register_text(0x10), "communication error");
  EXPECT_EQ(error_register_text(0x80), "manufacturer specific");
}

}  // namespace
}  // namespace krhr::canopen
