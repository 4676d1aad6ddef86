#include "server/teach/program_rules.hpp"

namespace krhr::server::program_rules {

std::optional<std::string> name_problem(std::string_view field, std::string_view name) {
  if (name.empty() || name.size() > kMaxNameBytes) {
    return std::string(field) + " must have 1 to " + std::to_string(kMaxNameBytes) +
           " bytes, not " + std::to_string(name.size());
  }
  for (const unsigned char ch : name) {
    if (ch < 0x20 || ch == 0x7f) return std::string(field) + " must not contain control characters";
  }
  return std::nullopt;
}

std::optional<std::string> waypoint_count_problem(std::size_t count) {
  if (count <= kMaxWaypoints) return std::nullopt;
  return "a program has at most " + std::to_string(kMaxWaypoints) +
         " waypoints (the longest path the planner plays), not " + std::to_string(count);
}

bool dwells_and_blends(double dwell_s, double blend_m) {
  return dwell_s > 0 && blend_m > 0;
}

}  // namespace krhr::server::program_rules
