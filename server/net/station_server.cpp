#include "server/net/station_server.hpp"

#include <pthread.h>

#include <algorithm>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/ip/host_name.hpp>
#include <boost/asio/post.hpp>
#include <cmath>
#include <iostream>
#include <stdexcept>

#include "control/config/robot_config.hpp"
#include "control/controller/mode.hpp"
#include "server/api/command_parser.hpp"
#include "server/api/kinematics_routes.hpp"
#include "server/api/messages.hpp"
#include "server/api/rest_api.hpp"
#include "server/api/token.hpp"
#include "server/net/foxglove_hub.hpp"
#include "server/net/foxglove_session.hpp"
#include "server/net/listener.hpp"
#include "server/net/websocket_session.hpp"

namespace krhr::server {
namespace {

namespace net = boost::asio;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

double thread_cpu_s(clockid_t clock) {
  timespec ts{};
  if (clock_gettime(clock, &ts) != 0) return 0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string_view result_code(controller::CommandStatus s) {
  return s == controller::CommandStatus::kRefused ? "refused" : "invalid";
}

}  // namespace

StationServer::StationServer(rt::Station& station, ServerConfig config)
    : station_(station),
      channels_(station.channels()),
      config_(std::move(config)),
      auth_(std::make_unique<OperatorAuth>(
          config_.token.empty() ? random_token() : config_.token, config_.auth_throttle,
          [this](std::string_view line) { log(std::string(line)); })),
      tls_(config_.tls),
      limiter_(std::make_shared<ConnectionLimiter>(config_.connection_caps)),
      robot_json_(config::geometry_to_json(station.geometry())),
      simulated_(station.simulated()),
      grip_min_m_(station.geometry().grip_min),
      grip_max_m_(station.geometry().grip_max),
      hub_(net::make_strand(ioc_)),
      telemetry_timer_(hub_),
      poll_timer_(hub_),
      params_(station.controller().params()),
      param_defaults_(config_.param_defaults.value_or(station.controller().params())) {
  TeachDeps teach;
  teach.geometry = station.geometry();
  teach.controller = station.settings().controller;
  teach.state = [this] { return channels_.state.load(); };
  teach.params = [this] { return params(); };
  teach.push_path = [this](const trajectory::PlannedPath& path) {
    return channels_.paths.push(path);
  };
  teach.submit = [this](controller::Command c, CommandDone done) {
    c.actor = rt::Actor::kOperator;  // teach commands come from the lease holder only
    submit(c, std::move(done));
  };
  teach.broadcast = [this](const std::string& message) { broadcast(message); };
  teach.programs = config_.programs;
  teach_ = std::make_unique<TeachSession>(std::move(teach));
  foxglove_ = std::make_unique<FoxgloveHub>(config_.session_start_unix_ns.value_or(
      std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::system_clock::now().time_since_epoch())
          .count()));
  if (!(config_.telemetry_hz >= 1 && config_.telemetry_hz <= 500)) {
    throw std::invalid_argument("server: telemetry rate " + std::to_string(config_.telemetry_hz) +
                                " Hz outside 1..500");
  }
  config_.io_threads = std::clamp(config_.io_threads, 1, 2);
  std::error_code ec;
  if (!config_.web_root.empty()) {
    web_root_ = std::filesystem::canonical(config_.web_root, ec);
    if (ec || !std::filesystem::is_directory(web_root_)) web_root_.clear();
  }
  policy_.bind_address = config_.bind_address;
  policy_.port = config_.port;
  policy_.allowed_hosts = config_.allowed_hosts;
  policy_.allowed_origins = config_.allowed_origins;
  policy_.tls = tls_ != nullptr;
  if (is_wildcard_address(config_.bind_address)) {
    policy_.any_ip_literal = true;
    policy_.allowed_hosts.push_back("localhost");
    const std::string name = net::ip::host_name();
    policy_.allowed_hosts.push_back(name);
    policy_.allowed_hosts.push_back(name + ".local");
  }
  add_rest_routes(router_, *this);
  add_kinematics_routes(router_, station.geometry());
}

StationServer::~StationServer() {
  stop();
}

void StationServer::start() {
  if (started_) return;
  boost::system::error_code ec;
  const auto address = net::ip::make_address(config_.bind_address, ec);
  if (ec) {
    throw std::runtime_error("server: --bind '" + config_.bind_address +
                             "' is not an IP address (" + ec.message() + ")");
  }
  listener_ = std::make_shared<Listener>(ioc_, net::ip::tcp::endpoint(address, config_.port),
                                         static_cast<SessionHost&>(*this),
                                         config_.send_buffer_bytes, limiter_, tls_);
  policy_.port = listener_->port();
  listener_->run();
  net::post(hub_, [this] {
    next_tick_ = Clock::now();
    schedule_telemetry();
    schedule_poll();
  });
  started_ = true;
  for (int i = 0; i < config_.io_threads; ++i) {
    threads_.emplace_back([this] {
      clockid_t clock{};
      const bool have_clock = pthread_getcpuclockid(pthread_self(), &clock) == 0;
      if (have_clock) {
        std::lock_guard lock(mutex_);
        thread_clocks_.push_back(clock);
      }
      ioc_.run();
      if (have_clock) {
        std::lock_guard lock(mutex_);
        finished_threads_cpu_s_ += thread_cpu_s(CLOCK_THREAD_CPUTIME_ID);
        thread_clocks_.erase(std::remove(thread_clocks_.begin(), thread_clocks_.end(), clock),
                             thread_clocks_.end());
      }
    });
  }
}

void StationServer::stop() {
  if (!started_ || stopped_) return;
  stopped_ = true;
  listener_->stop();
  for (const auto& s : sessions())
    s->close(websocket::close_code::going_away, "server stopping");
  foxglove_->close_all();
  // Give the close frames a moment; a client that does not answer is cut off.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ioc_.stop();
  for (auto& t : threads_)
    t.join();
  threads_.clear();
  std::lock_guard lock(mutex_);
  pending_.clear();
  clients_.clear();
}

std::string StationServer::base_url() const {
  std::string host = config_.bind_address;
  if (is_wildcard_address(host)) host = net::ip::host_name();
  if (host.find(':') != std::string::npos) host = "[" + host + "]";
  return std::string(tls_ ? "https://" : "http://") + host + ":" + std::to_string(policy_.port) +
         "/";
}

std::string StationServer::url() const {
  return base_url() + "?token=" + auth_->token();
}

bool StationServer::is_operator_token(std::string_view token) const {
  return tokens_equal(auth_->token(), token);
}

bool StationServer::lease_key_valid(std::string_view key,
                                    std::optional<LeaseHolder>& holder) const {
  std::lock_guard lock(mutex_);
  holder.reset();
  const auto id = lease_.holder();
  if (!id) return false;
  if (!key.empty() && tokens_equal(lease_key_, key)) return true;
  const auto it = clients_.find(*id);
  holder = LeaseHolder{*id, it == clients_.end() ? std::string("?") : it->second.remote};
  return false;
}

std::vector<std::shared_ptr<WebSocketSession>> StationServer::sessions() const {
  std::vector<std::shared_ptr<WebSocketSession>> out;
  std::lock_guard lock(mutex_);
  out.reserve(clients_.size());
  for (const auto& [id, c] : clients_) {
    if (auto s = c.session.lock()) out.push_back(std::move(s));
  }
  return out;
}

void StationServer::log(const std::string& line) const {
  if (config_.log) {
    config_.log(line);
  } else {
    std::cerr << "krhr: " << line << "\n";
  }
}

std::string StationServer::on_ws_open(const std::shared_ptr<WebSocketSession>& s) {
  std::string_view role = "viewer";
  controller::ParamSet params;
  std::string lease_key;
  {
    std::lock_guard lock(mutex_);
    clients_[s->id()] = Client{s, s->has_token(), s->remote()};
    if (s->has_token() && lease_.acquire_if_free(s->id())) {
      role = "operator";
      lease_key_ = random_token();
      lease_key = lease_key_;
    }
    params = params_;
  }
  if (role == "operator")
    log("operator lease to client " + std::to_string(s->id()) + " (" + s->remote() + ")");
  // Posted: it follows the hello.
  s->send(std::make_shared<const std::string>(teach_->program_message()));
  json sim = nullptr;
  if (simulated_) {
    // The buses and nodes a fault to rehearse (sim_fault) may name, in plan order.
    json buses = json::array();
    for (const auto& b : station_.settings().drives.buses)
      buses.push_back({{"name", b.name}, {"nodes", b.nodes}});
    sim = {{"hand_max_force_N", station_.settings().physics.hand_max_force_N},
           {"hand_max_torque_Nm", station_.settings().physics.hand_max_torque_Nm},
           {"fault_buses", buses},
           {"fault_forms", sim::sim_fault_forms()}};
  }
  return encode_hello(role, robot_json_, params, param_defaults_, simulated_, sim, lease_key);
}

void StationServer::on_ws_close(WebSocketSession& s) {
  bool was_operator = false;
  {
    std::lock_guard lock(mutex_);
    clients_.erase(s.id());
    closed_states_sent_ += s.states_sent();
    closed_states_dropped_ += s.dropped();
    was_operator = lease_.release(s.id());
    if (was_operator) lease_key_.clear();
  }
  if (!was_operator) return;
  std::string line = "operator client " + std::to_string(s.id()) + " disconnected";
  stop_motion_of_lost_operator(line);
  log(line);
  broadcast_lease("the operator disconnected; the lease is free");
}

// Jog and playback belong to the operator who started them: when the lease is lost (the
// connection dropped, or another client took over), the motion stops smoothly and ends in hold.
void StationServer::stop_motion_of_lost_operator(std::string& line) {
  const controller::Mode mode = channels_.state.load().mode;
  if (mode != controller::Mode::kJog && mode != controller::Mode::kPlayback) return;
  controller::Command stop;
  stop.kind = controller::CommandKind::kStopMotion;
  submit(stop, [](const CommandOutcome&) {});
  line += " during " + std::string(controller::to_string(mode)) + ": motion stopped (then hold)";
}

void StationServer::broadcast(const std::string& message) {
  const auto shared = std::make_shared<const std::string>(message);
  for (const auto& s : sessions())
    s->send(shared);
}

void StationServer::send_error(const std::shared_ptr<WebSocketSession>& s, const ErrorReply& e) {
  command_errors_.fetch_add(1);
  s->send(std::make_shared<const std::string>(encode_error(e)));
}

void StationServer::on_ws_message(const std::shared_ptr<WebSocketSession>& s,
                                  std::string_view text) {
  commands_.fetch_add(1);
  const controller::ParamSet params = this->params();
  const ParseContext context{params, grip_min_m_, grip_max_m_, simulated_};
  ParseOutcome parsed = parse_command_text(text, context);
  if (!parsed.command) {
    if (parsed.malformed) s->note_abuse();
    return send_error(s, parsed.error);
  }
  const ParsedCommand& pc = *parsed.command;
  if (pc.target == ParsedCommand::Target::kTakeControl) return take_control(s, pc.id);
  bool is_operator = false;
  {
    std::lock_guard lock(mutex_);
    is_operator = lease_.held_by(s->id());
  }
  // STOP is open to every client: anyone watching who sees danger may stop the robot (a stop
  // cannot move it; only the operator can reset the fault). Everything else needs the lease.
  const bool stop_by_viewer = !is_operator && pc.target == ParsedCommand::Target::kController &&
                              pc.command.kind == controller::CommandKind::kEstop;
  if (!is_operator && !stop_by_viewer) {
    return send_error(
        s, {pc.id, "not_operator", "",
            s->has_token() ? "another client is the operator: take control to command the robot"
                           : "viewers can only stop the robot; to command it, open the station "
                             "with the operator token (the address krhr printed at start)"});
  }
  if (pc.target == ParsedCommand::Target::kTeach) {
    teach_->handle(pc, [this, s, id = pc.id](const TeachReply& r) {
      if (!r.ok) {
        ErrorReply e = r.error;
        e.id = id;
        return send_error(s, e);
      }
      s->send(std::make_shared<const std::string>(encode_ack(id, r.extra)));
    });
    return;
  }
  if (pc.target == ParsedCommand::Target::kSimFault) return sim_fault(s, pc);
  controller::Command command = pc.command;
  command.actor = is_operator ? rt::Actor::kOperator : rt::Actor::kViewer;
  if (stop_by_viewer) {
    log("STOP by viewer client " + std::to_string(s->id()) + " (" + s->remote() + ")");
  }
  json extra = json::object();
  if (pc.command.kind == controller::CommandKind::kSetParam) {
    extra = {{"name", controller::param_info(pc.command.param).name}, {"value", pc.command.value}};
  } else if (pc.command.kind == controller::CommandKind::kGripper) {
    extra = {{"opening", pc.command.value}};
  } else if (pc.command.kind == controller::CommandKind::kSetMode) {
    extra = {{"mode", controller::to_string(pc.command.mode)}};
  }
  submit(command, [this, s, id = pc.id, extra = std::move(extra)](const CommandOutcome& o) {
    if (answer_failure(s, id, o)) return;
    s->send(std::make_shared<const std::string>(encode_ack(id, extra)));
  });
}

bool StationServer::answer_failure(const std::shared_ptr<WebSocketSession>& s,
                                   std::uint64_t client_command_id, const CommandOutcome& o) {
  const auto id = client_command_id;
  if (o.kind == CommandOutcome::Kind::kTimeout) {
    send_error(s, {id, "timeout", "",
                   "the control loop did not answer within " +
                       std::to_string(config_.command_timeout.count()) + " ms"});
    return true;
  }
  if (o.kind == CommandOutcome::Kind::kQueueFull) {
    send_error(s, {id, "busy", "", "the command queue is full; try again"});
    return true;
  }
  if (o.result.status == controller::CommandStatus::kOk) return false;
  std::string field(o.result.field_view());
  if (!field.empty() && field != "name") field = "args." + field;
  send_error(s, {id, std::string(result_code(o.result.status)), field,
                 std::string(o.result.message_view())});
  return true;
}

void StationServer::take_control(const std::shared_ptr<WebSocketSession>& s,
                                 std::uint64_t client_command_id) {
  if (!s->has_token()) {
    return send_error(s, {client_command_id, "not_operator", "",
                          "taking control needs the operator token (the address krhr printed)"});
  }
  std::optional<ClientId> previous;
  std::string lease_key;
  {
    std::lock_guard lock(mutex_);
    const bool held_already = lease_.held_by(s->id());
    previous = lease_.take(s->id());
    if (!held_already) lease_key_ = random_token();
    lease_key = lease_key_;
  }
  s->send(std::make_shared<const std::string>(
      encode_ack(client_command_id, {{"role", "operator"}, {"lease", lease_key}})));
  std::string line =
      "operator lease taken by client " + std::to_string(s->id()) + " (" + s->remote() + ")";
  if (previous) {
    line += " from client " + std::to_string(*previous);
    stop_motion_of_lost_operator(line);
  }
  log(line);
  broadcast_lease(previous ? "control taken over by client " + std::to_string(s->id())
                           : "control taken by client " + std::to_string(s->id()));
}

void StationServer::broadcast_lease(std::string_view text) {
  const double t = channels_.state.load().t_s;
  std::optional<ClientId> holder;
  std::string key;
  {
    std::lock_guard lock(mutex_);
    holder = lease_.holder();
    key = lease_key_;
  }
  for (const auto& s : sessions()) {
    const bool mine = holder == s->id();
    s->send(std::make_shared<const std::string>(encode_lease_event(
        t, mine ? "operator" : "viewer", holder.value_or(0), text, mine ? key : "")));
  }
}

bool StationServer::enqueue_locked(controller::Command& command, const CommandDone& done) {
  const std::uint64_t id = next_command_id_++;
  command.id = id;
  pending_.emplace(id, Pending{Clock::now() + config_.command_timeout, done});
  if (channels_.commands.push(command)) return true;
  pending_.erase(id);
  return false;
}

void StationServer::queue_command(controller::Command& command, const CommandDone& done,
                                  const std::function<bool(controller::Command&)>& attach) {
  {
    // A payload and its command are pushed under one lock, so that payloads reach the control
    // thread in the order of their commands.
    std::lock_guard lock(mutex_);
    if ((!attach || attach(command)) && enqueue_locked(command, done)) return;
  }
  CommandOutcome o;
  o.kind = CommandOutcome::Kind::kQueueFull;
  done(o);
}

void StationServer::submit(controller::Command command, CommandDone done) {
  queue_command(command, done);
}

void StationServer::sim_fault(const std::shared_ptr<WebSocketSession>& s, const ParsedCommand& pc) {
  sim::SimFault fault;
  try {
    fault = sim::parse_sim_fault(pc.sim_fault_spec, station_.settings().drives);
  } catch (const std::invalid_argument& e) {
    return send_error(s, {pc.id, "invalid", "args.spec", e.what()});
  }
  const std::string what = sim::describe(fault);
  controller::Command command;
  command.kind = controller::CommandKind::kSimFault;
  command.actor = rt::Actor::kOperator;  // the lease holder: only the operator gets here
  CommandDone done = [this, s, id = pc.id, what](const CommandOutcome& o) {
    if (answer_failure(s, id, o)) return;
    s->send(std::make_shared<const std::string>(
        encode_ack(id, {{"simulation", true}, {"fault", what}})));
  };
  log("simulation: client " + std::to_string(s->id()) + " (" + s->remote() + ") injects " + what);
  queue_command(command, done, [&](controller::Command& c) {
    fault.id = next_sim_fault_id_++;
    c.sim_fault_id = fault.id;
    return channels_.sim_faults.push(fault);
  });
}

void StationServer::submit_params(controller::ParamUpdate update, rt::Actor actor,
                                  CommandDone done) {
  controller::Command command;
  command.kind = controller::CommandKind::kSetParams;
  command.actor = actor;
  queue_command(command, done, [&](controller::Command& c) {
    update.id = next_param_update_id_++;
    c.param_update_id = update.id;
    return channels_.param_updates.push(update);
  });
}

std::optional<store::StoreHealth> StationServer::store_health() const {
  if (!config_.store_health) return std::nullopt;
  return config_.store_health();
}

rt::StateSnapshot StationServer::latest_state() const {
  return channels_.state.load();
}

controller::ParamSet StationServer::params() const {
  std::lock_guard lock(mutex_);
  return params_;
}

nlohmann::json StationServer::clients_json() const {
  json list = json::array();
  std::lock_guard lock(mutex_);
  for (const auto& [id, c] : clients_) {
    const auto s = c.session.lock();
    list.push_back({{"id", id},
                    {"role", lease_.held_by(id) ? "operator" : "viewer"},
                    {"remote", c.remote},
                    {"dropped", s ? s->dropped() : 0}});
  }
  return {{"count", clients_.size()},
          {"operator", lease_.holder() ? json(*lease_.holder()) : json(nullptr)},
          {"list", list}};
}

ServerCounters StationServer::counters() const {
  ServerCounters c;
  {
    std::lock_guard lock(mutex_);
    c.clients = clients_.size();
    c.operators = lease_.holder() ? 1 : 0;
    c.states_sent = closed_states_sent_;
    c.states_dropped = closed_states_dropped_;
    for (const auto& [id, client] : clients_) {
      if (const auto s = client.session.lock()) {
        c.states_sent += s->states_sent();
        c.states_dropped += s->dropped();
      }
    }
  }
  c.commands = commands_.load();
  c.command_errors = command_errors_.load();
  c.command_timeouts = command_timeouts_.load();
  c.http_requests = http_requests_.load();
  c.io_cpu_s = io_cpu_seconds();
  c.foxglove_clients = foxglove_->clients();
  c.foxglove_messages_sent = foxglove_->messages_sent();
  c.foxglove_frames_dropped = foxglove_->frames_dropped();
  const ConnectionCounters conn = limiter_->counters();
  c.connections_open = conn.open;
  c.connections_refused_total_cap = conn.refused_total;
  c.connections_refused_address_cap = conn.refused_per_address;
  c.connections_refused_no_descriptor = conn.refused_no_descriptor;
  c.accept_errors = conn.accept_errors;
  const AuthCounters auth = auth_->counters();
  c.auth_failures = auth.failures;
  c.auth_throttled = auth.throttled;
  return c;
}

double StationServer::io_cpu_seconds() const {
  std::lock_guard lock(mutex_);
  double total = finished_threads_cpu_s_;
  for (const clockid_t clock : thread_clocks_)
    total += thread_cpu_s(clock);
  return total;
}

void StationServer::schedule_telemetry() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / config_.telemetry_hz));
  next_tick_ += period;
  // A tick that a busy machine's scheduler delayed is made up (the next follow at once, each
  // with the then latest state), so the rate holds; after a longer stall (more than 50 ms, or
  // two periods) the ticks resume from now instead of bursting to catch up.
  const auto catch_up = std::max<Clock::duration>(2 * period, std::chrono::milliseconds(50));
  if (const auto now = Clock::now(); next_tick_ + catch_up < now) next_tick_ = now + period;
  telemetry_timer_.expires_at(next_tick_);
  telemetry_timer_.async_wait([this](boost::system::error_code ec) {
    if (ec) return;
    on_telemetry();
    schedule_telemetry();
  });
}

