#include "control/canopen/verified_write.hpp"

#include <cstdio>

namespace krhr::canopen {

void throw_mismatch(const SdoClient& sdo, std::uint16_t index, std::uint8_t subindex,
                    long long expected, long long actual, const std::string& what) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "expected %lld (0x%llX), read back %lld (0x%llX)", expected,
                static_cast<unsigned long long>(expected), actual,
                static_cast<unsigned long long>(actual));
  throw ConfigMismatchError(sdo.describe(index, subindex) + " (" + what + "): " + buf +
                            "; configuration refused");
}

}  // namespace krhr::canopen
