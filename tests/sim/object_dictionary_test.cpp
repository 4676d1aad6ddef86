#include "control/sim/object_dictionary.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace krhr::sim {
namespace {

std::vector<ObjectEntry> sample_entries() {
  return {
      {0x1000, 0, DataType::kU32, Access::kConst, PdoMapping::kNone, 0x00020192, 0, 0, {}},
      {0x1008, 0, DataType::kVisibleString, Access::kConst, PdoMapping::kNone, 0, 0, 0, "EPOS4"},
      {0x1018, 0, DataType::kU8, Access::kConst, PdoMapping::kNone, 1, 0, 0, {}},
      {0x1018, 1, DataType::kU32, Access::kConst, PdoMapping::kNone, 0xFB, 0, 0, {}},
      {0x6071, 0, DataType::kI16, Access::kRw, PdoMapping::kRx, 0, -1000, 1000, {}},
      {0x6041, 0, DataType::kU16, Access::kRo, PdoMapping::kTx, 0, 0, 0, {}},
      {0x1017, 0, DataType::kU16, Access::kRw, PdoMapping::kNone, 0, 0, 65535, {}},
  };
}

std::array<std::uint8_t, 2> le16(std::uint16_t v) {
  return {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8)};
}

TEST(ObjectDictionary, TellsAMissingObjectFromAMissingSubindex) {
  const ObjectDictionary od(sample_entries());
  EntryId id = kNoEntry;
  EXPECT_EQ(od.locate(0x1018, 1, id), SdoAbort::kNone);
  EXPECT_EQ(od.entry(id).index, 0x1018);
  EXPECT_EQ(od.entry(id).subindex, 1);
  EXPECT_EQ(od.locate(0x1018, 5, id), SdoAbort::kNoSubindex);
  EXPECT_EQ(od.locate(0x2000, 0, id), SdoAbort::kNoObject);
  EXPECT_EQ(od.locate(0x1001, 0, id), SdoAbort::kNoObject);
  EXPECT_THROW((void)od.require(0x2000, 0), std::out_of_range);
}

TEST(ObjectDictionary, ReadsNumbersLittleEndianAndTextsAsTheyAre) {
  ObjectDictionary od(sample_entries());
  std::array<std::uint8_t, ObjectDictionary::kMaxTextBytes> out{};
  std::size_t n = 0;
  ASSERT_EQ(od.read(od.find(0x1000, 0), out, n), SdoAbort::kNone);
  ASSERT_EQ(n, 4u);
  EXPECT_EQ(out[0], 0x92);
  EXPECT_EQ(out[1], 0x01);
  EXPECT_EQ(out[2], 0x02);
  EXPECT_EQ(out[3], 0x00);
  ASSERT_EQ(od.read(od.find(0x1008, 0), out, n), SdoAbort::kNone);
  EXPECT_EQ(std::string(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n)), "EPOS4");
}

TEST(ObjectDictionary, RefusesWritesToReadOnlyAndConstantObjects) {
  ObjectDictionary od(sample_entries());
  const auto v = le16(1);
  EXPECT_EQ(od.write(od.find(0x6041, 0), v), SdoAbort::kReadOnly);
  const std::array<std::uint8_t, 4> four{1, 2, 3, 4};
  EXPECT_EQ(od.write(od.find(0x1000, 0), four), SdoAbort::kReadOnly);
  EXPECT_EQ(od.value(od.find(0x1000, 0)), 0x00020192u);
}

TEST(ObjectDictionary, RefusesWritesOfTheWrongLength) {
  ObjectDictionary od(sample_entries());
  const std::array<std::uint8_t, 4> four{1, 0, 0, 0};
  const std::array<std::uint8_t, 1> one{1};
  EXPECT_EQ(od.write(od.find(0x1017, 0), four), SdoAbort::kLengthMismatch);
  EXPECT_EQ(od.write(od.find(0x1017, 0), one), SdoAbort::kLengthMismatch);
  EXPECT_EQ(od.check_download(od.find(0x1017, 0), 4), SdoAbort::kLengthTooHigh);
  EXPECT_EQ(od.check_download(od.find(0x1017, 0), 1), SdoAbort::kLengthTooLow);
  EXPECT_EQ(od.check_download(od.find(0x1017, 0), 0), SdoAbort::kNone);
}

TEST(ObjectDictionary, RefusesSignedValuesOutsideTheRange) {
  ObjectDictionary od(sample_entries());
  const EntryId torque = od.find(0x6071, 0);
  EXPECT_EQ(od.write(torque, le16(1001)), SdoAbort::kValueTooHigh);
  EXPECT_EQ(od.write(torque, le16(static_cast<std::uint16_t>(-1001))), SdoAbort::kValueTooLow);
  EXPECT_EQ(od.write(torque, le16(static_cast<std::uint16_t>(-1000))), SdoAbort::kNone);
  EXPECT_EQ(od.numeric(torque), -1000);
  EXPECT_EQ(od.value(torque), 0xFC18u) << "stored as the 16-bit pattern";
}

class RecordingHooks : public ObjectDictionaryHooks {
 public:
  SdoAbort validate_write(EntryId, std::uint32_t value) noexcept override {
    return value == 7 ? SdoAbort::kInvalidValue : SdoAbort::kNone;
  }
  void after_write(EntryId) noexcept override { ++writes; }
  void before_read(EntryId) noexcept override { ++reads; }
  int writes = 0;
  int reads = 0;
};

TEST(ObjectDictionary, LetsTheDeviceVetoAndObserveAccesses) {
  ObjectDictionary od(sample_entries());
  RecordingHooks hooks;
  od.set_hooks(&hooks);
  const EntryId hb = od.find(0x1017, 0);
  EXPECT_EQ(od.write(hb, le16(7)), SdoAbort::kInvalidValue);
  EXPECT_EQ(od.value(hb), 0u);
  EXPECT_EQ(hooks.writes, 0);
  EXPECT_EQ(od.write(hb, le16(100)), SdoAbort::kNone);
  EXPECT_EQ(od.value(hb), 100u);
  EXPECT_EQ(hooks.writes, 1);
  std::array<std::uint8_t, 4> out{};
  std::size_t n = 0;
  EXPECT_EQ(od.read(hb, out, n), SdoAbort::kNone);
  EXPECT_EQ(hooks.reads, 1);
}

TEST(ObjectDictionary, RestoresDefaultsOnlyInTheGivenIndexRange) {
  ObjectDictionary od(sample_entries());
  ASSERT_EQ(od.write(od.find(0x1017, 0), le16(250)), SdoAbort::kNone);
  ASSERT_EQ(od.write(od.find(0x6071, 0), le16(300)), SdoAbort::kNone);
  od.restore_defaults(0x1000, 0x1FFF);
  EXPECT_EQ(od.value(od.find(0x1017, 0)), 0u);
  EXPECT_EQ(od.numeric(od.find(0x6071, 0)), 300);
}

TEST(ObjectDictionary, RejectsABadTableAtSetUp) {
  auto duplicated = sample_entries();
  duplicated.push_back(duplicated.front());
  EXPECT_THROW(ObjectDictionary{duplicated}, std::invalid_argument);

  auto long_text = sample_entries();
  long_text[1].default_text = "a device name far longer than thirty-two bytes";
  EXPECT_THROW(ObjectDictionary{long_text}, std::invalid_argument);

  auto bad_default = sample_entries();
  bad_default[4].default_value = 2000;
  EXPECT_THROW(ObjectDictionary{bad_default}, std::invalid_argument);
}

}  // namespace
}  // namespace krhr::sim
