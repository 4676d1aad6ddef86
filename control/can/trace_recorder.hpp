#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "control/can/can_frame.hpp"

namespace krhr::can {

enum class TraceDirection : std::uint8_t { kRx, kTx };

// Records the frames of any number of buses into one candump log file (see can_trace.hpp),
// each line naming its bus. record() is the real-time side: noexcept, allocation-free and
// lock-free, it puts the frame into a fixed single-producer ring; a background thread formats
// and writes. When the ring is full the frame is not recorded and counted in dropped(): the
// file holds only candump lines. The candump format has no direction field; it is kept for
// the counters.
//
// record() is called from one thread at a time (the control thread); add_bus(), flush() and
// the counters from any thread.
class TraceRecorder {
 public:
  struct Options {
    std::size_t capacity = 1u << 16;              // frames the ring holds
    std::chrono::milliseconds writer_period{20};  // how often the writer looks
  };
  // Creates (truncates) the file; throws std::runtime_error naming the path when it cannot,
  // std::invalid_argument for a bus name that is not a valid candump interface name.
  explicit TraceRecorder(const std::filesystem::path& path, std::vector<std::string> bus_names = {})
      : TraceRecorder(path, std::move(bus_names), Options{}) {}
  TraceRecorder(const std::filesystem::path& path, std::vector<std::string> bus_names,
                Options options);
  // Writes everything recorded, then closes the file.
  ~TraceRecorder();
  TraceRecorder(const TraceRecorder&) = delete;
  TraceRecorder& operator=(const TraceRecorder&) = delete;

  // Index of the bus called `name`, added if new (set-up time).
  std::size_t add_bus(std::string_view name);

  // `time` since the Unix epoch. False when not recorded (ring full or unknown bus index).
  bool record(std::size_t bus_index, TraceDirection direction, const CanFrame& frame,
              std::chrono::nanoseconds time) noexcept;

  // Blocks until every frame recorded before the call is written and flushed to the file.
  void flush();

  [[nodiscard]] const std::filesystem::path& path() const noexcept;
  [[nodiscard]] std::uint64_t recorded(TraceDirection direction) const noexcept;
  [[nodiscard]] std::uint64_t dropped() const noexcept;
  [[nodiscard]] std::uint64_t written() const noexcept;
  // Lines lost because writing the file failed (disk full, ...).
  [[nodiscard]] std::uint64_t write_errors() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace krhr::can
