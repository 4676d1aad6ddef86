#include "server/api/operator_lease.hpp"

#include <gtest/gtest.h>

namespace krhr::server {
namespace {

TEST(OperatorLease, TheFirstClaimantHoldsItAndASecondDoesNot) {
  OperatorLease lease;
  EXPECT_TRUE(lease.acquire_if_free(1));
  EXPECT_FALSE(lease.acquire_if_free(2));
  EXPECT_TRUE(lease.held_by(1));
}

TEST(OperatorLease, TakingItOverNamesThePreviousHolder) {
  OperatorLease lease;
  (void)lease.acquire_if_free(1);
  EXPECT_EQ(lease.take(2), 1U);
  EXPECT_TRUE(lease.held_by(2));
  EXPECT_EQ(lease.take(2), std::nullopt);
}

TEST(OperatorLease, OnlyTheHolderReleasesIt) {
  OperatorLease lease;
  (void)lease.acquire_if_free(1);
  EXPECT_FALSE(lease.release(2));
  EXPECT_TRUE(lease.release(1));
  EXPECT_EQ(lease.holder(), std::nullopt);
  EXPECT_TRUE(lease.acquire_if_free(2));
}

}  // namespace
}  // namespace krhr::server
