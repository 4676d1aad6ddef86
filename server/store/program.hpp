#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace krhr::store {

// A taught pose of a program (`waypoints` table), in the base frame.
struct Waypoint {
  std::array<double, 3> p_m{};
  std::array<double, 4> quat_wxyz{1, 0, 0, 0};
  double gripper_opening_m = 0;
  double dwell_s = 0;               // wait at the waypoint
  std::optional<double> speed_m_s;  // empty = the program's default speed
  std::optional<double> blend_m;    // pass by within this radius; empty = stop at it

  bool operator==(const Waypoint&) const = default;
};

struct Program {
  std::int64_t id = 0;
  std::string name;
  std::string created_at;  // ISO-8601 UTC
  std::string updated_at;
  std::vector<Waypoint> waypoints;
};

struct ProgramSummary {
  std::int64_t id = 0;
  std::string name;
  std::string created_at;
  std::string updated_at;
  std::int64_t waypoint_count = 0;
};

}  // namespace krhr::store
