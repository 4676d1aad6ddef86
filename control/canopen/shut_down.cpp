#include "control/canopen/shut_down.hpp"

#include <chrono>

#include "control/canopen/heartbeat.hpp"
#include "control/canopen/nmt.hpp"
#include "control/canopen/objects.hpp"
#include "control/canopen/sdo_client.hpp"

namespace krhr::canopen {

std::vector<std::string> shut_down_drives(std::span<can::CanBus* const> buses,
                                          const config::DrivesConfig& config, Clock& clock) {
  std::vector<std::string> lines;
  const auto period = std::chrono::milliseconds(config.heartbeat_ms);
  HeartbeatProducer heartbeat(config.host_node_id, period);
  const auto keep_alive = [&] {
    if (!heartbeat.due(clock.now())) return;
    for (can::CanBus* bus : buses)
      (void)bus->send(heartbeat.frame());
  };
  keep_alive();
  for (std::size_t b = 0; b < buses.size() && b < config.buses.size(); ++b) {
    for (const std::uint8_t n : config.buses[b].nodes) {
      if (buses[b]->send(make_nmt_frame(NmtCommand::kEnterPreOperational, n)) !=
          can::SendResult::kOk) {
        lines.push_back("node " + std::to_string(n) + " on " + std::string(buses[b]->name()) +
                        ": could not send NMT enter pre-operational");
      }
    }
  }
  std::size_t released = 0;
  std::size_t total = 0;
  for (std::size_t b = 0; b < buses.size() && b < config.buses.size(); ++b) {
    for (const std::uint8_t n : config.buses[b].nodes) {
      ++total;
      SdoClient sdo(*buses[b], n, clock, std::chrono::milliseconds(config.sdo_timeout_ms));
      sdo.set_keep_alive(keep_alive, period / 2);
      try {
        sdo.write<std::uint32_t>(od::kConsumerHeartbeatTime, 1, 0);
        ++released;
      } catch (const std::exception& e) {
        lines.push_back(std::string(e.what()) + " (clearing the host heartbeat watch)");
      }
    }
  }
  lines.push_back("shutdown: " + std::to_string(released) + " of " + std::to_string(total) +
                  " drives pre-operational with the host heartbeat watch cleared (0x1016:01 = 0)");
  return lines;
}

}  // namespace krhr::canopen
