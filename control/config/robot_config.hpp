#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string_view>

#include "control/kinematics/geometry.hpp"

namespace krhr::config {

// The robot configuration (config/robot.json). Each section has defaults except `geometry`,
// which must be complete. Later sections (drives, sim, controller, server) are added here.
struct RobotConfig {
  kin::Geometry geometry;
  nlohmann::json raw;  // the whole document as read, for the sections parsed elsewhere
};

// Reads and validates a configuration file. Throws std::runtime_error whose message names the
// file, the key, the offending value and what is allowed.
[[nodiscard]] RobotConfig load_robot_config(const std::filesystem::path& path);

// Validates an already parsed document; `source_name` (usually the file name) prefixes messages.
[[nodiscard]] RobotConfig parse_robot_config(const nlohmann::json& doc,
                                             std::string_view source_name);

// Only the `geometry` object (keys exactly as in GEOMETRY.md section 3, metres and radians).
[[nodiscard]] kin::Geometry parse_geometry(const nlohmann::json& geometry,
                                           std::string_view source_name);

// The inverse of parse_geometry (full round-trip precision when dumped).
[[nodiscard]] nlohmann::json geometry_to_json(const kin::Geometry& geometry);

}  // namespace krhr::config
