#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

#include "control/controller/command.hpp"
#include "control/controller/params.hpp"
#include "control/rt/state_snapshot.hpp"
#include "server/api/lease_gate.hpp"
#include "server/store/store_health.hpp"

namespace krhr::server {

// How a command sent to the control thread ended.
struct CommandOutcome {
  enum class Kind : std::uint8_t {
    kDone,       // `result` is the controller's answer
    kTimeout,    // no answer within the command timeout
    kQueueFull,  // the command ring was full: not sent
  };
  Kind kind = Kind::kDone;
  controller::CommandResult result;
};
using CommandDone = std::function<void(const CommandOutcome&)>;

// Figures of the server itself (/metrics, /api/status).
struct ServerCounters {
  std::uint64_t clients = 0;         // WebSocket clients connected
  std::uint64_t operators = 0;       // 0 or 1: the lease is held
  std::uint64_t states_sent = 0;     // state messages written, all clients
  std::uint64_t states_dropped = 0;  // state messages replaced before they could be written
  std::uint64_t commands = 0;        // commands received (WebSocket and REST)
  std::uint64_t command_errors = 0;  // commands answered with an error
  std::uint64_t command_timeouts = 0;
  std::uint64_t http_requests = 0;
  double io_cpu_s = 0;                        // CPU time of the io threads since start
  std::uint64_t foxglove_clients = 0;         // connected to /foxglove
  std::uint64_t foxglove_messages_sent = 0;   // Message Data written, all Foxglove clients
  std::uint64_t foxglove_frames_dropped = 0;  // telemetry ticks replaced before written
  // Connections (ConnectionLimiter) and tokens (OperatorAuth).
  std::uint64_t connections_open = 0;
  std::uint64_t connections_refused_total_cap = 0;
  std::uint64_t connections_refused_address_cap = 0;
  std::uint64_t connections_refused_no_descriptor = 0;
  std::uint64_t accept_errors = 0;
  std::uint64_t auth_failures = 0;   // wrong operator tokens
  std::uint64_t auth_throttled = 0;  // tokens not checked: their address had to wait
};

// What the REST handlers need from the server (the seam that keeps them testable); the
// LeaseAuthority part gates the writes (lease_gate.hpp).
class ApiBackend : public LeaseAuthority {
 public:
  [[nodiscard]] virtual rt::StateSnapshot latest_state() const = 0;
  [[nodiscard]] virtual controller::ParamSet params() const = 0;
  // The values the station was configured with (what a reset returns to).
  [[nodiscard]] virtual controller::ParamSet param_defaults() const = 0;
  [[nodiscard]] virtual ServerCounters counters() const = 0;
  [[nodiscard]] virtual nlohmann::json clients_json() const = 0;
  [[nodiscard]] virtual bool simulated() const = 0;
  // The session store's health, when the station records a session.
  [[nodiscard]] virtual std::optional<store::StoreHealth> store_health() const = 0;
  // The operator token (compare with check_bearer() of token.hpp).
  [[nodiscard]] virtual std::string_view operator_token() const = 0;
  // Sends a command to the control thread; `done` runs once, on an io thread.
  virtual void submit(controller::Command command, CommandDone done) = 0;
  // Several parameters at once: the control thread checks the whole resulting set and applies
  // every value of `update` or none (CommandKind::kSetParams). `done` as for submit().
  virtual void submit_params(controller::ParamUpdate update, rt::Actor actor, CommandDone done) = 0;
};

}  // namespace krhr::server
