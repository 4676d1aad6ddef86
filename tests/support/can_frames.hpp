#pragma once

#include <cstdint>
#include <initializer_list>

#include "control/can/can_frame.hpp"

namespace krhr::test {

// A data frame from its identifier and data bytes: `can_frame(0x181, {0x11, 0x22})`.
inline can::CanFrame can_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  can::CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (const std::uint8_t b : bytes)
    f.data[i++] = b;
  return f;
}

}  // namespace krhr::test
