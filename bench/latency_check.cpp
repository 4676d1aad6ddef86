// Runs the station's real control loop (simulated robot, hold mode, SCHED_FIFO) and, at the same
// time, `cyclictest` at the same priority and interval, then prints the wake-up latency p99 and
// max of both and the ratio (goal: ours <= 1.5 x cyclictest). Needs root (or rtprio) for
// meaningful numbers; cyclictest comes from Debian's rt-tests.
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "control/rt/station.hpp"

namespace {

struct Figures {
  double p99_us = 0;
  double max_us = 0;
};

// cyclictest -h prints one histogram line per microsecond: "<us> <count>", then "# Max Latencies".
Figures parse_cyclictest(const std::string& out) {
  std::istringstream in(out);
  std::string line;
  std::vector<std::pair<int, long>> bins;
  long overflow = 0;
  Figures f;
  while (std::getline(in, line)) {
    if (line.rfind("# Max Latencies:", 0) == 0) f.max_us = std::atof(line.c_str() + 16);
    if (line.rfind("# Histogram Overflows:", 0) == 0) overflow = std::atol(line.c_str() + 22);
    if (line.empty() || line[0] == '#') continue;
    int us = 0;
    long count = 0;
    if (std::sscanf(line.c_str(), "%d %ld", &us, &count) == 2) bins.emplace_back(us, count);
  }
  long total = overflow;
  for (const auto& b : bins)
    total += b.second;
  long seen = 0;
  for (const auto& b : bins) {
    seen += b.second;
    if (seen >= 0.99 * static_cast<double>(total)) {
      f.p99_us = b.first;
      break;
    }
  }
  if (f.p99_us == 0 && total > 0) f.p99_us = f.max_us;  // p99 in the overflow
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  int seconds = 30;
  int priority = 80;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--seconds") seconds = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--priority") priority = std::atoi(argv[i + 1]);
  }
  const std::string cmd = "cyclictest -m -q -p " + std::to_string(priority) +
                          " -i 1000 -h 2000 -D " + std::to_string(seconds) + " 2>&1";
  std::string cyclic_out;
  std::thread cyclic([&] {
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
    if (!pipe) return;
    std::array<char, 4096> buf{};
    while (fgets(buf.data(), buf.size(), pipe.get()) != nullptr)
      cyclic_out += buf.data();
  });

  krhr::rt::StationSettings settings;
  settings.geometry = krhr::kin::default_geometry();
  settings.realtime.priority = priority;
  krhr::rt::Station station(settings);
  const auto started = station.start();
  if (!started.realtime.message.empty()) {
    std::printf("warning: %s\n", started.realtime.message.c_str());
  }
  std::this_thread::sleep_for(std::chrono::seconds(seconds));
  station.shutdown();
  cyclic.join();

  const auto& t = station.loop().timing();
  const Figures ours{t.latency.quantile_us(0.99), t.latency.max_us()};
  const Figures ref = parse_cyclictest(cyclic_out);
  std::printf(
      "control loop (%llu cycles, %llu overruns): wake-up latency p99 %.0f us, max %.0f us\n",
      static_cast<unsigned long long>(t.cycles), static_cast<unsigned long long>(t.overruns),
      ours.p99_us, ours.max_us);
  if (ref.max_us <= 0) {
    std::printf("cyclictest gave no figures (is rt-tests installed?):\n%s\n", cyclic_out.c_str());
    return 1;
  }
  std::printf("cyclictest:                         wake-up latency p99 %.0f us, max %.0f us\n",
              ref.p99_us, ref.max_us);
  std::printf("ratio ours / cyclictest: p99 %.2f, max %.2f (goal <= 1.5)\n",
              ours.p99_us / std::max(ref.p99_us, 1.0), ours.max_us / std::max(ref.max_us, 1.0));
  return 0;
}
