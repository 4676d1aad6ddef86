#pragma once

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "control/rt/station.hpp"
#include "server/api/api_backend.hpp"
#include "server/api/messages.hpp"
#include "server/api/operator_lease.hpp"
#include "server/api/router.hpp"
#include "server/api/token.hpp"
#include "server/net/connection_limits.hpp"
#include "server/net/origin_policy.hpp"
#include "server/net/session_host.hpp"
#include "server/teach/program_repository.hpp"
#include "server/teach/teach_session.hpp"

namespace boost::asio::ssl {
class context;
}

namespace krhr::server {

struct ParsedCommand;

class FoxgloveHub;
class Listener;
class WebSocketSession;

struct ServerConfig {
  std::string bind_address = "127.0.0.1";
  unsigned short port = 8080;  // 0: any free port (see StationServer::port())
  std::string token;  // operator token (token_problem() must accept it); empty: random per launch
  std::filesystem::path web_root;  // static files; missing folder: every file is 404
  double telemetry_hz = 100;       // 1..500
  int io_threads = 1;              // 1..2
  std::vector<std::string> allowed_hosts;
  std::vector<std::string> allowed_origins;
  // SO_SNDBUF of every connection (the kernel doubles it): small, so that a client that stops
  // reading holds few stale states; a heavy streamed response widens it while it is sent
  // (StreamedResponse::send_buffer_bytes).
  int send_buffer_bytes = 8 * 1024;
  // Set (make_tls_context()): HTTPS and WSS on the port; a plain connection is only
  // redirected to https.
  std::shared_ptr<boost::asio::ssl::context> tls;
  ConnectionCaps connection_caps;
  ThrottlePolicy auth_throttle;
  std::chrono::milliseconds command_timeout{1000};
  std::chrono::milliseconds result_poll{2};
  // Start of the recorded session (ns since the Unix epoch): the clock of the Foxglove stream,
  // the same as the session's MCAP export. Empty: the server's start.
  std::optional<std::int64_t> session_start_unix_ns;
  // Taught programs are saved and loaded here (null: save/load refused).
  ProgramRepository* programs = nullptr;
  // The configured parameter values (what a reset returns to); default: the controller's
  // initial values.
  std::optional<controller::ParamSet> param_defaults;
  // Lease changes and other operator actions, one line each. Default: standard error.
  std::function<void(std::string_view)> log;
  // The session store's health for /api/status, /metrics and the UI (none: no store).
  std::function<store::StoreHealth()> store_health;
};

// The operator station server: one port for HTTP (REST, static files, /metrics), the
// WebSocket /ws and the Foxglove WebSocket stream /foxglove, on its own io_context and threads. It
// reads the station's latest state and posts validated commands through StationChannels; it never
// calls into the control thread.
//
// Construct it before station.start() (it reads the controller's initial parameters), start()
// it after, stop() it before station.shutdown(). The constructor throws std::invalid_argument
// for an unacceptable token (token_problem()).
class StationServer final : private SessionHost, private ApiBackend {
 public:
  StationServer(rt::Station& station, ServerConfig config);
  ~StationServer() override;
  StationServer(const StationServer&) = delete;
  StationServer& operator=(const StationServer&) = delete;

  // Routes may be added before start() (sessions, programs, parameter sets).
  [[nodiscard]] Router& router_for_setup() noexcept { return router_; }
  // What REST handlers of other modules need of the server.
  [[nodiscard]] ApiBackend& backend() noexcept { return *this; }
  // Binds, listens, starts the timers and the io threads. Throws when binding fails.
  void start();
  // Closes the connections (going away), ends the io threads. Idempotent.
  void stop();

  [[nodiscard]] unsigned short port() const noexcept { return policy_.port; }
  [[nodiscard]] const std::string& token() const noexcept { return auth_->token(); }
  [[nodiscard]] bool serves_tls() const noexcept { return tls_ != nullptr; }
  // The page: http(s)://host:port/ ; url() adds ?token=... (the operator's first visit).
  [[nodiscard]] std::string base_url() const;
  [[nodiscard]] std::string url() const;
  [[nodiscard]] ServerCounters counters() const override;
  // The operator lease as REST routes check it (refuse_without_lease(), lease_gate.hpp).
  [[nodiscard]] const LeaseAuthority& lease_authority() const noexcept { return *this; }
  // CPU time consumed by the io threads so far (CLOCK_THREAD_CPUTIME_ID).
  [[nodiscard]] double io_cpu_seconds() const;

 private:
  struct Client {
    std::weak_ptr<WebSocketSession> session;
    bool has_token = false;
    std::string remote;
  };
  struct Pending {
    std::chrono::steady_clock::time_point deadline;
    CommandDone done;
  };

