#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string_view>

#include "control/sim/robot_dynamics_params.hpp"

// The `sim` section of the configuration file: the physics of the simulated robot. Every key
// is optional and defaults to RobotDynamicsParams{}, so a file without `sim` is complete. Keys
// are the field names of RobotDynamicsParams (SI units, as their suffixes say). The payload the
// controller compensates is configured with the controller, not here.
namespace krhr::config {

// Parses the `sim` object. Throws std::runtime_error naming `source_name`, the key, the value
// and what is allowed (also for unknown keys).
[[nodiscard]] sim::RobotDynamicsParams parse_sim_section(const nlohmann::json& sim,
                                                         std::string_view source_name);

// The `sim` object of a whole document if it has one, else the defaults.
[[nodiscard]] sim::RobotDynamicsParams sim_params_from_document(const nlohmann::json& doc,
                                                                std::string_view source_name);

// The inverse of parse_sim_section (every key written).
[[nodiscard]] nlohmann::json sim_params_to_json(const sim::RobotDynamicsParams& params);

}  // namespace krhr::config
