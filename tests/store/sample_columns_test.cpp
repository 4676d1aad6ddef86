#include "server/store/sample_columns.hpp"

#include <gtest/gtest.h>

#include <set>

#include "server/store/field_groups.hpp"
#include "server/store/session_store.hpp"
#include "server/store/statement.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

std::vector<std::string> table_columns(Database& db, const std::string& table) {
  Statement info(db, "SELECT name FROM pragma_table_info(?) ORDER BY cid");
  info.bind(1, table);
  std::vector<std::string> names;
  while (info.step())
    names.push_back(info.column_text(0));
  return names;
}

TEST(SampleColumns, MatchTheSamplesAndBlackBoxTablesColumnForColumn) {
  test::TempFolder folder;
  SessionStore store(folder.file("columns.db"));
  std::vector<std::string> expected{"t", "seq", "mode"};
  for (auto c : kValueColumns)
    expected.emplace_back(c);
  auto samples = table_columns(store.database(), "samples");
  ASSERT_EQ(samples.front(), "session_id");
  EXPECT_EQ(std::vector<std::string>(samples.begin() + 1, samples.end()), expected);
  auto boxes = table_columns(store.database(), "black_box_samples");
  ASSERT_EQ(boxes.front(), "black_box_id");
  EXPECT_EQ(std::vector<std::string>(boxes.begin() + 1, boxes.end()), expected);
}

TEST(SampleColumns, ValuesRoundTripThroughASample) {
  const rt::Sample s = test::synthetic_sample(3, 0.003);
  rt::Sample copy;
  set_sample_values(copy, sample_values(s));
  EXPECT_EQ(sample_values(copy), sample_values(s));
  const SampleValues v = sample_values(s);
  EXPECT_EQ(v[0], s.theta_rad[0]);
  EXPECT_EQ(v[27], s.p_m[0]);
  EXPECT_EQ(v[30], s.quat_wxyz[0]);
  EXPECT_EQ(v[44], s.leg_margins[0].II);
  EXPECT_EQ(v[54], s.compute_us);
}

TEST(SampleColumns, TheFieldGroupsCoverEveryValueColumnOnce) {
  std::multiset<std::string> grouped;
  for (const FieldGroup& g : field_groups()) {
    if (g.is_text) continue;
    for (const FieldColumn& c : g.columns)
      grouped.emplace(c.name);
  }
  EXPECT_EQ(grouped.size(), kValueColumns.size());
  for (auto c : kValueColumns)
    EXPECT_EQ(grouped.count(std::string(c)), 1u) << c;
}

}  // namespace
}  // namespace krhr::store
