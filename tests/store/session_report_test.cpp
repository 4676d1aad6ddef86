#include "server/store/session_report.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace krhr::store {
namespace {

TEST(SessionReport, DurationsReadAsSecondsMinutesOrHours) {
  EXPECT_EQ(format_duration(12.34), "12.3 s");
  EXPECT_EQ(format_duration(245), "4:05");
  EXPECT_EQ(format_duration(3723), "1:02:03");
  EXPECT_EQ(format_duration(-1), "-");
}

TEST(SessionReport, TheTableHasOneLinePerSessionAndSaysWhichRuns) {
  SessionPage page;
  page.total = 7;
  page.page = 2;
  page.per_page = 2;
  SessionSummary running{.id = 5,
                         .started_at = "2024-05-01T12:00:00.000Z",
                         .ended_at = {},
                         .end_reason = {},
                         .duration_s = 3.5,
                         .sample_count = 875,
                         .fault_count = 0};
  SessionSummary crashed = running;
  crashed.id = 4;
  crashed.end_reason = EndReason::kCrashed;
  crashed.fault_count = 2;
  page.sessions = {running, crashed};
  std::ostringstream out;
  write_session_table(out, page);
  const std::string text = out.str();
  EXPECT_NE(text.find("     5  2024-05-01T12:00:00.000Z       3.5 s         875       0  running"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("2  crashed"), std::string::npos) << text;
  EXPECT_NE(text.find("(3-4 of 7, newest first)"), std::string::npos) << text;
}

TEST(SessionReport, DetailsListTheEvents) {
  SessionDetails s;
  s.id = 3;
  s.started_at = "2024-05-01T12:00:00.000Z";
  s.ended_at = "2024-05-01T12:01:00.000Z";
  s.end_reason = EndReason::kStopped;
  s.duration_s = 60;
  s.sample_rate_hz = 1000;
  s.log_hz = 250;
  s.fault_count = 1;
  s.event_count = 1;
  EventRecord fault;
  fault.t_s = 12.5;
  fault.kind = "fault";
  fault.role = "system";
  fault.code = 17;
  fault.text = "leg 2 near singular";
  std::ostringstream out;
  write_session_details(out, s, {fault});
  const std::string text = out.str();
  EXPECT_NE(text.find("2024-05-01T12:01:00.000Z (stopped)"), std::string::npos) << text;
  EXPECT_NE(text.find("1000 Hz, logged at 250 Hz"), std::string::npos) << text;
  EXPECT_NE(text.find("1 (1 fault)"), std::string::npos) << text;
  EXPECT_NE(text.find("12.500  fault"), std::string::npos) << text;
  EXPECT_NE(text.find("leg 2 near singular"), std::string::npos) << text;
}

}  // namespace
}  // namespace krhr::store
