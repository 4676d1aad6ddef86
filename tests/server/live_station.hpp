#pragma once

#include <functional>
#include <memory>

#include "server/net/station_server.hpp"
#include "tests/station/station_fixture.hpp"

namespace krhr::test {

inline constexpr const char* kTestToken = "0123456789abcdef0123456789abcdef";  // 128 bits

// The simulated station in real time with its server on a free loopback port. `setup` may add
// routes before the server starts.
struct LiveStation {
  explicit LiveStation(server::ServerConfig config = {},
                       const std::function<void(server::StationServer&)>& setup = {})
      : station(default_sim_settings()) {
    config.port = 0;
    if (config.token.empty()) config.token = kTestToken;
    if (!config.log) config.log = [](std::string_view) {};
    server = std::make_unique<server::StationServer>(station, std::move(config));
    if (setup) setup(*server);
    (void)station.start();
    server->start();
  }
  ~LiveStation() {
    server->stop();
    station.shutdown();
  }
  [[nodiscard]] unsigned short port() const { return server->port(); }
  [[nodiscard]] std::string operator_path() const { return std::string("/ws?token=") + kTestToken; }

  rt::Station station;
  std::unique_ptr<server::StationServer> server;
};

}  // namespace krhr::test
