#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/rt/sample.hpp"
#include "control/rt/spsc_ring.hpp"
#include "server/store/sample_columns.hpp"
#include "server/store/session_writer.hpp"

namespace krhr::store::test {

// A fresh folder under the system temp folder, removed with everything in it at the end.
class TempFolder {
 public:
  TempFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "krhr_store_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path file(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// A sample of cycle `seq` at `t_s` whose every value column differs from every other and
// uses all 53 bits of the mantissa, so a lost digit or a swapped column shows.
inline rt::Sample synthetic_sample(std::uint64_t seq, double t_s) {
  rt::Sample s;
  s.t_s = t_s;
  s.seq = seq;
  s.mode = seq % 2 == 0 ? controller::Mode::kGuide : controller::Mode::kHold;
  SampleValues values{};
  for (std::size_t c = 0; c < values.size(); ++c) {
    values[c] = std::sin(0.37 * static_cast<double>(seq) + 1.1 * static_cast<double>(c)) /
                (1.0 + static_cast<double>(c) / 3.0);
  }
  set_sample_values(s, values);
  return s;
}

// Writes `samples` (and `events`) to a running session through a SessionWriter, every sample
// kept (log_hz 0).
inline void write_session_data(const std::filesystem::path& file, std::int64_t session_id,
                               const std::vector<rt::Sample>& samples,
                               const std::vector<rt::Event>& events = {}) {
  rt::SpscRing<rt::Sample> sample_ring(samples.size() + 1);
  rt::SpscRing<rt::Event> event_ring(events.size() + 1);
  for (const rt::Sample& s : samples)
    (void)sample_ring.push(s);
  for (const rt::Event& e : events)
    (void)event_ring.push(e);
  SessionWriter writer(file, session_id, sample_ring, event_ring, {.log_hz = 0});
  writer.stop();
}

// `n` synthetic samples at `rate_hz` from cycle `first_seq` (t = seq / rate_hz).
inline std::vector<rt::Sample> synthetic_samples(std::size_t n, double rate_hz,
                                                 std::uint64_t first_seq = 0) {
  std::vector<rt::Sample> samples;
  for (std::uint64_t k = first_seq; k < first_seq + n; ++k) {
    samples.push_back(synthetic_sample(k, static_cast<double>(k) / rate_hz));
  }
  return samples;
}

}  // namespace krhr::store::test
