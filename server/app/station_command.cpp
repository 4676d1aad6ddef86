#include <iostream>

#include "server/app/commands.hpp"

namespace krhr::app {
// Interim: replaced by the station (control loop + server) in this session.
int run_station(std::span<const std::string_view>) {
  std::cerr << "krhr serve: not built yet\n";
  return 1;
}
}  // namespace krhr::app
