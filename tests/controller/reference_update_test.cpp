#include "control/controller/reference_update.hpp"

#include <gtest/gtest.h>

namespace {

using krhr::controller::update_reference;
using krhr::kin::Theta;

TEST(ReferenceUpdate, FollowsTheCandidateWhileAJointMovesFasterThanTheVelocityThreshold) {
  Theta ref = Theta::Zero();
  const Theta candidate = Theta::Constant(0.001);
  Theta rate = Theta::Zero();
  rate[4] = 0.2;
  const int moved = update_reference(candidate, rate, 0.05, 0.01, ref);
  EXPECT_EQ(moved, 1);
  EXPECT_DOUBLE_EQ(ref[4], 0.001);
  EXPECT_DOUBLE_EQ(ref[3], 0.0);  // at rest and within the position threshold: held
}

TEST(ReferenceUpdate, AtRestHoldsSmallOffsetsAndAdoptsLargeOnes) {
  Theta ref = Theta::Zero();
  Theta candidate = Theta::Zero();
  candidate[0] = 0.009;   // inside the 0.01 rad position threshold
  candidate[1] = -0.011;  // beyond it: the operator pushed the joint there
  const int moved = update_reference(candidate, Theta::Zero(), 0.05, 0.01, ref);
  EXPECT_EQ(moved, 1);
  EXPECT_DOUBLE_EQ(ref[0], 0.0);
  EXPECT_DOUBLE_EQ(ref[1], -0.011);
}

TEST(ReferenceUpdate, ThresholdsAreStrict) {
  Theta ref = Theta::Zero();
  Theta candidate = Theta::Constant(0.25);  // exactly representable: |c - r| == threshold
  Theta rate = Theta::Constant(0.5);        // == velocity threshold: not "faster than"
  EXPECT_EQ(update_reference(candidate, rate, 0.5, 0.25, ref), 0);
  EXPECT_TRUE(ref.isZero());
}

}  // namespace
