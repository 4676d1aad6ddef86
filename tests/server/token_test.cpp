#include "server/api/token.hpp"

#include <gtest/gtest.h>

namespace krhr::server {
namespace {

TEST(Token, IsThirtyTwoHexDigitsAndDiffersPerCall) {
  const std::string a = random_token();
  const std::string b = random_token();
  EXPECT_EQ(a.size(), 32U);  // 128 bits
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);
}

TEST(Token, ComparesWholeStringsOnly) {
  EXPECT_TRUE(tokens_equal("abc123", "abc123"));
  EXPECT_FALSE(tokens_equal("abc123", "abc124"));
  EXPECT_FALSE(tokens_equal("abc123", "abc12"));
  EXPECT_FALSE(tokens_equal("abc123", "abc1234"));
  EXPECT_FALSE(tokens_equal("abc123", ""));
  EXPECT_FALSE(tokens_equal("", ""));
}

}  // namespace
}  // namespace krhr::server
