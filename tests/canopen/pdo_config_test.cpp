#include "control/canopen/pdo_config.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "control/canopen/verified_write.hpp"
#include "tests/canopen/fake_drive.hpp"

namespace krhr::canopen {
namespace {

using test::FakeCanBus;
using test::FakeDrive;
using test::ManualClock;
using Write = std::pair<std::uint16_t, std::uint8_t>;

class PdoConfigTest : public ::testing::Test {
 protected:
  PdoConfigTest() : bus("can2", clock), drive(3) { bus.nodes.push_back(&drive); }
  ManualClock clock;
  FakeCanBus bus;
  FakeDrive drive;
  SdoClient sdo{bus, 3, clock};
};

TEST_F(PdoConfigTest, KrhrMapsHaveTheAgreedLayout) {
  const PdoConfig r = rpdo1_config(3);
  EXPECT_EQ(r.cob_id, 0x203u);
  EXPECT_EQ(r.communication_index(), 0x1400);
  EXPECT_EQ(r.mapping_index(), 0x1600);
  EXPECT_EQ(r.data_bytes(), 4u);
  ASSERT_EQ(r.entries.size(), 2u);
  EXPECT_EQ(r.entries[0].encoded(), 0x60400010u);
  EXPECT_EQ(r.entries[1].encoded(), 0x60710010u);

  const PdoConfig t1 = tpdo1_config(3);
  EXPECT_EQ(t1.cob_id, 0x40000183u);
  EXPECT_EQ(t1.transmission_type, 1);
  EXPECT_EQ(t1.data_bytes(), 8u);
  EXPECT_EQ(t1.entries[0].encoded(), 0x60640020u);
  EXPECT_EQ(t1.entries[1].encoded(), 0x606C0020u);

  const PdoConfig t2 = tpdo2_config(3, 5);
  EXPECT_EQ(t2.cob_id, 0x40000283u);
  EXPECT_EQ(t2.communication_index(), 0x1801);
  EXPECT_EQ(t2.mapping_index(), 0x1A01);
  EXPECT_EQ(t2.transmission_type, 5);
  EXPECT_EQ(t2.data_bytes(), 4u);
  EXPECT_EQ(t2.entries[0].encoded(), 0x60410010u);
  EXPECT_EQ(t2.entries[1].encoded(), 0x60770010u);
  EXPECT_EQ(t2.name(), "TPDO2");
}

TEST_F(PdoConfigTest, ConfiguresInTheCiA301OrderAndLeavesTheValuesWritten) {
  configure_pdo(sdo, tpdo2_config(3, 5));
  const std::vector<Write> expected{{0x1801, 1}, {0x1801, 2}, {0x1801, 3}, {0x1A01, 0},
                                    {0x1A01, 1}, {0x1A01, 2}, {0x1A01, 0}, {0x1801, 1}};
  EXPECT_EQ(drive.writes, expected);
  EXPECT_EQ(drive.get(0x1801, 1), 0x40000283u);  // enabled again
  EXPECT_EQ(drive.get(0x1801, 2), 5u);
  EXPECT_EQ(drive.get(0x1801, 3), 0u);
  EXPECT_EQ(drive.get(0x1A01, 0), 2u);
  EXPECT_EQ(drive.get(0x1A01, 1), 0x60410010u);
  EXPECT_EQ(drive.get(0x1A01, 2), 0x60770010u);
}

TEST_F(PdoConfigTest, ReceivePdoHasNoInhibitTime) {
  configure_pdo(sdo, rpdo1_config(3));
  const std::vector<Write> expected{{0x1400, 1}, {0x1400, 2}, {0x1600, 0}, {0x1600, 1},
                                    {0x1600, 2}, {0x1600, 0}, {0x1400, 1}};
  EXPECT_EQ(drive.writes, expected);
  EXPECT_EQ(drive.get(0x1400, 1), 0x203u);
  EXPECT_EQ(drive.get(0x1400, 2), 1u);
}

TEST_F(PdoConfigTest, ReadBackMismatchIsRefusedNamingNodeObjectExpectedAndActual) {
  drive.od[FakeDrive::key(0x1A00, 2)].sticky = true;  // keeps 0 whatever is written
  try {
    configure_pdo(sdo, tpdo1_config(3));
    FAIL() << "no exception";
  } catch (const ConfigMismatchError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("node 3 on can2, object 0x1A00:02"), std::string::npos) << what;
    EXPECT_NE(what.find("TPDO1 mapping entry 2"), std::string::npos) << what;
    EXPECT_NE(what.find("expected 1617690656 (0x606C0020)"), std::string::npos) << what;
    EXPECT_NE(what.find("read back 0 (0x0)"), std::string::npos) << what;
    EXPECT_NE(what.find("refused"), std::string::npos) << what;
  }
  // The PDO was left disabled: it never went valid with a wrong mapping.
  EXPECT_NE(drive.get(0x1800, 1) & 0x80000000u, 0u);
}

TEST_F(PdoConfigTest, DisablingAnUnusedPdoSetsBit31AndToleratesAMissingPdo) {
  EXPECT_TRUE(disable_pdo(sdo, PdoDirection::kTransmit, 3));
  EXPECT_EQ(drive.get(0x1802, 1), 0xC0000383u);
  drive.od.erase(FakeDrive::key(0x1402, 1));
  EXPECT_FALSE(disable_pdo(sdo, PdoDirection::kReceive, 3));  // 0x1402 does not exist
}

TEST_F(PdoConfigTest, ARpdoEnabledAtPowerUpIsDisabledDespiteItsReservedBit) {
  drive.rpdo_cob_id_bit30 = true;
  EXPECT_TRUE(disable_pdo(sdo, PdoDirection::kReceive, 4));
  EXPECT_EQ(drive.get(0x1403, 1), 0x80000503u);
  EXPECT_TRUE(disable_pdo(sdo, PdoDirection::kReceive, 4)) << "already disabled: nothing to do";
}

TEST_F(PdoConfigTest, APdoValidUnderAnotherIdentifierIsFirstDisabledAsFound) {
  drive.set(0x1801, 1, 4, 0x40000390u);  // a valid TPDO2 on another COB-ID
  configure_pdo(sdo, tpdo2_config(3, 5));
  EXPECT_EQ(drive.get(0x1801, 1), 0x40000283u);
  // Disabled under the old identifier first; it changed only while the PDO was invalid.
  ASSERT_GE(drive.writes.size(), 2u);
  EXPECT_EQ(drive.writes[0], Write(0x1801, 1));
  EXPECT_EQ(drive.writes[1], Write(0x1801, 1));
}

TEST(CobIdReadBack, ComparesValidFrameTypeAndIdentifierOnly) {
  EXPECT_TRUE(cob_id_matches(0x80000201u, 0xC0000201u));   // bit 30 reserved (RPDO)
  EXPECT_TRUE(cob_id_matches(0x40000181u, 0x00000181u));   // RTR bit: the drive's to report
  EXPECT_FALSE(cob_id_matches(0x80000201u, 0x00000201u));  // still valid
  EXPECT_FALSE(cob_id_matches(0x00000201u, 0x00000202u));  // another identifier
  EXPECT_FALSE(cob_id_matches(0x00000201u, 0x20000201u));  // 29-bit frame
}

}  // namespace
}  // namespace krhr::canopen
