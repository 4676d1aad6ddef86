#pragma once

#include <span>
#include <string_view>

namespace krhr::app {

// A subcommand of the krhr binary: `krhr <name> [options]`. `args` excludes the program name
// and the subcommand itself. Returns the process exit code (0 ok, 1 failure, 2 usage error).
struct Command {
  std::string_view name;
  std::string_view summary;
  int (*run)(std::span<const std::string_view> args);
};

// Every subcommand, in the order `krhr --help` lists them. The first is the default.
std::span<const Command> commands();

}  // namespace krhr::app
