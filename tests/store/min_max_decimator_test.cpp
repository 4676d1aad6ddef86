#include "server/store/min_max_decimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace krhr::store {
namespace {

SampleSeries one_column() {
  SampleSeries out;
  out.columns.push_back({"p_x", "m", {}});
  return out;
}

TEST(MinMaxDecimator, EachBucketGivesItsMinAndMaxInTheOrderTheyOccurred) {
  // Buckets [0, 1), [1, 2), [2, 3]: max before min in the first, min before max in the second.
  SampleSeries out = one_column();
  MinMaxDecimator decimator(0.0, 3.0, 3, true, out);
  const double t[] = {0.0, 0.3, 0.6, 0.9, 1.0, 1.5, 1.9, 2.5};
  const double v[] = {1.0, 9.0, -4.0, 2.0, 0.5, -7.0, 8.0, 3.0};
  const char* mode[] = {"hold", "hold", "guide", "guide", "guide", "jog", "jog", "hold"};
  for (int i = 0; i < 8; ++i)
    decimator.add(t[i], std::span<const double>(&v[i], 1), mode[i]);
  decimator.finish();

  EXPECT_EQ(out.t, (std::vector<double>{0.0, 0.9, 1.0, 1.9, 2.5}));
  EXPECT_EQ(out.columns[0].values, (std::vector<double>{9.0, -4.0, -7.0, 8.0, 3.0}));
  EXPECT_EQ(out.mode, (std::vector<std::string>{"hold", "guide", "guide", "jog", "hold"}));
}

TEST(MinMaxDecimator, ColumnsKeepTheirOwnExtremes) {
  SampleSeries out;
  out.columns.push_back({"a", "1", {}});
  out.columns.push_back({"b", "1", {}});
  MinMaxDecimator decimator(0.0, 1.0, 1, false, out);
  const double rows[][2] = {{0, 5}, {10, 0}, {-3, 7}, {2, -1}};
  for (int i = 0; i < 4; ++i)
    decimator.add(0.25 * i, rows[i], "");
  decimator.finish();
  EXPECT_EQ(out.t, (std::vector<double>{0.0, 0.75}));
  EXPECT_EQ(out.columns[0].values, (std::vector<double>{10, -3}));
  EXPECT_EQ(out.columns[1].values, (std::vector<double>{7, -1}));
  EXPECT_TRUE(out.mode.empty());
}

TEST(MinMaxDecimator, NaNsAreSkippedUnlessABucketHasNothingElse) {
  SampleSeries out = one_column();
  MinMaxDecimator decimator(0.0, 2.0, 2, false, out);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double v[] = {nan, 4.0, 1.0, nan, nan};
  const double t[] = {0.0, 0.5, 0.9, 1.2, 1.8};
  for (int i = 0; i < 5; ++i)
    decimator.add(t[i], std::span<const double>(&v[i], 1), "");
  decimator.finish();
  ASSERT_EQ(out.columns[0].values.size(), 4u);
  EXPECT_EQ(out.columns[0].values[0], 4.0);
  EXPECT_EQ(out.columns[0].values[1], 1.0);
  EXPECT_TRUE(std::isnan(out.columns[0].values[2]));
  EXPECT_TRUE(std::isnan(out.columns[0].values[3]));
}

TEST(MinMaxDecimator, ABucketWithOneRowPassesItThrough) {
  SampleSeries out = one_column();
  MinMaxDecimator decimator(0.0, 10.0, 10, false, out);
  const double v[] = {1.0, 2.0};
  decimator.add(0.5, std::span<const double>(&v[0], 1), "");
  decimator.add(9.5, std::span<const double>(&v[1], 1), "");
  decimator.finish();
  EXPECT_EQ(out.t, (std::vector<double>{0.5, 9.5}));
  EXPECT_EQ(out.columns[0].values, (std::vector<double>{1.0, 2.0}));
}

}  // namespace
}  // namespace krhr::store
