#include "server/store/session_writer.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "server/store/sample_columns.hpp"
#include "server/store/session_store.hpp"
#include "server/store/statement.hpp"
#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

class SessionWriterTest : public ::testing::Test {
 protected:
  SessionWriterTest()
      : store_(folder_.file("writer.db")), id_(store_.begin_session("test", "{}", 1000)) {}

  std::int64_t count(const std::string& sql) { return store_.database().query_int(sql); }

  test::TempFolder folder_;
  SessionStore store_;
  std::int64_t id_;
  rt::SpscRing<rt::Sample> samples_{8192};
  rt::SpscRing<rt::Event> events_{256};
};

TEST_F(SessionWriterTest, FiveSecondsAt1kHzAreStoredAt250Hz) {
  SessionWriter writer(store_.path(), id_, samples_, events_, {.log_hz = 250});
  writer.start();
  for (std::uint64_t k = 0; k < 5000; ++k) {
    ASSERT_TRUE(samples_.push(test::synthetic_sample(k, static_cast<double>(k) / 1000.0)));
  }
  writer.stop();

  const std::int64_t stored =
      count("SELECT COUNT(*) FROM samples WHERE session_id = " + std::to_string(id_));
  EXPECT_NEAR(static_cast<double>(stored), 1250.0, 0.02 * 1250.0);
  EXPECT_EQ(writer.stats().samples_received, 5000u);
  EXPECT_EQ(writer.stats().samples_written, static_cast<std::uint64_t>(stored));
  EXPECT_EQ(writer.stats().samples_lost, 0u);

  const SessionDetails details = store_.session(id_);
  EXPECT_EQ(details.sample_count, stored);
  EXPECT_EQ(details.log_hz, 250.0);
  EXPECT_GE(details.duration_s, 4.99);

  // Every stored row is the sample of its cycle, column for column.
  Statement rows(store_.database(), "SELECT " + sample_select_list() +
                                        " FROM samples WHERE session_id = ? ORDER BY t");
  rows.bind(1, id_);
  std::int64_t checked = 0;
  double previous_t = -1;
  while (rows.step()) {
    const rt::Sample got = read_sample(rows, 0);
    const rt::Sample want = test::synthetic_sample(got.seq, static_cast<double>(got.seq) / 1000.0);
    EXPECT_EQ(got.t_s, want.t_s);
    EXPECT_EQ(got.mode, want.mode);
    EXPECT_EQ(sample_values(got), sample_values(want)) << "seq " << got.seq;
    EXPECT_GT(got.t_s - previous_t, 0.0035) << "more than one sample per 4 ms interval";
    previous_t = got.t_s;
    ++checked;
  }
  EXPECT_EQ(checked, stored);
}

TEST_F(SessionWriterTest, LogRateZeroKeepsEveryCycle) {
  SessionWriter writer(store_.path(), id_, samples_, events_, {.log_hz = 0});
  for (std::uint64_t k = 0; k < 777; ++k) {
    ASSERT_TRUE(samples_.push(test::synthetic_sample(k, static_cast<double>(k) / 1000.0)));
  }
  writer.stop();
  EXPECT_EQ(store_.session(id_).sample_count, 777);
}

TEST_F(SessionWriterTest, EventsAndParameterChangesAreStoredWithWhoDidThem) {
  SessionWriter writer(store_.path(), id_, samples_, events_);
  rt::Event mode_change;
  mode_change.t_s = 0.5;
  mode_change.kind = rt::EventKind::kModeChange;
  mode_change.set_name("guide");
  mode_change.set_text("hold -> guide");
  rt::Event fault;
  fault.t_s = 1.25;
  fault.kind = rt::EventKind::kFault;
  fault.code = 0x2310;
  fault.detail = 4;
  fault.set_text("following error on drive 4");
  rt::Event record;
  record.t_s = 0.75;
  record.kind = rt::EventKind::kOperatorAction;
  record.actor = rt::Actor::kOperator;  // the control thread stamps the sender of a command
  record.set_name("record_waypoint");
  ASSERT_TRUE(events_.push(mode_change));
  ASSERT_TRUE(events_.push(fault));
  ASSERT_TRUE(events_.push(record));
  rt::Event viewer_joined;
  viewer_joined.t_s = 0.9;
  viewer_joined.kind = rt::EventKind::kOperatorAction;
  viewer_joined.set_name("viewer_connected");
  writer.submit(viewer_joined, Role::kViewer);
  writer.submit(ParamChange{1.0, "guide.damping", 2.0, 3.5, "N s/m", Role::kOperator});
  writer.stop();

  const auto events = store_.events(id_);
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0].kind, "mode_change");
  EXPECT_EQ(events[0].name, "guide");
  EXPECT_EQ(events[0].text, "hold -> guide");
  EXPECT_EQ(events[0].role, "system");
  EXPECT_EQ(events[1].name, "record_waypoint");
  EXPECT_EQ(events[1].role, "operator");
  EXPECT_EQ(events[2].name, "viewer_connected");
  EXPECT_EQ(events[2].role, "viewer");
  EXPECT_EQ(events[3].kind, "fault");
  EXPECT_EQ(events[3].code, 0x2310);
  EXPECT_EQ(events[3].detail, 4);
  EXPECT_EQ(events[3].t_s, 1.25);
  EXPECT_EQ(store_.session(id_).fault_count, 1);

  const auto changes = store_.param_changes(id_);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].name, "guide.damping");
  EXPECT_EQ(changes[0].old_value, 2.0);
  EXPECT_EQ(changes[0].new_value, 3.5);
  EXPECT_EQ(changes[0].unit, "N s/m");
  EXPECT_EQ(changes[0].role, "operator");
}

