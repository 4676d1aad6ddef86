// BM_SimulatedSecond: one second of the stepped station (`krhr --sim` faster than real time, as
// the station tests run it): nine simulated drives on three timed buses, the physics, the
// CANopen exchange, the controller holding the robot. The time per iteration is the cost of a
// simulated second; BM_BusCycle isolates the timing model (one leg's bus, one cycle).
#include <benchmark/benchmark.h>

#include <chrono>

#include "control/can/virtual_bus.hpp"
#include "control/kinematics/geometry.hpp"
#include "control/rt/station.hpp"

namespace {

using namespace krhr;
using namespace std::chrono_literals;

void BM_SimulatedSecond(benchmark::State& state) {
  rt::StationSettings settings;
  settings.geometry = kin::default_geometry();
  rt::Station station(settings);
  station.run_for(0.2);  // start-up: drives enabled, holding
  for (auto _ : state)
    station.run_cycles(1000);
  state.counters["sim_s_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulatedSecond)->Unit(benchmark::kMillisecond);

// SYNC, three TPDO1s after 40 us, three RPDO1s: the events of one bus in one cycle.
class Answer final : public can::VirtualNode {
 public:
  explicit Answer(std::uint8_t node) : node_(node) {}
  void on_frame(can::VirtualBus& bus, const can::CanFrame& f) noexcept override {
    if (f.id != 0x080) return;
    can::CanFrame t;
    t.id = 0x180u + node_;
    t.dlc = 8;
    bus.transmit_from_node_at(*this, t, bus.now() + 40us);
  }

 private:
  std::uint8_t node_;
};

void BM_BusCycle(benchmark::State& state) {
  can::VirtualBus bus({});
  can::CanBus& host = bus.open_port();
  Answer a(1), b(2), c(3);
  bus.attach(a);
  bus.attach(b);
  bus.attach(c);
  std::chrono::nanoseconds t{0};
  can::CanFrame f;
  for (auto _ : state) {
    f = {};
    f.id = 0x080;
    (void)host.send(f);
    bus.advance_to(t + 500us);
    for (std::uint32_t n = 1; n <= 3; ++n) {
      f.id = 0x200 + n;
      f.dlc = 4;
      (void)host.send(f);
    }
    t += 1ms;
    bus.advance_to(t);
    while (host.receive(f)) {
    }
  }
}
BENCHMARK(BM_BusCycle);

}  // namespace