  // SessionHost
  const Router& router() const override { return router_; }
  const std::filesystem::path& web_root() const override { return web_root_; }
  const OriginPolicy& origin_policy() const override { return policy_; }
  bool lease_key_valid(std::string_view key, std::optional<LeaseHolder>& holder) const override;
  bool is_operator_token(std::string_view token) const override;
  OperatorAuth& auth() override { return *auth_; }
  bool tls() const override { return tls_ != nullptr; }
  void count_http_request() noexcept override { http_requests_.fetch_add(1); }
  int send_buffer_bytes() const override { return config_.send_buffer_bytes; }
  std::string on_ws_open(const std::shared_ptr<WebSocketSession>& s) override;
  void on_ws_message(const std::shared_ptr<WebSocketSession>& s, std::string_view text) override;
  void on_ws_close(WebSocketSession& s) override;
  FoxgloveHub& foxglove_hub() override { return *foxglove_; }

  // ApiBackend
  rt::StateSnapshot latest_state() const override;
  controller::ParamSet params() const override;
  std::string_view operator_token() const override { return auth_->token(); }
  controller::ParamSet param_defaults() const override { return param_defaults_; }
  nlohmann::json clients_json() const override;
  bool simulated() const override { return simulated_; }
  std::optional<store::StoreHealth> store_health() const override;
  void submit(controller::Command command, CommandDone done) override;
  void submit_params(controller::ParamUpdate update, rt::Actor actor, CommandDone done) override;

  // Assigns the command its id, records `done` and pushes it; false when the ring is full.
  bool enqueue_locked(controller::Command& command, const CommandDone& done);
  // Queues `command` (and, under the same lock, the payload that `attach` pushes and names in
  // the command); answers kQueueFull through `done` when a queue is full.
  void queue_command(controller::Command& command, const CommandDone& done,
                     const std::function<bool(controller::Command&)>& attach = {});
  void take_control(const std::shared_ptr<WebSocketSession>& s, std::uint64_t client_command_id);
  // sim_fault from the operator: the spec parsed against the drive plan, staged, applied.
  void sim_fault(const std::shared_ptr<WebSocketSession>& s, const ParsedCommand& pc);
  void stop_motion_of_lost_operator(std::string& line);
  void broadcast(const std::string& message);
  void broadcast_lease(std::string_view text);
  void send_error(const std::shared_ptr<WebSocketSession>& s, const ErrorReply& e);
  // Answers a command that timed out, found the queue full or was not accepted (true), or does
  // nothing when it succeeded (false).
  bool answer_failure(const std::shared_ptr<WebSocketSession>& s, std::uint64_t client_command_id,
                      const CommandOutcome& o);
  std::vector<std::shared_ptr<WebSocketSession>> sessions() const;
  void schedule_telemetry();
  void on_telemetry();
  void schedule_poll();
  void on_poll();
  void log(const std::string& line) const;

  rt::Station& station_;
  rt::StationChannels& channels_;
  ServerConfig config_;
  std::unique_ptr<OperatorAuth> auth_;
  // Before ioc_: the sessions that ioc_ destroys last still use them.
  std::shared_ptr<boost::asio::ssl::context> tls_;
  std::shared_ptr<ConnectionLimiter> limiter_;
  std::filesystem::path web_root_;
  OriginPolicy policy_;
  nlohmann::json robot_json_;
  const bool simulated_;
  const double grip_min_m_;
  const double grip_max_m_;
  Router router_;
  std::unique_ptr<TeachSession> teach_;
  std::unique_ptr<FoxgloveHub> foxglove_;

  boost::asio::io_context ioc_;
  boost::asio::strand<boost::asio::io_context::executor_type> hub_;
  boost::asio::steady_timer telemetry_timer_;
  boost::asio::steady_timer poll_timer_;
  std::chrono::steady_clock::time_point next_tick_;
  std::shared_ptr<Listener> listener_;
  std::vector<std::thread> threads_;
  bool started_ = false;
  bool stopped_ = false;

  mutable std::mutex mutex_;  // everything below; also serialises pushes into the command ring
  std::map<ClientId, Client> clients_;
  OperatorLease lease_;
  std::string lease_key_;  // random, new whenever the lease moves; empty while it is free
  controller::ParamSet params_;
  controller::ParamSet param_defaults_;
  std::uint64_t next_param_update_id_ = 1;
  std::uint64_t next_sim_fault_id_ = 1;
  std::unordered_map<std::uint64_t, Pending> pending_;
  std::uint64_t next_command_id_ = 1;
  std::vector<clockid_t> thread_clocks_;
  double finished_threads_cpu_s_ = 0;
  std::uint64_t closed_states_sent_ = 0;
  std::uint64_t closed_states_dropped_ = 0;

  std::atomic<std::uint64_t> commands_{0};
  std::atomic<std::uint64_t> command_errors_{0};
  std::atomic<std::uint64_t> command_timeouts_{0};
  std::atomic<std::uint64_t> http_requests_{0};
};

}  // namespace krhr::server
