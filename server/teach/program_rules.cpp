#include "server/teach/program_rules.hpp"

#include <cstdio>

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

namespace {
std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}
}  // namespace

std::optional<std::string> dwell_problem(const std::string& field, double dwell_s) {
  if (dwell_s >= 0 && dwell_s <= kMaxDwell_s) return std::nullopt;
  return field + " must be >= 0 s and <= " + number_text(kMaxDwell_s) + " s, not " +
         number_text(dwell_s);
}

std::optional<std::string> speed_problem(const std::string& field,
                                         std::optional<double> speed_m_s) {
  if (!speed_m_s || (*speed_m_s > 0 && *speed_m_s <= kMaxSpeed_m_s)) return std::nullopt;
  return field + " must be > 0 m/s and <= " + number_text(kMaxSpeed_m_s) +
         " m/s or null (the default), not " + number_text(*speed_m_s);
}

std::optional<std::string> blend_problem(const std::string& field, std::optional<double> blend_m) {
  if (!blend_m || (*blend_m >= 0 && *blend_m <= kMaxBlend_m)) return std::nullopt;
  return field + " must be >= 0 m and <= " + number_text(kMaxBlend_m) +
         " m or null (stop at it), not " + number_text(*blend_m);
}

bool dwells_and_blends(double dwell_s, double blend_m) {
  return dwell_s > 0 && blend_m > 0;
}

}  // namespace krhr::server::program_rules
