// The live parameters that survive restarts (kept by the session writer) and named parameter
// sets, in the store.
#include "server/store/param_store.hpp"

#include <gtest/gtest.h>

#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

rt::Event change(double t, const char* name, double from, double to, rt::Actor actor) {
  rt::Event e;
  e.t_s = t;
  e.kind = rt::EventKind::kParamChange;
  e.actor = actor;
  e.set_name(name);
  e.set_text("N s/m");
  e.old_value = from;
  e.new_value = to;
  return e;
}

class ParamStoreTest : public ::testing::Test {
 protected:
  ParamStoreTest() : store_(folder_.file("params.db")), params_(store_.database()) {}
  test::TempFolder folder_;
  SessionStore store_;
  ParamStore params_;
};

TEST_F(ParamStoreTest, TheWriterKeepsTheLastValueOfEveryChangedParameterAcrossSessions) {
  EXPECT_TRUE(params_.live_values().empty());
  const std::int64_t first = store_.begin_session("v", "{}", 1000);
  test::write_session_data(store_.path(), first, test::synthetic_samples(10, 1000),
                           {change(0.001, "guide_damping_linear", 6, 8, rt::Actor::kOperator),
                            change(0.002, "guide_damping_linear", 8, 9.5, rt::Actor::kOperator),
                            change(0.003, "hold_damping", 0.25, 0.3, rt::Actor::kOperator)});
  store_.end_session(first, EndReason::kStopped);
  const std::int64_t second = store_.begin_session("v", "{}", 1000);
  test::write_session_data(store_.path(), second, test::synthetic_samples(10, 1000),
                           {change(0.004, "hold_damping", 0.3, 0.35, rt::Actor::kOperator)});
  const auto live = params_.live_values();
  ASSERT_EQ(live.size(), 2u);
  EXPECT_EQ(live[0].name, "guide_damping_linear");
  EXPECT_EQ(live[0].value, 9.5);
  EXPECT_EQ(live[0].session_id, first);
  EXPECT_EQ(live[0].role, "operator");
  EXPECT_EQ(live[1].name, "hold_damping");
  EXPECT_EQ(live[1].value, 0.35);
  EXPECT_EQ(live[1].session_id, second);
  EXPECT_EQ(live[1].t_s, 0.004);

  // The history of a parameter over every session, newest first, with wall-clock times.
  const auto history = params_.history("hold_damping", 10);
  ASSERT_EQ(history.size(), 2u);
  EXPECT_EQ(history[0].session_id, second);
  EXPECT_EQ(history[0].new_value, 0.35);
  EXPECT_EQ(history[1].new_value, 0.3);
  EXPECT_EQ(history[1].old_value, 0.25);
  EXPECT_EQ(history[0].at.size(), 24u) << history[0].at;  // 2024-05-01T12:00:00.004Z
  EXPECT_EQ(params_.history("hold_damping", 1).size(), 1u);

  // Deleting the session where a value was set keeps the value (its session is forgotten).
  store_.delete_session(first);
  const auto after = params_.live_values();
  ASSERT_EQ(after.size(), 2u);
  EXPECT_EQ(after[0].value, 9.5);
  EXPECT_FALSE(after[0].session_id.has_value());
}

TEST_F(ParamStoreTest, SetsAreCreatedReplacedWholeListedAndDeleted) {
  const auto [created, is_new] = params_.save_set(
      "soft", "for beginners", {{"guide_damping_linear", 12}, {"hold_damping", 0.2}});
  EXPECT_TRUE(is_new);
  EXPECT_EQ(created.values.size(), 2u);
  EXPECT_EQ(created.notes, "for beginners");
  EXPECT_FALSE(created.created_at.empty());
  const auto [replaced, again] = params_.save_set("soft", "", {{"hold_damping", 0.3}});
  EXPECT_FALSE(again);
  EXPECT_EQ(replaced.id, created.id);
  ASSERT_EQ(replaced.values.size(), 1u) << "the values are replaced, not merged";
  EXPECT_EQ(replaced.values.at("hold_damping"), 0.3);
  EXPECT_EQ(replaced.created_at, created.created_at);
  (void)params_.save_set("another", "", {{"torque_limit", 0.9}});
  const auto sets = params_.list_sets();
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].name, "another");  // by name
  EXPECT_EQ(params_.find_set("nope"), std::nullopt);
  EXPECT_TRUE(params_.delete_set("soft"));
  EXPECT_FALSE(params_.delete_set("soft"));
  EXPECT_EQ(params_.list_sets().size(), 1u);
  EXPECT_EQ(store_.database().query_int("SELECT COUNT(*) FROM param_set_values"), 1)
      << "a deleted set's values go with it";
}

}  // namespace
}  // namespace krhr::store
