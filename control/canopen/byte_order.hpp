#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace krhr::canopen {

// CANopen is little-endian on the wire. These read and write integers at a byte pointer
// without aliasing tricks, so they work on any host.
template <std::integral T>
constexpr T load_le(const std::uint8_t* p) noexcept {
  using U = std::make_unsigned_t<T>;
  U v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i)
    v = static_cast<U>(v | (static_cast<U>(p[i]) << (8 * i)));
  return static_cast<T>(v);
}

template <std::integral T>
constexpr void store_le(std::uint8_t* p, T value) noexcept {
  using U = std::make_unsigned_t<T>;
  const U v = static_cast<U>(value);
  for (std::size_t i = 0; i < sizeof(T); ++i)
    p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace krhr::canopen
