#include "server/api/token.hpp"

#include <array>
#include <cstdint>
#include <fstream>
#include <random>
#include <stdexcept>

namespace krhr::server {

std::string random_token() {
  std::array<unsigned char, 16> bytes{};
  std::ifstream urandom("/dev/urandom", std::ios::binary);
  if (!urandom.read(reinterpret_cast<char*>(bytes.data()), bytes.size())) {
    std::random_device device;
    for (std::size_t i = 0; i < bytes.size(); i += 4) {
      const std::uint32_t word = device();
      for (std::size_t k = 0; k < 4; ++k)
        bytes[i + k] = static_cast<unsigned char>(word >> (8 * k));
    }
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * bytes.size());
  for (const unsigned char b : bytes) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 0x0F]);
  }
  return out;
}

bool tokens_equal(std::string_view expected, std::string_view given) noexcept {
  if (expected.empty()) return false;
  unsigned diff = expected.size() == given.size() ? 0U : 1U;
  for (std::size_t i = 0; i < given.size(); ++i) {
    const unsigned char e = static_cast<unsigned char>(expected[i % expected.size()]);
    diff |= static_cast<unsigned>(e ^ static_cast<unsigned char>(given[i]));
  }
  return diff == 0;
}

}  // namespace krhr::server
