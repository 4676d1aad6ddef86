// krhr: the controller and operator station of the KRHR robot. main() only dispatches to the
// subcommands of commands.cpp; each lives in its own *_command.cpp.
#include <iostream>
#include <string_view>
#include <vector>

#include "server/app/commands.hpp"

namespace {
void print_overview(std::ostream& out) {
  out << "usage: krhr [command] [options]\n\ncommands:\n";
  for (const auto& c : krhr::app::commands()) {
    out << "  " << c.name << std::string(c.name.size() < 16 ? 16 - c.name.size() : 1, ' ')
        << c.summary << "\n";
  }
  out << "\nWithout a command krhr runs '" << krhr::app::commands().front().name
      << "'. 'krhr <command> --help' describes a command's options.\n";
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string_view> args(argv + 1, argv + argc);
  const auto all = krhr::app::commands();
  if (!args.empty() && (args.front() == "help" || args.front() == "--version")) {
    if (args.front() == "--version") {
      std::cout << "krhr " << KRHR_VERSION << "\n";
#ifdef KRHR_SANITIZER
      std::cout << "sanitizer build (" KRHR_SANITIZER
                   "): instrumented, slower, not for a real robot\n";
#endif
    } else {
      print_overview(std::cout);
    }
    return 0;
  }
  const krhr::app::Command* command = &all.front();
  std::size_t skip = 0;
  if (!args.empty() && !args.front().starts_with("-")) {
    command = nullptr;
    for (const auto& c : all) {
      if (c.name == args.front()) command = &c;
    }
    if (command == nullptr) {
      std::cerr << "krhr: unknown command '" << args.front() << "'\n\n";
      print_overview(std::cerr);
      return 2;
    }
    skip = 1;
  } else if (!args.empty() && args.front() == "--help") {
    print_overview(std::cout);
    std::cout << "\n";
  }
  try {
    return command->run(std::span<const std::string_view>(args).subspan(skip));
  } catch (const std::exception& e) {
    std::cerr << "krhr " << command->name << ": " << e.what() << "\n";
    return 1;
  }
}
