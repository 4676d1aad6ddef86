#include <gtest/gtest.h>

#include <cmath>

#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

std::vector<Waypoint> square(double side_m) {
  std::vector<Waypoint> points;
  for (int i = 0; i < 4; ++i) {
    Waypoint w;
    w.p_m = {side_m * (i == 1 || i == 2), side_m * (i >= 2), 0.3 + 0.01 * i};
    w.quat_wxyz = {std::cos(0.1 * i), 0, 0, std::sin(0.1 * i)};
    w.gripper_opening_m = 0.04 - 0.01 * i;
    w.dwell_s = 0.5 * i;
    if (i % 2 == 1) w.speed_m_s = 0.05;
    points.push_back(w);
  }
  return points;
}

class ProgramStoreTest : public ::testing::Test {
 protected:
  ProgramStoreTest() : file_(folder_.file("programs.db")), store_(file_) {}
  test::TempFolder folder_;
  std::filesystem::path file_;
  SessionStore store_;
};

TEST_F(ProgramStoreTest, ASavedProgramLoadsBackExactly) {
  const auto points = square(0.1);
  const std::int64_t id = store_.save_program("square", points);
  const Program program = store_.load_program("square");
  EXPECT_EQ(program.id, id);
  EXPECT_EQ(program.name, "square");
  EXPECT_EQ(program.waypoints, points);
  EXPECT_FALSE(program.created_at.empty());
}

TEST_F(ProgramStoreTest, SavingAgainReplacesTheWaypointsAndKeepsTheId) {
  const std::int64_t id = store_.save_program("p", square(0.1));
  const std::string created = store_.load_program("p").created_at;
  const auto bigger = square(0.2);
  const std::vector<Waypoint> shorter(bigger.begin(), bigger.begin() + 2);
  EXPECT_EQ(store_.save_program("p", shorter), id);
  const Program program = store_.load_program("p");
  EXPECT_EQ(program.waypoints, shorter);
  EXPECT_EQ(program.created_at, created);
  EXPECT_GE(program.updated_at, created);
}

TEST_F(ProgramStoreTest, AnInvalidWaypointLeavesTheSavedProgramUntouched) {
  store_.save_program("p", square(0.1));
  auto bad = square(0.3);
  bad[2].dwell_s = -1;
  try {
    store_.save_program("p", bad);
    FAIL() << "saved a negative dwell";
  } catch (const BadRequestError& e) {
    EXPECT_NE(std::string(e.what()).find("waypoint 2: dwell_s"), std::string::npos) << e.what();
  }
  bad[2].dwell_s = 0;
  bad[3].p_m[1] = std::nan("");
  EXPECT_THROW(store_.save_program("p", bad), BadRequestError);
  EXPECT_EQ(store_.load_program("p").waypoints, square(0.1));
}

TEST_F(ProgramStoreTest, ListDeleteAndRename) {
  store_.save_program("b", square(0.1));
  store_.save_program("a", std::vector<Waypoint>(1));
  auto list = store_.list_programs();
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].name, "a");
  EXPECT_EQ(list[0].waypoint_count, 1);
  EXPECT_EQ(list[1].waypoint_count, 4);

  store_.rename_program("b", "c");
  EXPECT_THROW((void)store_.load_program("b"), NotFoundError);
  EXPECT_EQ(store_.load_program("c").waypoints, square(0.1));
  EXPECT_THROW(store_.rename_program("c", "a"), ConflictError);
  EXPECT_THROW(store_.rename_program("nope", "d"), NotFoundError);
  EXPECT_THROW(store_.rename_program("c", ""), BadRequestError);

  store_.delete_program("a");
  EXPECT_THROW(store_.delete_program("a"), NotFoundError);
  list = store_.list_programs();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].name, "c");
  EXPECT_EQ(store_.database().query_int("SELECT COUNT(*) FROM waypoints"), 4)
      << "the deleted program's waypoints are left";
}

TEST_F(ProgramStoreTest, ProgramsSurviveReopeningTheDatabase) {
  store_.save_program("kept", square(0.15));
  store_.save_program("gone", square(0.1));
  store_.delete_program("gone");
  SessionStore reopened(file_);
  EXPECT_EQ(reopened.load_program("kept").waypoints, square(0.15));
  EXPECT_THROW((void)reopened.load_program("gone"), NotFoundError);
}

TEST_F(ProgramStoreTest, AnEmptyNameIsRefused) {
  EXPECT_THROW(store_.save_program("", square(0.1)), BadRequestError);
}

TEST_F(ProgramStoreTest, ABlendRadiusIsStoredAndUnsetMeansStop) {
  auto points = square(0.1);
  points[1].blend_m = 0.02;
  points[2].blend_m = 0.0;
  store_.save_program("blended", points);
  const Program program = store_.load_program("blended");
  ASSERT_EQ(program.waypoints.size(), 4u);
  EXPECT_EQ(program.waypoints[0].blend_m, std::nullopt);
  EXPECT_EQ(program.waypoints[1].blend_m, 0.02);
  EXPECT_EQ(program.waypoints[2].blend_m, 0.0);
  EXPECT_EQ(program.waypoints, points);
  points[3].blend_m = -0.01;
  EXPECT_THROW(store_.save_program("negative", points), BadRequestError);
  EXPECT_THROW((void)store_.load_program("negative"), NotFoundError);
}

TEST_F(ProgramStoreTest, ProgramsByIdCreateUpdateAndDelete) {
  const std::int64_t id = store_.create_program("first", square(0.1));
  EXPECT_THROW(store_.create_program("first", square(0.2)), ConflictError);
  EXPECT_EQ(store_.load_program_by_id(id).waypoints, square(0.1));
  const std::int64_t other = store_.create_program("second", {});
  EXPECT_NE(other, id);

  store_.update_program(id, "renamed", square(0.3));
  const Program updated = store_.load_program_by_id(id);
  EXPECT_EQ(updated.name, "renamed");
  EXPECT_EQ(updated.waypoints, square(0.3));
  EXPECT_THROW((void)store_.load_program("first"), NotFoundError);
  EXPECT_THROW(store_.update_program(id, "second", {}), ConflictError);
  EXPECT_EQ(store_.load_program_by_id(id).waypoints, square(0.3))
      << "a refused update changes nothing";
  EXPECT_THROW(store_.update_program(999, "x", {}), NotFoundError);

  store_.delete_program_by_id(id);
  EXPECT_THROW((void)store_.load_program_by_id(id), NotFoundError);
  EXPECT_THROW(store_.delete_program_by_id(id), NotFoundError);
  EXPECT_EQ(store_.list_programs().size(), 1u);
  EXPECT_EQ(store_.database().query_int("SELECT COUNT(*) FROM waypoints"), 0);
}

}  // namespace
}  // namespace krhr::store