TEST_F(SessionWriterTest, AParameterChangeEventIsAlsoAParamChangesRowByTheOperator) {
  SessionWriter writer(store_.path(), id_, samples_, events_);
  rt::Event change;
  change.t_s = 2.5;
  change.kind = rt::EventKind::kParamChange;
  change.actor = rt::Actor::kOperator;
  change.set_name("torque_limit");
  change.set_text("N m");
  change.old_value = 1.0;
  change.new_value = 0.8;
  ASSERT_TRUE(events_.push(change));
  writer.stop();

  const auto events = store_.events(id_);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "param_change");
  EXPECT_EQ(events[0].role, "operator") << "the role is the one the event carries";
  EXPECT_EQ(events[0].old_value, 1.0);
  EXPECT_EQ(events[0].new_value, 0.8);
  const auto changes = store_.param_changes(id_);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].t_s, 2.5);
  EXPECT_EQ(changes[0].name, "torque_limit");
  EXPECT_EQ(changes[0].old_value, 1.0);
  EXPECT_EQ(changes[0].new_value, 0.8);
  EXPECT_EQ(changes[0].unit, "N m");
  EXPECT_EQ(changes[0].role, "operator");
}

TEST_F(SessionWriterTest, RingOverflowIsRecordedAsADataGapWithTheCount) {
  rt::SpscRing<rt::Sample> small(100);
  SessionWriter writer(store_.path(), id_, small, events_, {.log_hz = 0});
  for (std::uint64_t k = 0; k < 150; ++k) {
    (void)small.push(test::synthetic_sample(k, static_cast<double>(k) / 1000.0));
  }
  ASSERT_EQ(small.dropped(), 50u);
  writer.stop();

  EXPECT_EQ(store_.session(id_).sample_count, 100);
  EXPECT_EQ(writer.stats().samples_lost, 50u);
  const auto events = store_.events(id_);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "data_gap");
  EXPECT_EQ(events[0].detail, 50);
  EXPECT_EQ(events[0].name, "sample ring");
  EXPECT_DOUBLE_EQ(events[0].t_s, 0.099);  // the last sample that made it
}

TEST_F(SessionWriterTest, OverflowBeforeTheWriterExistedIsNotCountedAgain) {
  rt::SpscRing<rt::Sample> small(10);
  for (std::uint64_t k = 0; k < 15; ++k)
    (void)small.push(test::synthetic_sample(k, 0.001 * k));
  SessionWriter writer(store_.path(), id_, small, events_, {.log_hz = 0});
  writer.stop();
  EXPECT_TRUE(store_.events(id_).empty());
}

TEST_F(SessionWriterTest, BlackBoxesAreStoredAtFullRate) {
  SessionWriter writer(store_.path(), id_, samples_, events_);
  BlackBox box{
      .t_fault_s = 12.0, .fault_code = 17, .fault_text = "leg 2 near singular", .samples = {}};
  for (std::uint64_t k = 0; k < 2000; ++k) {
    box.samples.push_back(test::synthetic_sample(10000 + k, 10.0 + 0.001 * static_cast<double>(k)));
  }
  writer.submit(box);
  writer.stop();

  const auto boxes = store_.black_boxes(id_);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].fault_code, 17);
  EXPECT_EQ(boxes[0].fault_text, "leg 2 near singular");
  EXPECT_EQ(boxes[0].t_fault_s, 12.0);
  EXPECT_EQ(boxes[0].sample_count, 2000);
  const auto samples = store_.black_box_samples(boxes[0].id);
  ASSERT_EQ(samples.size(), 2000u);
  for (std::size_t k = 0; k < samples.size(); k += 97) {
    EXPECT_EQ(samples[k].seq, box.samples[k].seq);
    EXPECT_EQ(sample_values(samples[k]), sample_values(box.samples[k]));
  }
  EXPECT_EQ(store_.session(id_).black_box_count, 1);
}