void StationServer::on_telemetry() {
  const rt::StateSnapshot state = channels_.state.load();
  foxglove_->publish_state(state);
  const auto clients = sessions();
  if (clients.empty()) return;
  // Encoded once per tick, shared by every client (each adds only its `dropped` suffix).
  const auto body = std::make_shared<const std::string>(encode_state_open(state));
  for (const auto& s : clients)
    s->send_state(body);
}

void StationServer::schedule_poll() {
  poll_timer_.expires_after(config_.result_poll);
  poll_timer_.async_wait([this](boost::system::error_code ec) {
    if (ec) return;
    on_poll();
    schedule_poll();
  });
}

void StationServer::on_poll() {
  // Events first: a parameter's change event precedes its command result, so the mirror of
  // the parameters is current when the ack goes out.
  rt::Event e;
  std::vector<std::shared_ptr<WebSocketSession>> clients;
  for (int n = 0; n < 256 && channels_.events_for_server.pop(e); ++n) {
    if (e.kind == rt::EventKind::kParamChange) {
      if (const auto id = controller::param_from_name(e.name_view())) {
        std::lock_guard lock(mutex_);
        params_[*id] = e.new_value;
      }
    }
    foxglove_->publish_event(e);
    if (clients.empty()) clients = sessions();
    const auto message = std::make_shared<const std::string>(encode_event(e));
    for (const auto& s : clients)
      s->send(message);
  }
  std::vector<std::pair<CommandDone, CommandOutcome>> finished;
  controller::CommandResult r;
  {
    std::lock_guard lock(mutex_);
    while (channels_.results.pop(r)) {
      const auto it = pending_.find(r.id);
      if (it == pending_.end()) continue;  // answered late, after its timeout
      CommandOutcome o;
      o.result = r;
      finished.emplace_back(std::move(it->second.done), o);
      pending_.erase(it);
    }
    const auto now = Clock::now();
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (it->second.deadline <= now) {
        CommandOutcome o;
        o.kind = CommandOutcome::Kind::kTimeout;
        finished.emplace_back(std::move(it->second.done), o);
        it = pending_.erase(it);
        command_timeouts_.fetch_add(1);
      } else {
        ++it;
      }
    }
  }
  for (auto& [done, outcome] : finished)
    done(outcome);
}

}  // namespace krhr::server
