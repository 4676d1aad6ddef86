// `krhr bus-plan`: the worst cycle of every CAN bus of the configured drives (DESIGN section 3).
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>

#include "control/canopen/bus_plan.hpp"
#include "control/config/drives_config.hpp"
#include "server/app/commands.hpp"

namespace krhr::app {
namespace {

constexpr const char* kBusPlanUsage =
    "usage: krhr bus-plan [--config FILE] [--rate HZ] [--no-stagger]\n"
    "\n"
    "Prints the worst cycle of every CAN bus of the `drives` section: every frame that can fall\n"
    "into one period at worst-case stuffing (SYNC, the feedback PDOs after the drives' latency,\n"
    "the compute window, the command PDOs, the staggered TPDO2 and heartbeat traffic, blocking\n"
    "by lower-priority frames and EMCY interference), as a timeline per bus, with the feedback\n"
    "deadline it gives. Exits 1 with what would fit when a worst cycle is above 90 % of the\n"
    "period (README 'Bus plan').\n"
    "\n"
    "options:\n"
    "  --config FILE   robot configuration (default: the built-in plan, can0..can2 at 1 kHz)\n"
    "  --rate HZ       control rate instead of drives.rate_hz (250..4000)\n"
    "  --no-stagger    the cycle without staggering (every TPDO2 on the same SYNC, heartbeats\n"
    "                  unphased), for comparison\n"
    "  --help          this text\n";

int usage_error(const std::string& message) {
  std::cerr << "krhr bus-plan: " << message << "\n\n" << kBusPlanUsage;
  return 2;
}

}  // namespace

int run_bus_plan(std::span<const std::string_view> args) {
  std::optional<std::string> config_path;
  std::optional<double> rate_hz;
  bool stagger = true;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    if (a == "--help" || a == "-h") {
      std::cout << kBusPlanUsage;
      return 0;
    }
    if (a == "--no-stagger") {
      stagger = false;
      continue;
    }
    if ((a == "--config" || a == "--rate") && i + 1 >= args.size()) {
      return usage_error(std::string(a) + " needs a value");
    }
    if (a == "--config") {
      config_path = std::string(args[++i]);
    } else if (a == "--rate") {
      const std::string v(args[++i]);
      char* end = nullptr;
      const double r = std::strtod(v.c_str(), &end);
      if (v.empty() || end != v.c_str() + v.size()) {
        return usage_error("--rate " + v + " is not a number (Hz, 250..4000)");
      }
      rate_hz = r;
    } else {
      return usage_error("unknown option '" + std::string(a) + "'");
    }
  }

  config::DrivesConfig drives =
      config_path ? config::load_drives_config(*config_path) : config::DrivesConfig{};
  if (rate_hz) {
    drives.rate_hz = *rate_hz;
    config::validate_drives_config(drives, "--rate");
  }
  canopen::PlanAssumptions assumptions = canopen::plan_assumptions(drives);
  assumptions.stagger = stagger;
  if (!stagger) assumptions.drive_heartbeats = true;
  const canopen::BusPlan plan = canopen::compute_bus_plan(drives, assumptions);
  std::cout << canopen::format_bus_plan(plan);
  try {
    canopen::check_bus_plan(plan);
  } catch (const canopen::BusPlanRefused& e) {
    std::cerr << "krhr bus-plan: refused: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace krhr::app
