#pragma once

#include <concepts>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "control/canopen/sdo_client.hpp"

namespace krhr::canopen {

// A value read back after configuration differs from what was written (or from what the
// host requires): the configuration is refused.
class ConfigMismatchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws ConfigMismatchError "node 3 on can0, object 0x1A00:01: expected 0x60640020, read back
// 0x60640010 (<what>); refused".
[[noreturn]] void throw_mismatch(const SdoClient& sdo, std::uint16_t index, std::uint8_t subindex,
                                 long long expected, long long actual, const std::string& what);

// Reads the object and refuses a value other than `expected`.
template <std::integral T>
void verify(SdoClient& sdo, std::uint16_t index, std::uint8_t subindex, T expected,
            const std::string& what) {
  const T actual = sdo.read<T>(index, subindex);
  if (actual != expected) {
    throw_mismatch(sdo, index, subindex, static_cast<long long>(expected),
                   static_cast<long long>(actual), what);
  }
}

// Writes `value`, reads it back, refuses a difference.
template <std::integral T>
void write_verified(SdoClient& sdo, std::uint16_t index, std::uint8_t subindex, T value,
                    const std::string& what) {
  sdo.write<T>(index, subindex, value);
  verify<T>(sdo, index, subindex, value, what);
}

}  // namespace krhr::canopen
