#include "server/teach/program_json.hpp"

namespace krhr::server {

using nlohmann::json;

json waypoint_json(const store::Waypoint& w) {
  return {{"p", w.p_m},
          {"quat_wxyz", w.quat_wxyz},
          {"gripper", w.gripper_opening_m},
          {"dwell", w.dwell_s},
          {"speed", w.speed_m_s ? json(*w.speed_m_s) : json(nullptr)},
          {"blend", w.blend_m ? json(*w.blend_m) : json(nullptr)}};
}

std::string encode_program(std::string_view name, bool saved,
                           std::span<const store::Waypoint> waypoints, std::string_view undo) {
  json list = json::array();
  for (const auto& w : waypoints)
    list.push_back(waypoint_json(w));
  return json{{"type", "program"},
              {"name", name},
              {"saved", saved},
              {"waypoints", list},
              {"undo", undo.empty() ? json(nullptr) : json(undo)}}
      .dump();
}

trajectory::Waypoint to_path_waypoint(const store::Waypoint& w) {
  trajectory::Waypoint out;
  out.p_m = kin::Vector3d(w.p_m[0], w.p_m[1], w.p_m[2]);
  out.q = Eigen::Quaterniond(w.quat_wxyz[0], w.quat_wxyz[1], w.quat_wxyz[2], w.quat_wxyz[3]);
  if (out.q.norm() > 0) out.q.normalize();
  out.gripper_m = w.gripper_opening_m;
  out.dwell_s = w.dwell_s;
  out.speed_m_s = w.speed_m_s.value_or(0.0);
  out.blend_m = w.blend_m.value_or(0.0);
  return out;
}

}  // namespace krhr::server
