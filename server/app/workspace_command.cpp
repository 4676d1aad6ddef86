// `krhr workspace`: the orientation-workspace table of GEOMETRY.md section 7.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "control/config/robot_config.hpp"
#include "control/kinematics/workspace.hpp"
#include "server/app/commands.hpp"

namespace krhr::app {
namespace {

using json = nlohmann::ordered_json;  // replies keep "ok" first

constexpr const char* kWorkspaceUsage =
    "usage: krhr workspace --config FILE [--json]\n"
    "\n"
    "Evaluates the orientation workspace (GEOMETRY.md section 7): on a 9 x 9 x 9 grid\n"
    "(2 cm) of x, y in [-0.08, 0.08] m, z in [0.17, 0.33] m with gripper opening 0.04 m, the\n"
    "fraction of valid poses for the identity, +/-90 deg about x, y, z and all seven together.\n"
    "\n"
    "options:\n"
    "  --config FILE   robot configuration (e.g. config/robot.json)\n"
    "  --json          print the table as JSON instead of text\n"
    "  --help          this text\n";

std::string percent(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%5.1f %%", 100.0 * fraction);
  return buf;
}

bool home_all_valid(const kin::WorkspaceTable& t) {
  for (const auto& o : t.orientations) {
    if (!o.valid_at_home) return false;
  }
  return true;
}

void print_text(const kin::Geometry& g, const kin::WorkspaceGrid& grid,
                const kin::WorkspaceTable& t) {
  const double step = (grid.max.x() - grid.min.x()) / (grid.points_per_axis - 1);
  std::printf(
      "orientation workspace: %d x %d x %d grid (step %.3f m), x, y in [%.3f, %.3f] m, "
      "z in [%.3f, %.3f] m, gripper opening %.3f m\n\n",
      grid.points_per_axis, grid.points_per_axis, grid.points_per_axis, step, grid.min.x(),
      grid.max.x(), grid.min.z(), grid.max.z(), grid.opening_m);
  std::printf("%-12s %14s %9s   %s\n", "orientation", "valid points", "fraction", "at home");
  for (const auto& o : t.orientations) {
    std::printf("%-12s %6d / %-6d %9s   %s\n", o.name.c_str(), o.valid_points, t.points,
                percent(o.fraction).c_str(), o.valid_at_home ? "valid" : "not valid");
  }
  std::printf("%-12s %6d / %-6d %9s\n\n", "all seven", t.all_valid_points, t.points,
              percent(t.all_fraction).c_str());
  std::printf("at home (%.3f, %.3f, %.3f): +/-90 about x,y,z valid: %s\n", g.home_p.x(),
              g.home_p.y(), g.home_p.z(), home_all_valid(t) ? "yes" : "no");
}

void print_json(const kin::Geometry& g, const kin::WorkspaceGrid& grid,
                const kin::WorkspaceTable& t) {
  json orientations = json::array();
  json home = json::object();
  for (const auto& o : t.orientations) {
    orientations.push_back({{"name", o.name},
                            {"valid_points", o.valid_points},
                            {"fraction", o.fraction},
                            {"percent", 100.0 * o.fraction},
                            {"valid_at_home", o.valid_at_home}});
    home[o.name] = o.valid_at_home;
  }
  const json out = {{"grid",
                     {{"points_per_axis", grid.points_per_axis},
                      {"min", {grid.min.x(), grid.min.y(), grid.min.z()}},
                      {"max", {grid.max.x(), grid.max.y(), grid.max.z()}},
                      {"gripper_opening", grid.opening_m}}},
                    {"points", t.points},
                    {"orientations", orientations},
                    {"all",
                     {{"valid_points", t.all_valid_points},
                      {"fraction", t.all_fraction},
                      {"percent", 100.0 * t.all_fraction}}},
                    {"home_p", {g.home_p.x(), g.home_p.y(), g.home_p.z()}},
                    {"home_valid", home},
                    {"home_all_valid", home_all_valid(t)}};
  std::cout << out.dump(2) << "\n";
}

}  // namespace

int run_workspace(std::span<const std::string_view> args) {
  std::optional<std::string> config_path;
  bool as_json = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    if (a == "--help" || a == "-h") {
      std::cout << kWorkspaceUsage;
      return 0;
    }
    if (a == "--config" && i + 1 < args.size()) {
      config_path = std::string(args[++i]);
    } else if (a.starts_with("--config=")) {
      config_path = std::string(a.substr(9));
    } else if (a == "--json") {
      as_json = true;
    } else {
      std::cerr << "krhr workspace: unexpected argument '" << a << "'\n\n" << kWorkspaceUsage;
      return 2;
    }
  }
  if (!config_path) {
    std::cerr << "krhr workspace: --config FILE is required\n\n" << kWorkspaceUsage;
    return 2;
  }
  config::RobotConfig config;
  try {
    config = config::load_robot_config(*config_path);
  } catch (const std::exception& e) {
    std::cerr << "krhr workspace: " << e.what() << "\n";
    return 1;
  }
  const kin::WorkspaceGrid grid;
  const kin::WorkspaceTable table = kin::orientation_workspace(config.geometry, grid);
  if (as_json) {
    print_json(config.geometry, grid, table);
  } else {
    print_text(config.geometry, grid, table);
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace krhr::app
