#include <chrono>
#include <stdexcept>

#include "control/can/can_trace.hpp"
#include "tests/fuzz/harness.hpp"

namespace krhr::fuzz {

// A line parses, or is refused with std::invalid_argument quoting it. A parsed line formats
// (microseconds) and parses back to the same record.
void candump_line(Input data) {
  const std::string_view line = as_text(data);
  can::CandumpRecord record;
  try {
    record = can::parse_candump_line(line);
  } catch (const std::invalid_argument& e) {
    check(std::string_view(e.what()).starts_with("candump line '"),
          "a refusal quotes the line: " + std::string(e.what()));
    return;
  }
  check(record.time.count() >= 0, "negative time from a line");
  check(record.frame.id <= can::kMaxStandardId && record.frame.dlc <= can::kMaxDlc,
        "frame id or dlc out of range");
  if (record.frame.rtr) {
    for (auto b : record.frame.data)
      check(b == 0, "a remote frame carries data");
  }
  const std::string text =
      can::format_candump_line(record.time, record.interface_name, record.frame);
  check(text.size() <= can::kMaxCandumpLineLength, "formatted line longer than its bound");
  const can::CandumpRecord again = can::parse_candump_line(text);
  const auto us = std::chrono::floor<std::chrono::microseconds>(record.time);
  check(again.time == us, "time changed in the round trip: " + text);
  check(again.interface_name == record.interface_name, "name changed in the round trip: " + text);
  check(again.frame == record.frame, "frame changed in the round trip: " + text);
}

}  // namespace krhr::fuzz
