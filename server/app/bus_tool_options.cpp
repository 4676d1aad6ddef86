#include "server/app/bus_tool_options.hpp"

#include "control/can/can_endpoint.hpp"
#include "server/app/config_location.hpp"

namespace krhr::app {

bool BusToolOptions::take(std::string_view option, ArgReader& reader) {
  if (option == "--can") {
    can = parse_can_list(reader.value());
  } else if (option == "--config") {
    config_path = std::string(reader.value());
  } else {
    return false;
  }
  return true;
}

void BusToolOptions::finish() {
  if (can.empty()) throw UsageError("--can is required (one entry per bus of the plan)");
  if (config_path.empty()) config_path = locate_data_path("config/robot.json").string();
}

void BusToolOptions::check_bus_count(const config::DrivesConfig& drives) const {
  if (can.size() != drives.buses.size()) {
    throw UsageError("--can names " + std::to_string(can.size()) +
                     " buses but the drive plan has " + std::to_string(drives.buses.size()) +
                     " (one entry per bus, in plan order)");
  }
}

OpenBuses open_plan_buses(const std::vector<std::string>& can, config::DrivesConfig& drives) {
  OpenBuses buses;
  for (std::size_t b = 0; b < can.size(); ++b) {
    const can::CanEndpoint endpoint = can::parse_can_endpoint(can[b]);
    drives.buses[b].name = can::bus_name_for(endpoint, drives.buses[b].name);
    buses.owned.push_back(can::open_can_bus(endpoint, drives.buses[b].name));
    buses.ptrs.push_back(buses.owned.back().get());
  }
  return buses;
}

}  // namespace krhr::app
