#pragma once

#include <string>
#include <string_view>

namespace krhr::server {

// A fresh operator token: 128 random bits from the kernel (/dev/urandom, else
// std::random_device), as 32 lowercase hex digits.
[[nodiscard]] std::string random_token();

// Equality whose duration does not depend on where the strings differ (it does depend on the
// length of `given`, which an attacker knows anyway).
[[nodiscard]] bool tokens_equal(std::string_view expected, std::string_view given) noexcept;

}  // namespace krhr::server
