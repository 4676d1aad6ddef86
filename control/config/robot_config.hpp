#pragma once

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string_view>

#include "control/kinematics/geometry.hpp"

namespace krhr::config {

// The robot configuration (config/robot.json). Each section has defaults except `geometry`,
// which must be complete; the sections are parsed by their own modules (drives, sim,
// controller).
struct RobotConfig {
  kin::Geometry geometry;
  nlohmann::json raw;  // the whole document as read, for the sections parsed elsewhere
};

// The top-level sections of a configuration file; any other is refused.
inline constexpr std::array<std::string_view, 4> kConfigSections = {"geometry", "drives", "sim",
                                                                    "controller"};
// Deepest nesting of arrays and objects a configuration may have (it needs 4).
inline constexpr int kMaxConfigDepth = 16;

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
