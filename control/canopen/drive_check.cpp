#include "control/canopen/drive_check.hpp"

#include <algorithm>
#include <cstdio>

#include "control/canopen/drive_set.hpp"
#include "control/canopen/emcy.hpp"
#include "control/canopen/sdo_client.hpp"
#include "control/canopen/shut_down.hpp"

namespace krhr::canopen {
namespace {

constexpr std::uint16_t kErrorCode = 0x603F;  // CiA 402: the last error

std::string node_name(const CheckedDrive& d) {
  return "node " + std::to_string(d.bring_up.node) + " on " + d.bus_name;
}

void run_exchange(std::span<can::CanBus* const> buses, const config::DrivesConfig& config,
                  Clock& clock, const WaitUntil& wait_until, std::uint64_t cycles,
                  CheckReport& report) {
  DriveSet set(buses, config, clock);
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / config.rate_hz));
  std::chrono::nanoseconds next = clock.now();
  for (std::uint64_t c = 0; c < cycles; ++c) {
    set.begin_cycle();
    (void)set.collect_feedback();
    for (const DriveEvent& e : set.events().items()) {
      if (e.drive < 0) continue;
      CheckedDrive& d = report.drives[static_cast<std::size_t>(e.drive)];
      if (!d.bring_up.ok()) continue;
      if (e.kind == DriveEventKind::kMalformedFrame) ++d.malformed;
      if (e.kind == DriveEventKind::kEmcy || e.kind == DriveEventKind::kMalformedFrame ||
          e.kind == DriveEventKind::kHeartbeatLost || e.kind == DriveEventKind::kBootUp) {
        char code[16];
        std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(e.code));
        report.lines.push_back(node_name(d) + ": " + std::string(to_string(e.kind)) + " " + code +
                               " " + std::string(e.text));
      }
    }
    for (std::size_t i = 0; i < set.size(); ++i) {
      const DriveFeedback& fb = set.feedback(i);
      CheckedDrive& d = report.drives[i];
      ++d.cycles;
      d.fresh += fb.fresh ? 1 : 0;
      d.status_updates += fb.status_fresh ? 1 : 0;
      d.late = fb.late_frames;
      d.state = fb.state;
      d.emcy_code = fb.emcy_code;
      d.heartbeat_lost = d.heartbeat_lost || fb.heartbeat_lost;
    }
    next += period;
    wait_until(next);
  }
}

}  // namespace

bool CheckReport::ready() const noexcept {
  return !drives.empty() &&
         std::all_of(drives.begin(), drives.end(), [](const CheckedDrive& d) { return d.ready(); });
}

CheckReport check_drives(std::span<can::CanBus* const> buses, const config::DrivesConfig& config,
                         Clock& clock, const WaitUntil& wait_until, std::uint64_t cycles) {
  CheckReport report;
  BringUpReport up = check_bring_up(buses, config, clock);
  report.lines = up.lines;
  for (const NodeBringUp& n : up.nodes) {
    CheckedDrive d;
    d.bring_up = n;
    d.bus_name = std::string(buses[n.bus]->name());
    if (!n.ok()) d.problems.push_back(n.error.empty() ? "did not come up" : n.error);
    report.drives.push_back(std::move(d));
  }
  const bool any_up =
      std::any_of(up.nodes.begin(), up.nodes.end(), [](const NodeBringUp& n) { return n.ok(); });
  if (any_up && cycles > 0) run_exchange(buses, config, clock, wait_until, cycles, report);

  // A drive in fault says why in 0x603F (CiA 402 error code) when no EMCY came during the run.
  for (CheckedDrive& d : report.drives) {
    const bool fault =
        d.state == Cia402State::kFault || d.state == Cia402State::kFaultReactionActive;
    if (!d.bring_up.ok() || !fault || d.emcy_code != 0) continue;
    SdoClient sdo(*buses[d.bring_up.bus], d.bring_up.node, clock,
                  std::chrono::milliseconds(config.sdo_timeout_ms));
    try {
      d.emcy_code = sdo.read<std::uint16_t>(kErrorCode, 0);
    } catch (const SdoError& e) {
      report.lines.push_back(e.what());
    }
  }
  for (CheckedDrive& d : report.drives) {
    if (!d.bring_up.ok() || cycles == 0) continue;
    if (d.fresh == 0 && d.late == 0) d.problems.push_back("no TPDO1 answered SYNC");
    if (d.status_updates == 0) d.problems.push_back("no TPDO2 (statusword) arrived");
    if (d.malformed != 0) {
      d.problems.push_back(std::to_string(d.malformed) +
                           " frames of the wrong length (TPDO or EMCY)");
    }
    if (d.heartbeat_lost) d.problems.push_back("heartbeat lost during the exchange");
    if (d.state == Cia402State::kFault || d.state == Cia402State::kFaultReactionActive) {
      char code[8];
      std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(d.emcy_code));
      d.problems.push_back(std::string("in CiA 402 fault") +
                           (d.emcy_code != 0 ? std::string(" (last error ") + code + " " +
                                                   std::string(emcy_code_text(d.emcy_code)) + ")"
                                             : std::string()) +
                           ": reset it (controlword 0x80) or clear its cause");
    } else if (d.state == Cia402State::kOperationEnabled ||
               d.state == Cia402State::kQuickStopActive) {
      d.problems.push_back("its power stage is on (" + std::string(to_string(d.state)) +
                           ") although krhr never enabled it");
    } else if (d.status_updates != 0 &&
               (d.state == Cia402State::kUnknown || d.state == Cia402State::kNotReadyToSwitchOn)) {
      d.problems.push_back("CiA 402 state " + std::string(to_string(d.state)));
    }
  }
  for (std::string& line : shut_down_drives(buses, config, clock))
    report.lines.push_back(std::move(line));
  return report;
}

std::vector<std::string> format_check(const CheckReport& report) {
  std::vector<std::string> lines;
  for (const CheckedDrive& d : report.drives) {
    char figures[200] = "";
    if (d.cycles > 0) {
      std::snprintf(figures, sizeof figures,
                    " (%llu cycles: TPDO1 in time %llu, late %llu; TPDO2 %llu; state %s)",
                    static_cast<unsigned long long>(d.cycles),
                    static_cast<unsigned long long>(d.fresh),
                    static_cast<unsigned long long>(d.late),
                    static_cast<unsigned long long>(d.status_updates),
                    std::string(to_string(d.state)).c_str());
    }
    if (d.ready()) {
      lines.push_back(node_name(d) + ": ready" + figures);
    } else {
      for (const std::string& p : d.problems)
        lines.push_back(node_name(d) + ": NOT READY: " + p + (d.cycles > 0 ? figures : ""));
    }
  }
  const auto ready = std::count_if(report.drives.begin(), report.drives.end(),
                                   [](const CheckedDrive& d) { return d.ready(); });
  lines.push_back(std::to_string(ready) + " of " + std::to_string(report.drives.size()) +
                  " drives ready" + (report.ready() ? "" : ": fix what is listed above"));
  return lines;
}

}  // namespace krhr::canopen
