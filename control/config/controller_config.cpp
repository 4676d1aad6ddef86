#include "control/config/controller_config.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

namespace krhr::config {
namespace {

using nlohmann::json;

[[noreturn]] void fail(std::string_view source, const std::string& key, const json& value,
                       std::string_view allowed) {
  std::ostringstream out;
  out << source << ": controller." << key << " = " << value.dump() << " is invalid: " << allowed;
  throw std::runtime_error(out.str());
}

double number(std::string_view source, const std::string& key, const json& v, double min,
              double max) {
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < min ||
      v.get<double>() > max) {
    std::ostringstream allowed;
    allowed << "a number in [" << min << ", " << max << "]";
    fail(source, key, v, allowed.str());
  }
  return v.get<double>();
}

kin::Vector3d vector3(std::string_view source, const std::string& key, const json& v, double min,
                      double max) {
  if (!v.is_array() || v.size() != 3) fail(source, key, v, "an array of 3 numbers");
  kin::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    out[i] = number(source, key + "[" + std::to_string(i) + "]", v[static_cast<std::size_t>(i)],
                    min, max);
  }
  return out;
}

}  // namespace

controller::ControllerConfig controller_config_from_document(const json& document,
                                                             std::string_view source) {
  controller::ControllerConfig c;
  if (!document.is_object() || !document.contains("controller")) return c;
  const json& section = document.at("controller");
  if (!section.is_object()) fail(source, "", section, "an object");
  for (const auto& [key, v] : section.items()) {
    if (key == "params") {
      if (!v.is_object()) fail(source, key, v, "an object of parameter name -> value");
      for (const auto& [name, value] : v.items()) {
        const auto id = controller::param_from_name(name);
        if (!id) fail(source, "params." + name, value, "not a parameter name (see /api/params)");
        const auto& info = controller::param_info(*id);
        const double d = number(source, "params." + name, value, info.min, info.max);
        const auto check = controller::check_param(c.params, *id, d);
        if (check != controller::ParamCheck::kOk) {
          fail(source, "params." + name, value, controller::to_string(check));
        }
        c.params[*id] = d;
      }
    } else if (key == "payload_mass_kg") {
      c.payload.mass_kg = number(source, key, v, 0.0, 20.0);
    } else if (key == "payload_com_m") {
      c.payload.com_platform_m = vector3(source, key, v, -0.5, 0.5);
    } else if (key == "workspace_min_m") {
      c.workspace.min_m = vector3(source, key, v, -2.0, 2.0);
    } else if (key == "workspace_max_m") {
      c.workspace.max_m = vector3(source, key, v, -2.0, 2.0);
    } else if (key == "workspace_stiffness_N_m") {
      c.workspace.stiffness_N_m = number(source, key, v, 0.0, 1e5);
    } else if (key == "joint_velocity_limit_rad_s") {
      c.joint_velocity_limit_rad_s = number(source, key, v, 0.1, 100.0);
    } else if (key == "singularity_wall_torque_Nm") {
      c.singularity_wall_torque_Nm = number(source, key, v, 0.0, 1.03);
    } else if (key == "stop_damping_Nms") {
      c.stop_damping_Nms = number(source, key, v, 0.0, 5.0);
    } else if (key == "enable_timeout_s") {
      c.enable_timeout_s = number(source, key, v, 0.05, 30.0);
    } else if (key == "overrun_budget_per_s") {
      const double budget = number(source, key, v, 0.0, 100000.0);
      if (budget != static_cast<int>(budget)) fail(source, key, v, "a whole number of periods");
      c.overrun_budget_per_s = static_cast<int>(budget);
    } else {
      fail(source, key, v,
           "unknown key (allowed: params, payload_mass_kg, payload_com_m, workspace_min_m, "
           "workspace_max_m, workspace_stiffness_N_m, joint_velocity_limit_rad_s, "
           "singularity_wall_torque_Nm, stop_damping_Nms, enable_timeout_s, "
           "overrun_budget_per_s)");
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!(c.workspace.min_m[a] < c.workspace.max_m[a])) {
      fail(source, "workspace_min_m", section.value("workspace_min_m", json()),
           "every component must be below workspace_max_m");
    }
  }
  return c;
}

}  // namespace krhr::config
