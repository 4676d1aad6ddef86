// `krhr drives scan|check`: bring-up tools for a person with real drives (control/canopen/
// drive_scan.hpp, drive_check.hpp), over SocketCAN or a cannelloni UDP tunnel.
#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "control/canopen/clock.hpp"
#include "control/canopen/drive_check.hpp"
#include "control/canopen/drive_scan.hpp"
#include "control/config/drives_config.hpp"
#include "server/app/bus_tool_options.hpp"
#include "server/app/commands.hpp"

namespace krhr::app {
namespace {

constexpr const char* kUsage =
    "usage: krhr drives scan --can LIST [--config FILE]\n"
    "       krhr drives check --can LIST [--config FILE] [--cycles N]\n"
    "\n"
    "scan   NMT reset communication on every bus, then per node that boots: identity 0x1018,\n"
    "       device name 0x1008, software version 0x100A, supported modes 0x6502 (CST bit),\n"
    "       rated torque 0x6076 and the error history 0x1003, as a table. Names the nodes the\n"
    "       configuration expects that did not answer and those that answered but are not\n"
    "       configured. Writes nothing. Exit 0 when every configured node answered, else 1.\n"
    "check  the station's whole bring-up with every value read back (PDO maps included), then\n"
    "       the cyclic exchange (SYNC, TPDOs, heartbeats) for --cycles periods without any\n"
    "       RPDO: no power stage is enabled. Then the drives are left pre-operational with the\n"
    "       host heartbeat watch cleared. Exit 0 when every drive is ready, else 1 with what is\n"
    "       wrong, per node.\n"
    "\n"
    "options:\n"
    "  --can LIST      one entry per bus of the plan, comma separated: a SocketCAN interface\n"
    "                  (can0) or udp://HOST:PORT?local=LPORT (cannelloni UDP)\n"
    "  --config FILE   robot configuration with the drive plan (default: config/robot.json)\n"
    "  --cycles N      check: periods of cyclic exchange (default: half a second's worth)\n"
    "  --help          this text\n";

}  // namespace

int run_drives(std::span<const std::string_view> args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kUsage;
    return 0;
  }
  const std::string_view what = args.empty() ? std::string_view{} : args[0];
  BusToolOptions options;
  std::uint64_t cycles = 0;
  config::DrivesConfig drives;
  try {
    if (what != "scan" && what != "check") {
      throw UsageError(what.empty() ? "say scan or check"
                                    : "unknown action '" + std::string(what) + "' (scan or check)");
    }
    ArgReader reader(args.subspan(1));
    while (reader.more()) {
      const std::string_view a = reader.option();
      if (a == "--help" || a == "-h") {
        std::cout << kUsage;
        return 0;
      }
      if (options.take(a, reader)) continue;
      if (a == "--cycles" && what == "check") {
        cycles = parse_count(a, reader.value(), 1, 10'000'000);
      } else {
        throw UsageError("unknown option '" + std::string(a) + "'");
      }
    }
    options.finish();
    drives = config::load_drives_config(options.config_path);
    options.check_bus_count(drives);
  } catch (const UsageError& e) {
    std::cerr << "krhr drives: " << e.what() << "\n\n" << kUsage;
    return 2;
  }
  const std::size_t bus_count = options.can.size();
  OpenBuses buses = open_plan_buses(options.can, drives);
  canopen::SteadyClock clock;

  if (what == "scan") {
    std::cout << "krhr drives scan: NMT reset communication on " << bus_count
              << " buses, listening " << drives.boot_timeout_ms << " ms at most\n";
    const canopen::ScanReport report = canopen::scan_drives(buses.ptrs, drives, clock);
    for (const std::string& line : canopen::format_scan(report, drives))
      std::cout << line << "\n";
    return report.complete() ? 0 : 1;
  }

  if (cycles == 0) cycles = static_cast<std::uint64_t>(drives.rate_hz / 2);
  std::cout << "krhr drives check: bring-up of " << drives.drive_count() << " drives, then "
            << cycles << " cycles at " << drives.rate_hz << " Hz without enabling them\n";
  const auto wait_until = [&clock](std::chrono::nanoseconds t) {
    const auto left = t - clock.now();
    if (left.count() > 0) std::this_thread::sleep_for(left);
  };
  const canopen::CheckReport report =
      canopen::check_drives(buses.ptrs, drives, clock, wait_until, cycles);
  for (const std::string& line : report.lines)
    std::cout << "  " << line << "\n";
  for (const std::string& line : canopen::format_check(report))
    std::cout << line << "\n";
  return report.ready() ? 0 : 1;
}

}  // namespace krhr::app
