// A fault in closed loop leaves its black box in the session database: the station, the
// logger's rings and the session writer together, as `krhr serve` runs them.
#include <gtest/gtest.h>

#include "server/store/session_store.hpp"
#include "server/store/session_writer.hpp"
#include "tests/station/station_fixture.hpp"
#include "tests/store/store_test_support.hpp"

namespace {

using krhr::controller::Mode;

TEST(StationBlackBox, ASilentDriveFaultStoresTheTwoSecondsBeforeIt) {
  krhr::store::test::TempFolder folder;
  krhr::store::SessionStore store(folder.file("session.db"));
  const std::int64_t id = store.begin_session("test", "{}", 250);
  krhr::rt::Station station(krhr::test::default_sim_settings());
  krhr::store::SessionWriter writer(store.path(), id, station.channels().samples,
                                    station.channels().events_for_store, {.log_hz = 250});
  // The writer is driven by hand here (stepped time runs far faster than its 100 ms period).
  auto run = [&](double seconds) {
    for (double done = 0; done < seconds; done += 1.0) {
      station.run_for(std::min(1.0, seconds - done));
      writer.write_batch();
    }
  };
  run(3.0);
  ASSERT_EQ(krhr::test::apply(station, krhr::test::set_mode(Mode::kGuide)).status,
            krhr::controller::CommandStatus::kOk);
  run(2.5);
  station.sim()->drive(7).set_fault(krhr::sim::InjectedFault::kSilence, true);
  run(0.5);
  ASSERT_EQ(station.channels().state.load().mode, Mode::kFault);

  const auto boxes = store.black_boxes(id);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].fault_code, static_cast<int>(krhr::controller::FaultCode::kDriveSilent));
  const auto samples = store.black_box_samples(boxes[0].id);
  // Every control cycle of the 2 s before the fault (1 kHz), not the 250 Hz of the log.
  EXPECT_NEAR(static_cast<double>(samples.size()), 2001.0, 2.0);
  EXPECT_NEAR(samples.back().t_s, boxes[0].t_fault_s, 1e-3);
  EXPECT_EQ(samples.front().mode, Mode::kGuide);  // guiding until the fault cycle
  EXPECT_EQ(samples.back().mode, Mode::kFault);
  EXPECT_EQ(station.channels().samples.dropped(), 0u);
}

}  // namespace
