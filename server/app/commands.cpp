#include "server/app/commands.hpp"

namespace krhr::app {

// Each subcommand is defined in its own <name>_command.cpp.
int run_station(std::span<const std::string_view> args);

std::span<const Command> commands() {
  static const Command kCommands[] = {
      {"serve", "run the station: control loop (simulated robot by default)", run_station},
  };
  return kCommands;
}

}  // namespace krhr::app
