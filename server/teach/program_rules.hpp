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
// dwell and blend at once: a waypoint either stops for a while or is passed by.
[[nodiscard]] bool dwells_and_blends(double dwell_s, double blend_m);

}  // namespace krhr::server::program_rules
