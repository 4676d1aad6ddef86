#include "server/api/auth_throttle.hpp"

#include <gtest/gtest.h>

namespace krhr::server {
namespace {

using namespace std::chrono_literals;
using Clock = AuthThrottle::Clock;

TEST(AuthThrottle, ChecksTheFreeFailuresThenMakesTheAddressWaitDoublingUpToTheCap) {
  AuthThrottle t(ThrottlePolicy{3, 1000ms, 8000ms, 900s, 16});
  const Clock::time_point t0{};
  // Failures 1 and 2 are free; the 3rd starts the wait: 1 s, then 2, 4, 8, 8 s.
  EXPECT_EQ(t.record_failure("a", t0).wait, 0ms);
  EXPECT_EQ(t.wait("a", t0), 0ms);
  EXPECT_EQ(t.record_failure("a", t0).wait, 0ms);
  EXPECT_EQ(t.record_failure("a", t0).wait, 1000ms);
  EXPECT_EQ(t.wait("a", t0 + 400ms), 600ms);
  EXPECT_EQ(t.wait("a", t0 + 1000ms), 0ms);
  Clock::time_point now = t0 + 1000ms;
  for (const auto expected : {2000ms, 4000ms, 8000ms, 8000ms}) {
    const auto f = t.record_failure("a", now);
    EXPECT_EQ(f.wait, expected);
    EXPECT_EQ(t.wait("a", now + expected - 1ms), 1ms);
    now += expected;
    EXPECT_EQ(t.wait("a", now), 0ms);
  }
  // Other addresses are not affected.
  EXPECT_EQ(t.wait("b", now - 1ms), 0ms);
}

TEST(AuthThrottle, CountsTheAttemptsRefusedWhileWaitingAndReportsThemWithTheNextFailure) {
  AuthThrottle t(ThrottlePolicy{1, 1000ms, 60000ms, 900s, 16});
  const Clock::time_point t0{};
  EXPECT_EQ(t.record_failure("a", t0).wait, 1000ms);
  for (int i = 0; i < 7; ++i)
    EXPECT_GT(t.wait("a", t0 + 100ms), 0ms);
  const auto f = t.record_failure("a", t0 + 1000ms);
  EXPECT_EQ(f.failures, 2);
  EXPECT_EQ(f.refused_meanwhile, 7U);
  EXPECT_EQ(t.record_failure("a", t0 + 3000ms).refused_meanwhile, 0U);
}

TEST(AuthThrottle, ARightTokenOrAQuietPeriodClearsTheRecord) {
  AuthThrottle t(ThrottlePolicy{2, 1000ms, 60000ms, 600s, 16});
  const Clock::time_point t0{};
  (void)t.record_failure("a", t0);
  (void)t.record_failure("a", t0);
  t.record_success("a");
  EXPECT_EQ(t.wait("a", t0), 0ms);
  EXPECT_EQ(t.record_failure("a", t0).failures, 1);
  (void)t.record_failure("a", t0);
  EXPECT_GT(t.wait("a", t0 + 1ms), 0ms);
  // Ten minutes without a failure: forgotten, the next one is the first again.
  EXPECT_EQ(t.record_failure("a", t0 + 600s).failures, 1);
}

TEST(AuthThrottle, RemembersABoundedNumberOfAddressesForgettingTheStalestFirst) {
  AuthThrottle t(ThrottlePolicy{1, 1000ms, 60000ms, 900s, 3});
  const Clock::time_point t0{};
  (void)t.record_failure("a", t0);
  (void)t.record_failure("b", t0 + 1s);
  (void)t.record_failure("c", t0 + 2s);
  (void)t.record_failure("d", t0 + 3s);
  EXPECT_EQ(t.addresses(), 3U);
  EXPECT_EQ(t.wait("a", t0 + 3500ms), 0ms);  // forgotten
  EXPECT_GT(t.wait("d", t0 + 3500ms), 0ms);
}

}  // namespace
}  // namespace krhr::server
