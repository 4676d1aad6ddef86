#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "control/can/can_bus.hpp"
#include "control/config/drives_config.hpp"
#include "server/app/cli_args.hpp"

namespace krhr::app {

// The options the bus tools (`drives`, `sim-drives`) share: --can LIST (required, one entry per
// bus of the plan) and --config FILE (default: the shipped robot).
struct BusToolOptions {
  std::vector<std::string> can;
  std::string config_path;

  // Takes `option` (and its value) if it is one of these; false when it is not.
  bool take(std::string_view option, ArgReader& reader);
  // After the options: --can was given (UsageError otherwise); the configuration is located.
  void finish();
  // UsageError unless --can has one entry per bus of `drives`.
  void check_bus_count(const config::DrivesConfig& drives) const;
};

// The buses of --can, in plan order; a SocketCAN bus renames its bus in `drives` after the
// interface (can::bus_name_for).
struct OpenBuses {
  std::vector<std::unique_ptr<can::CanBus>> owned;
  std::vector<can::CanBus*> ptrs;
};
[[nodiscard]] OpenBuses open_plan_buses(const std::vector<std::string>& can,
                                        config::DrivesConfig& drives);

}  // namespace krhr::app
