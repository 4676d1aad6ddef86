#include "server/api/metrics.hpp"

#include <cstdio>
#include <string_view>

#include "control/controller/mode.hpp"
#include "server/api/process_heap.hpp"

namespace krhr::server {
namespace {

class Writer {
 public:
  void metric(std::string_view name, std::string_view type, std::string_view help, double value,
              std::string_view labels = "") {
    header(name, type, help);
    sample(name, labels, value);
  }
  void header(std::string_view name, std::string_view type, std::string_view help) {
    out_ += "# HELP ";
    out_ += name;
    out_ += ' ';
    out_ += help;
    out_ += "\n# TYPE ";
    out_ += name;
    out_ += ' ';
    out_ += type;
    out_ += '\n';
  }
  void sample(std::string_view name, std::string_view labels, double value) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " %.9g\n", value);
    out_ += name;
    if (!labels.empty()) {
      out_ += '{';
      out_ += labels;
      out_ += '}';
    }
    out_ += buf;
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

}  // namespace

std::string prometheus_text(const rt::StateSnapshot& s, const ServerCounters& c,
                            const std::optional<store::StoreHealth>& store) {
  Writer w;
  const rt::TimingSnapshot& t = s.timing;
  w.metric("krhr_loop_rate_hz", "gauge", "Measured control loop rate.", t.rate_hz);
  w.metric("krhr_loop_latency_p99_us", "gauge", "Wake-up latency of the control thread, p99.",
           t.latency_p99_us);
  w.metric("krhr_loop_latency_max_us", "gauge", "Wake-up latency of the control thread, max.",
           t.latency_max_us);
  w.metric("krhr_loop_compute_mean_us", "gauge", "Compute time per control cycle, mean.",
           t.compute_mean_us);
  w.metric("krhr_loop_compute_max_us", "gauge", "Compute time per control cycle, max.",
           t.compute_max_us);
  w.metric("krhr_loop_overruns_total", "counter", "Control periods missed.",
           static_cast<double>(t.overruns));
  w.metric("krhr_loop_cycles_total", "counter", "Control cycles executed.",
           static_cast<double>(t.cycles));
  w.header("krhr_bus_load_ratio", "gauge", "CAN bus load as a fraction of capacity.");
  for (std::size_t b = 0; b < s.bus_count && b < s.bus_load.size(); ++b) {
    w.sample("krhr_bus_load_ratio", "bus=\"" + std::to_string(b) + "\"", s.bus_load[b]);
  }
  const auto each_bus = [&](const char* name, const char* type, const char* help, auto value) {
    w.header(name, type, help);
    for (std::size_t b = 0; b < s.bus_timing_count && b < s.bus_timing.size(); ++b) {
      const double v = value(s.bus_timing[b]);
      if (v >= 0) w.sample(name, "bus=\"" + std::to_string(b) + "\"", v);
    }
  };
  each_bus("krhr_bus_worst_cycle_us", "gauge", "Worst cycle of the bus plan, microseconds.",
           [](const rt::BusTimingSnapshot& t) { return t.worst_cycle_us; });
  each_bus("krhr_bus_feedback_deadline_us", "gauge",
           "Feedback deadline from the bus plan, microseconds after the cycle start.",
           [](const rt::BusTimingSnapshot& t) { return t.feedback_deadline_us; });
  each_bus("krhr_bus_feedback_arrival_us", "gauge",
           "Latest arrival of the last feedback PDO in the last 100 cycles, microseconds.",
           [](const rt::BusTimingSnapshot& t) { return t.last_feedback_us; });
  each_bus("krhr_bus_late_frames_total", "counter", "Feedback PDOs after the deadline.",
           [](const rt::BusTimingSnapshot& t) { return static_cast<double>(t.late_frames); });
  w.header("krhr_mode", "gauge", "1 for the current controller mode.");
  for (const controller::Mode m : controller::kAllModes) {
    w.sample("krhr_mode", "mode=\"" + std::string(controller::to_string(m)) + "\"",
             m == s.mode ? 1.0 : 0.0);
  }
  w.metric("krhr_fault_code", "gauge", "Latched fault code (0: none).", s.fault_code);
  w.metric("krhr_samples_dropped_total", "counter", "Samples lost on the way to the logger.",
           static_cast<double>(s.samples_dropped));
  w.metric("krhr_events_dropped_total", "counter", "Events lost between threads.",
           static_cast<double>(s.events_dropped));
  w.metric("krhr_telemetry_clients", "gauge", "WebSocket clients connected.",
           static_cast<double>(c.clients));
  w.metric("krhr_telemetry_operators", "gauge", "1 while a client holds the operator lease.",
           static_cast<double>(c.operators));
  w.metric("krhr_telemetry_states_sent_total", "counter", "State messages written to clients.",
           static_cast<double>(c.states_sent));
  w.metric("krhr_telemetry_dropped_total", "counter",
           "State messages skipped because a client was not reading fast enough.",
           static_cast<double>(c.states_dropped));
  w.metric("krhr_foxglove_clients", "gauge", "Foxglove WebSocket clients connected (/foxglove).",
           static_cast<double>(c.foxglove_clients));
  w.metric("krhr_foxglove_messages_sent_total", "counter",
           "Message Data written to Foxglove clients.",
           static_cast<double>(c.foxglove_messages_sent));
  w.metric("krhr_foxglove_dropped_total", "counter",
           "Telemetry ticks skipped because a Foxglove client was not reading fast enough.",
           static_cast<double>(c.foxglove_frames_dropped));
  w.metric("krhr_commands_total", "counter", "Commands received (WebSocket and REST).",
           static_cast<double>(c.commands));
  w.metric("krhr_command_errors_total", "counter", "Commands answered with an error.",
           static_cast<double>(c.command_errors));
  w.metric("krhr_command_timeouts_total", "counter", "Commands the control thread did not answer.",
           static_cast<double>(c.command_timeouts));
  w.metric("krhr_http_requests_total", "counter", "HTTP requests served.",
           static_cast<double>(c.http_requests));
  w.metric("krhr_server_cpu_seconds_total", "counter", "CPU time of the server's io threads.",
           c.io_cpu_s);
  w.metric("krhr_process_heap_bytes", "gauge",
           "Heap the process holds in live allocations (malloc's arenas in use).",
           static_cast<double>(process_heap_bytes()));
  if (store) {
    const store::WriterStats& ws = store->writer;
    w.metric("krhr_store_rows_written_total", "counter",
             "Rows the session writer committed (samples, events, parameter changes).",
             static_cast<double>(ws.rows_written()));
    w.metric("krhr_store_rows_lost_total", "counter",
             "Samples and events never stored (full ring, full disk, failed commits).",
             static_cast<double>(ws.rows_lost()));
    w.metric("krhr_store_failed_batches_total", "counter", "Session writer commits that failed.",
             static_cast<double>(ws.failed_batches));
    w.metric("krhr_store_logging", "gauge", "1 while samples are logged, 0 while logging stopped.",
             ws.logging ? 1.0 : 0.0);
    w.metric("krhr_store_room_bytes", "gauge",
             "Free space the session store can still grow into (free pages and disk).",
             static_cast<double>(ws.room_bytes));
    w.metric("krhr_store_min_free_bytes", "gauge", "The free-space watermark.",
             static_cast<double>(store->min_free_bytes));
    w.metric("krhr_store_retention_deleted_total", "counter",
             "Sessions deleted by retention and the watermark while running.",
             static_cast<double>(store->maintenance.sessions_deleted));
  }
  w.metric("krhr_connections_open", "gauge", "TCP connections held (HTTP and WebSocket).",
           static_cast<double>(c.connections_open));
  w.header("krhr_connections_refused_total", "counter",
           "Connections answered 503 and closed at once, by reason.");
  w.sample("krhr_connections_refused_total", "reason=\"total_cap\"",
           static_cast<double>(c.connections_refused_total_cap));
  w.sample("krhr_connections_refused_total", "reason=\"address_cap\"",
           static_cast<double>(c.connections_refused_address_cap));
  w.sample("krhr_connections_refused_total", "reason=\"no_descriptor\"",
           static_cast<double>(c.connections_refused_no_descriptor));
  w.metric("krhr_accept_errors_total", "counter", "accept() failures (EMFILE, ENFILE, ...).",
           static_cast<double>(c.accept_errors));
  w.metric("krhr_auth_failures_total", "counter", "Wrong operator tokens presented.",
           static_cast<double>(c.auth_failures));
  w.metric("krhr_auth_throttled_total", "counter",
           "Operator tokens not checked because their address made too many wrong guesses.",
           static_cast<double>(c.auth_throttled));
  return w.take();
}

}  // namespace krhr::server
