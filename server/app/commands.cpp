#include "server/app/commands.hpp"

namespace krhr::app {

// Each subcommand is defined in its own <name>_command.cpp.
int run_station(std::span<const std::string_view> args);
int run_kin(std::span<const std::string_view> args);
int run_workspace(std::span<const std::string_view> args);
int run_bus_plan(std::span<const std::string_view> args);
int run_sessions(std::span<const std::string_view> args);
int run_sim_drives(std::span<const std::string_view> args);
int run_drives(std::span<const std::string_view> args);

std::span<const Command> commands() {
  static const Command kCommands[] = {
      {"serve", "run the station: control loop (simulated robot by default)", run_station},
      {"kin", "kinematics as a JSON Lines filter (ik, fk, ik_velocity) on stdin/stdout", run_kin},
      {"workspace", "print the orientation-workspace table of the configured robot", run_workspace},
      {"bus-plan", "print the worst-case CAN bus load of the drive plan; refuse one above 90 %",
       run_bus_plan},
      {"sessions", "list, show or export (CSV) the recorded sessions", run_sessions},
      {"sim-drives", "serve the simulated drives on CAN buses (SocketCAN or cannelloni UDP)",
       run_sim_drives},
      {"drives", "scan or check real drives on the buses without enabling them", run_drives},
  };
  return kCommands;
}

}  // namespace krhr::app
