#pragma once

#include <cstdint>
#include <string_view>

namespace krhr::mcap {

// CRC-32 as MCAP (and zlib, PNG, Ethernet) define it: polynomial 0x04C11DB7 reflected
// (0xEDB88320), initial value and final XOR 0xFFFFFFFF. CRC-32 of "123456789" is 0xCBF43926.
class Crc32 {
 public:
  void update(std::string_view bytes) noexcept;
  [[nodiscard]] std::uint32_t value() const noexcept { return ~state_; }

  [[nodiscard]] static std::uint32_t of(std::string_view bytes) noexcept {
    Crc32 crc;
    crc.update(bytes);
    return crc.value();
  }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

}  // namespace krhr::mcap
