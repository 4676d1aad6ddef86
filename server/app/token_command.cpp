// `krhr token`: prints a fresh operator token (128 random bits as 32 hex digits), for
// KRHR_TOKEN or --token.
#include <iostream>

#include "server/api/token.hpp"
#include "server/app/commands.hpp"

namespace krhr::app {

int run_token(std::span<const std::string_view> args) {
  if (!args.empty() && (args.front() == "--help" || args.front() == "-h")) {
    std::cout << "usage: krhr token\n\nPrints a fresh operator token: 128 random bits from the "
                 "kernel as 32 hex digits.\nUse it as KRHR_TOKEN (sudo systemctl edit krhr) or "
                 "--token.\n";
    return 0;
  }
  if (!args.empty()) {
    std::cerr << "krhr token: takes no options, not '" << args.front() << "'\n";
    return 2;
  }
  std::cout << server::random_token() << "\n";
  return 0;
}

}  // namespace krhr::app
