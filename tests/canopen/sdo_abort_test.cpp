#include "control/canopen/sdo_abort.hpp"

#include <gtest/gtest.h>

namespace krhr::canopen {
namespace {

TEST(SdoAbortText, NamesTheCiA301MeaningOfEachCode) {
  EXPECT_EQ(sdo_abort_text(0x05030000), "toggle bit not alternated");
  EXPECT_EQ(sdo_abort_text(0x05040000), "SDO protocol timed out");
  EXPECT_EQ(sdo_abort_text(0x06010002), "attempt to write a read only object");
  EXPECT_EQ(sdo_abort_text(0x06020000), "object does not exist in the object dictionary");
  EXPECT_EQ(sdo_abort_text(0x06040041), "object cannot be mapped to the PDO");
  EXPECT_EQ(sdo_abort_text(0x06070010),
            "data type does not match, length of service parameter does not match");
  EXPECT_EQ(sdo_abort_text(0x06090011), "sub-index does not exist");
  EXPECT_EQ(sdo_abort_text(0x06090031), "value of parameter written too high (download only)");
  EXPECT_EQ(sdo_abort_text(0x08000022),
            "data cannot be transferred or stored to the application because of the present "
            "device state");
}

TEST(SdoAbortText, SaysUnknownForCodesOutsideTheTable) {
  EXPECT_EQ(sdo_abort_text(0x12345678), "unknown abort code");
  EXPECT_EQ(sdo_abort_text(0), "unknown abort code");
}

}  // namespace
}  // namespace krhr::canopen
