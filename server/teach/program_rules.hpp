#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "control/controller/trajectory/planned_path.hpp"

namespace krhr::server::program_rules {

// What a taught program may hold, whichever way it arrives: a REST body
// (POST/PUT /api/programs), a WebSocket teach command, the editor loading a stored one. The
// waypoint count is the planner's capacity (a path of kMaxPathSegments segments), so a program
// that can be saved can be played; the rest bound what a person would teach.
inline constexpr std::size_t kMaxWaypoints = trajectory::kMaxPathSegments + 1;
inline constexpr std::size_t kMaxNameBytes = 64;
inline constexpr double kMaxDwell_s = 3600.0;
inline constexpr double kMaxSpeed_m_s = 1.0;  // a waypoint's own speed (> 0; none: the default)
inline constexpr double kMaxBlend_m = 0.5;    // a waypoint's blend radius (>= 0)

// Each returns what is wrong, naming the limit, or nothing when the value is allowed. `field`
// is how the caller's client names it ("name", "args.name").
[[nodiscard]] std::optional<std::string> name_problem(std::string_view field,
                                                      std::string_view name);
[[nodiscard]] std::optional<std::string> waypoint_count_problem(std::size_t count);
// A waypoint's dwell (0..kMaxDwell_s), own speed (null, or > 0 and <= kMaxSpeed_m_s) and blend
// radius (null, or 0..kMaxBlend_m); `field` is the full name ("waypoints[2].dwell").
[[nodiscard]] std::optional<std::string> dwell_problem(const std::string& field, double dwell_s);
[[nodiscard]] std::optional<std::string> speed_problem(const std::string& field,
                                                       std::optional<double> speed_m_s);
[[nodiscard]] std::optional<std::string> blend_problem(const std::string& field,
                                                       std::optional<double> blend_m);
// dwell and blend at once: a waypoint either stops for a while or is passed by.
[[nodiscard]] bool dwells_and_blends(double dwell_s, double blend_m);

}  // namespace krhr::server::program_rules
