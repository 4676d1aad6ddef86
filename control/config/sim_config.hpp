#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string_view>

#include "control/sim/robot_dynamics_params.hpp"
#include "control/sim/sim_bus_timing.hpp"

// The `sim` section of the configuration file: the physics of the simulated robot and the
// timing of its drives. Every key is optional and defaults to RobotDynamicsParams{} and
// SimBusTiming{}, so a file without `sim` is complete. Keys are the field names of
// RobotDynamicsParams (SI units, as their suffixes say) and drive_sync_latency_us (integer
// microseconds, 0..10000: SYNC end to the simulated drives' TPDOs). The payload the controller
// compensates is configured with the controller, not here.
namespace krhr::config {

// Parses the `sim` object. Throws std::runtime_error naming `source_name`, the key, the value
// and what is allowed (also for unknown keys).
[[nodiscard]] sim::RobotDynamicsParams parse_sim_section(const nlohmann::json& sim,
                                                         std::string_view source_name);

// The `sim` object of a whole document if it has one, else the defaults.
[[nodiscard]] sim::RobotDynamicsParams sim_params_from_document(const nlohmann::json& doc,
                                                                std::string_view source_name);

// The drives' timing of the `sim` object / of a whole document (defaults when absent). Throws
// like parse_sim_section.
[[nodiscard]] sim::SimBusTiming parse_sim_timing(const nlohmann::json& sim,
                                                 std::string_view source_name);
[[nodiscard]] sim::SimBusTiming sim_timing_from_document(const nlohmann::json& doc,
                                                         std::string_view source_name);

// The inverse of parse_sim_section (every physics key written).
[[nodiscard]] nlohmann::json sim_params_to_json(const sim::RobotDynamicsParams& params);

}  // namespace krhr::config
