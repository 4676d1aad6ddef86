#include "control/sim/drive_server.hpp"

#include <poll.h>

#include <cstdio>
#include <stdexcept>

namespace krhr::sim {
namespace {
using Clock = std::chrono::steady_clock;

double ms(std::chrono::nanoseconds t) {
  return static_cast<double>(t.count()) * 1e-6;
}

}  // namespace

DriveServer::DriveServer(SimulatedRobot& robot, std::span<can::CanBus* const> outside,
                         Options options)
    : robot_(robot), options_(options) {
  const auto buses = robot_.virtual_buses();
  if (outside.size() != buses.size()) {
    throw std::invalid_argument("sim-drives: " + std::to_string(outside.size()) +
                                " outside buses for the " + std::to_string(buses.size()) +
                                " buses of the drive plan (one per bus, in plan order)");
  }
  syncs_.assign(buses.size(), 0);
  for (const int fd : options_.wait_fds)
    poll_fds_.push_back(pollfd{fd, POLLIN, 0});
  for (std::size_t b = 0; b < buses.size(); ++b) {
    bridges_.push_back(std::make_unique<BusBridge>(*buses[b], *outside[b]));
    bridges_.back()->on_sync([this, b] { on_sync(b); });
  }
}

void DriveServer::on_sync(std::size_t bus) noexcept {
  ++syncs_[bus];
  while (stats_.mechanics_steps < syncs_[bus]) {
    robot_.step_mechanics();
    ++stats_.mechanics_steps;
  }
}

void DriveServer::wait_for_frames() noexcept {
  if (poll_fds_.empty()) {
    // The first bus only; the others are looked at right after (their frames wait at most one
    // poll step).
    (void)bridges_.front()->outside().wait_readable(options_.poll_step);
    return;
  }
  const timespec ts{0, static_cast<long>(options_.poll_step.count())};
  (void)::ppoll(poll_fds_.data(), poll_fds_.size(), &ts, nullptr);
}

void DriveServer::turn(Clock::time_point& last) noexcept {
  wait_for_frames();
  const Clock::time_point now = Clock::now();
  auto gap = std::chrono::duration_cast<std::chrono::nanoseconds>(now - last);
  last = now;
  ++stats_.turns;
  stats_.served += gap;
  if (gap > stats_.longest_gap) {
    stats_.longest_gap = gap;
    stats_.longest_gap_ended = stats_.served;
  }
  if (gap > options_.max_catch_up) {
    ++stats_.stalls;
    stats_.paused += gap - options_.max_catch_up;
    gap = options_.max_catch_up;
  }
  robot_.advance_timers_to(robot_.now() + gap);
  for (auto& bridge : bridges_)
    (void)bridge->pump();
  // The robot's own host ports hear everything too; nobody reads them here.
  can::CanFrame unused;
  can::BusEvent event;
  for (can::CanBus* port : robot_.host_buses()) {
    while (port->receive(unused)) {
    }
    while (port->poll_event(event)) {
    }
  }
}

void DriveServer::run(const std::atomic<bool>& stop,
                      std::optional<std::chrono::nanoseconds> duration) {
  const Clock::time_point start = Clock::now();
  Clock::time_point last = start;
  while (!stop.load(std::memory_order_relaxed)) {
    if (duration && Clock::now() - start >= *duration) break;
    turn(last);
  }
}

std::vector<std::string> DriveServer::summary() const {
  std::vector<std::string> lines;
  const auto buses = robot_.virtual_buses();
  for (std::size_t b = 0; b < bridges_.size(); ++b) {
    const BusBridge::Counters& c = bridges_[b]->counters();
    char line[200];
    std::snprintf(line, sizeof line,
                  "%s: %llu frames in, %llu out, %llu not sent, %llu bus events outside",
                  buses[b]->name().c_str(), static_cast<unsigned long long>(c.frames_in),
                  static_cast<unsigned long long>(c.frames_out),
                  static_cast<unsigned long long>(c.send_failures),
                  static_cast<unsigned long long>(c.outside_events));
    lines.emplace_back(line);
  }
  char line[200];
  std::snprintf(line, sizeof line,
                "served %.3f s in %llu turns, %llu periods of mechanics; %llu stalls above "
                "%.0f ms (longest %.1f ms, ending %.3f s in; %.1f ms paused)",
                ms(stats_.served) * 1e-3, static_cast<unsigned long long>(stats_.turns),
                static_cast<unsigned long long>(stats_.mechanics_steps),
                static_cast<unsigned long long>(stats_.stalls), ms(options_.max_catch_up),
                ms(stats_.longest_gap), ms(stats_.longest_gap_ended) * 1e-3, ms(stats_.paused));
  lines.emplace_back(line);
  return lines;
}

}  // namespace krhr::sim
