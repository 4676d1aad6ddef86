#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>

#include "control/controller/trajectory/waypoint.hpp"
#include "server/store/program.hpp"

namespace krhr::server {

// {"p":[3],"quat_wxyz":[4],"gripper":m,"dwell":s,"speed":m/s|null,"blend":m|null}
[[nodiscard]] nlohmann::json waypoint_json(const store::Waypoint& w);

// The `program` message: {"type":"program","name","saved","waypoints":[...],"undo"}; `undo`
// says what the undo command would take back ("delete waypoint 3"), null when nothing.
[[nodiscard]] std::string encode_program(std::string_view name, bool saved,
                                         std::span<const store::Waypoint> waypoints,
                                         std::string_view undo = {});

// A stored waypoint as the planner takes it (quaternion normalised).
[[nodiscard]] trajectory::Waypoint to_path_waypoint(const store::Waypoint& w);

}  // namespace krhr::server
