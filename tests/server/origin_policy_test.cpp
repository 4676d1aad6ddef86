#include "server/net/origin_policy.hpp"

#include <gtest/gtest.h>

namespace krhr::server {
namespace {

TEST(OriginPolicy, OnLoopbackAcceptsLocalNamesWithOrWithoutOurPort) {
  const OriginPolicy p{"127.0.0.1", 8080, {}, {}};
  EXPECT_TRUE(host_allowed(p, "127.0.0.1:8080"));
  EXPECT_TRUE(host_allowed(p, "localhost"));
  EXPECT_TRUE(host_allowed(p, "LOCALHOST:8080"));
  EXPECT_TRUE(host_allowed(p, "[::1]:8080"));
  EXPECT_FALSE(host_allowed(p, "localhost:9090"));
  EXPECT_FALSE(host_allowed(p, "evil.example:8080"));
  EXPECT_FALSE(host_allowed(p, "10.0.0.2"));
  EXPECT_FALSE(host_allowed(p, ""));
}

TEST(OriginPolicy, AcceptsConfiguredHostsAndTheBindAddress) {
  const OriginPolicy p{"192.168.1.5", 80, {"robot.lab"}, {}};
  EXPECT_TRUE(host_allowed(p, "192.168.1.5"));
  EXPECT_TRUE(host_allowed(p, "robot.lab:80"));
  EXPECT_FALSE(host_allowed(p, "localhost"));
}

TEST(OriginPolicy, AcceptsTheSameOriginAndTheAllowList) {
  const OriginPolicy p{"127.0.0.1", 8080, {}, {"http://ui.lab:3000"}};
  EXPECT_TRUE(origin_allowed(p, "", false, "127.0.0.1:8080"));
  EXPECT_TRUE(origin_allowed(p, "http://127.0.0.1:8080", true, "127.0.0.1:8080"));
  EXPECT_TRUE(origin_allowed(p, "http://ui.lab:3000", true, "127.0.0.1:8080"));
  EXPECT_FALSE(origin_allowed(p, "http://evil.example", true, "127.0.0.1:8080"));
  EXPECT_FALSE(origin_allowed(p, "null", true, "127.0.0.1:8080"));
}

}  // namespace
}  // namespace krhr::server