TEST_F(SessionWriterTest, TheThreadCommitsWhileItRunsAndEmptiesTheWalWhenStopped) {
  SessionWriter writer(store_.path(), id_, samples_, events_,
                       {.log_hz = 0, .period = std::chrono::milliseconds(10)});
  writer.start();
  for (std::uint64_t k = 0; k < 100; ++k)
    ASSERT_TRUE(samples_.push(test::synthetic_sample(k, 0.001 * k)));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (store_.session(id_).sample_count < 100 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(store_.session(id_).sample_count, 100) << "nothing committed before stop()";
  writer.stop();
  EXPECT_GE(writer.stats().batches, 1u);
  EXPECT_EQ(writer.stats().last_error, "");
  EXPECT_EQ(std::filesystem::file_size(store_.path().string() + "-wal"), 0u);
}

TEST_F(SessionWriterTest, AFailedCommitIsRetriedWithTheNextBatch) {
  store_.database().exec(
      "CREATE TRIGGER refuse BEFORE INSERT ON samples BEGIN SELECT RAISE(ABORT, 'disk full'); END");
  SessionWriter writer(store_.path(), id_, samples_, events_, {.log_hz = 0});
  for (const auto& s : test::synthetic_samples(30, 1000))
    ASSERT_TRUE(samples_.push(s));
  EXPECT_EQ(writer.write_batch(), 0u);
  EXPECT_EQ(writer.stats().failed_batches, 1u);
  EXPECT_NE(writer.stats().last_error.find("disk full"), std::string::npos);

  store_.database().exec("DROP TRIGGER refuse");
  for (const auto& s : test::synthetic_samples(20, 1000, 30))
    ASSERT_TRUE(samples_.push(s));
  EXPECT_EQ(writer.write_batch(), 50u);
  EXPECT_EQ(store_.session(id_).sample_count, 50);
  EXPECT_EQ(writer.stats().samples_lost, 0u);
}

TEST_F(SessionWriterTest, AWriterNeedsARunningSession) {
  EXPECT_THROW(SessionWriter(store_.path(), id_ + 100, samples_, events_), NotFoundError);
  store_.end_session(id_, EndReason::kStopped);
  EXPECT_THROW(SessionWriter(store_.path(), id_, samples_, events_), ConflictError);
}

TEST_F(SessionWriterTest, ANegativeLogRateIsRefused) {
  EXPECT_THROW(SessionWriter(store_.path(), id_, samples_, events_, {.log_hz = -1}),
               BadRequestError);
}

}  // namespace
}  // namespace krhr::store

namespace krhr::store {
namespace {

TEST(SessionWriterBlackBox, AFaultEventStoresTheTwoSecondsBeforeItAtFullRate) {
  test::TempFolder folder;
  SessionStore store(folder.file("bb.db"));
  const std::int64_t id = store.begin_session("test", "{}", 250);
  rt::SpscRing<rt::Sample> samples(8192);
  rt::SpscRing<rt::Event> events(64);
  SessionWriter writer(store.path(), id, samples, events, {.log_hz = 250});
  // 3 s at 1 kHz, a fault at t = 2.5 s, then 50 ms more (as the ring delivers them).
  for (std::uint64_t k = 0; k < 2550; ++k) {
    ASSERT_TRUE(samples.push(test::synthetic_sample(k, static_cast<double>(k) / 1000.0)));
  }
  rt::Event fault;
  fault.kind = rt::EventKind::kFault;
  fault.t_s = 2.5;
  fault.code = 31;
  fault.set_text("a drive stopped answering");
  ASSERT_TRUE(events.push(fault));
  writer.write_batch();

  const auto boxes = store.black_boxes(id);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_DOUBLE_EQ(boxes[0].t_fault_s, 2.5);
  const auto box = store.black_box_samples(boxes[0].id);
  ASSERT_EQ(box.size(), 2001u);  // every cycle of [0.5, 2.5] s, not the 250 Hz log rate
  EXPECT_DOUBLE_EQ(box.front().t_s, 0.5);
  EXPECT_DOUBLE_EQ(box.back().t_s, 2.5);
  for (std::size_t i = 1; i < box.size(); ++i)
    EXPECT_EQ(box[i].seq, box[i - 1].seq + 1);
}

}  // namespace
}  // namespace krhr::store
