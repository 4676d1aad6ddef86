#include "control/sim/sim_drive_config.hpp"

#include <stdexcept>

#include "control/sim/object_dictionary.hpp"

namespace krhr::sim {
namespace {

[[noreturn]] void reject(const char* field, const std::string& value, const char* allowed) {
  throw std::invalid_argument(std::string("SimDriveConfig.") + field + " = " + value +
                              ": allowed " + allowed);
}

}  // namespace

void validate(const SimDriveConfig& c) {
  if (c.node_id < 1 || c.node_id > 127) reject("node_id", std::to_string(c.node_id), "1..127");
  if (c.device_name.size() > ObjectDictionary::kMaxTextBytes)
    reject("device_name", "'" + c.device_name + "'", "at most 32 characters");
  if (c.software_version.size() > ObjectDictionary::kMaxTextBytes)
    reject("software_version", "'" + c.software_version + "'", "at most 32 characters");
  if (c.rated_torque_mNm == 0) reject("rated_torque_mNm", "0", "> 0");
  if (c.current_limit_permille <= 0)
    reject("current_limit_permille", std::to_string(c.current_limit_permille), "1..32767");
  if (c.counts_per_turn <= 0) reject("counts_per_turn", std::to_string(c.counts_per_turn), "> 0");
  if (!(c.velocity_noise_rad_s >= 0.0))
    reject("velocity_noise_rad_s", std::to_string(c.velocity_noise_rad_s), ">= 0");
  if (c.sync_response_latency.count() < 0 ||
      c.sync_response_latency > std::chrono::milliseconds(100))
    reject("sync_response_latency", std::to_string(c.sync_response_latency.count()),
           "0 .. 100 ms in ns");
  if (c.boot_time.count() < 0) reject("boot_time", std::to_string(c.boot_time.count()), ">= 0 ns");
  if (c.fault_reaction_time.count() < 0)
    reject("fault_reaction_time", std::to_string(c.fault_reaction_time.count()), ">= 0 ns");
  if (c.quick_stop_time.count() < 0)
    reject("quick_stop_time", std::to_string(c.quick_stop_time.count()), ">= 0 ns");
  if (c.sdo_timeout.count() <= 0)
    reject("sdo_timeout", std::to_string(c.sdo_timeout.count()), "> 0 ns");
}

}  // namespace krhr::sim
