#include "control/can/trace_recorder.hpp"

#include <boost/lockfree/spsc_queue.hpp>

#include <array>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "control/can/can_trace.hpp"

namespace krhr::can {
namespace {

struct Entry {
  std::chrono::nanoseconds time{0};
  CanFrame frame;
  std::uint16_t bus = 0;
};

constexpr std::size_t kMaxBuses = 64;

void check_name(std::string_view name) {
  std::array<char, kMaxCandumpLineLength> probe{};
  if (format_candump_line(probe, std::chrono::nanoseconds(0), name, CanFrame{}) == 0) {
    throw std::invalid_argument("trace bus name '" + std::string(name) + "': must be 1 to " +
                                std::to_string(kMaxTraceNameLength) +
                                " printable characters without spaces, '(', ')' or '#'");
  }
}

}  // namespace

struct TraceRecorder::Impl {
  Impl(const std::filesystem::path& file, Options opts)
      : path(file), options(opts), queue(opts.capacity == 0 ? 1 : opts.capacity) {}

  void run();
  std::size_t drain();

  std::filesystem::path path;
  Options options;
  std::FILE* file = nullptr;
  boost::lockfree::spsc_queue<Entry> queue;

  std::mutex mutex;  // guards names and the wake-up flags; never taken by record()
  std::condition_variable wake;
  std::condition_variable done;
  std::vector<std::string> names;
  std::atomic<std::size_t> bus_count{0};
  bool stop = false;
  bool flush_requested = false;

  std::atomic<std::uint64_t> accepted{0};
  std::atomic<std::uint64_t> processed{0};
  std::array<std::atomic<std::uint64_t>, 2> by_direction{};
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<std::uint64_t> written{0};
  std::atomic<std::uint64_t> write_errors{0};
  std::string text;  // writer-side buffer
  std::thread writer;
};

std::size_t TraceRecorder::Impl::drain() {
  text.clear();
  std::size_t lines = 0;
  {
    const std::lock_guard lock(mutex);
    std::array<char, kMaxCandumpLineLength> line{};
    queue.consume_all([&](const Entry& e) {
      const std::size_t n = format_candump_line(line, e.time, names[e.bus], e.frame);
      text.append(line.data(), n);
      text.push_back('\n');
      ++lines;
    });
  }
  if (lines == 0) return 0;
  const bool ok =
      std::fwrite(text.data(), 1, text.size(), file) == text.size() && std::fflush(file) == 0;
  (ok ? written : write_errors).fetch_add(lines, std::memory_order_relaxed);
  return lines;
}

void TraceRecorder::Impl::run() {
  for (;;) {
    bool stopping = false;
    {
      std::unique_lock lock(mutex);
      wake.wait_for(lock, options.writer_period, [&] { return stop || flush_requested; });
      stopping = stop;
      flush_requested = false;
    }
    const std::size_t lines = drain();
    processed.fetch_add(lines, std::memory_order_release);
    done.notify_all();
    if (stopping && queue.read_available() == 0) return;
  }
}

TraceRecorder::TraceRecorder(const std::filesystem::path& path, std::vector<std::string> bus_names,
                             Options options)
    : impl_(std::make_unique<Impl>(path, options)) {
  for (const auto& name : bus_names)
    add_bus(name);
  impl_->file = std::fopen(path.c_str(), "w");
  if (impl_->file == nullptr) {
    throw std::runtime_error("CAN trace file '" + path.string() +
                             "': cannot create it: " + std::strerror(errno));
  }
  impl_->writer = std::thread([impl = impl_.get()] { impl->run(); });
}

TraceRecorder::~TraceRecorder() {
  {
    const std::lock_guard lock(impl_->mutex);
    impl_->stop = true;
  }
  impl_->wake.notify_all();
  impl_->writer.join();
  std::fclose(impl_->file);
}

std::size_t TraceRecorder::add_bus(std::string_view name) {
  check_name(name);
  const std::lock_guard lock(impl_->mutex);
  auto& names = impl_->names;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  if (names.size() == kMaxBuses) {
    throw std::invalid_argument("trace bus '" + std::string(name) + "': at most " +
                                std::to_string(kMaxBuses) + " buses per trace file");
  }
  names.emplace_back(name);
  impl_->bus_count.store(names.size(), std::memory_order_release);
  return names.size() - 1;
}

bool TraceRecorder::record(std::size_t bus_index, TraceDirection direction, const CanFrame& frame,
                           std::chrono::nanoseconds time) noexcept {
  Impl& d = *impl_;
  if (bus_index >= d.bus_count.load(std::memory_order_acquire) || frame.id > kMaxStandardId ||
      frame.dlc > kMaxDlc ||
      !d.queue.push(Entry{time, frame, static_cast<std::uint16_t>(bus_index)})) {
    d.dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  d.accepted.fetch_add(1, std::memory_order_relaxed);
  d.by_direction[direction == TraceDirection::kTx ? 1 : 0].fetch_add(1, std::memory_order_relaxed);
  return true;
}

void TraceRecorder::flush() {
  Impl& d = *impl_;
  const std::uint64_t target = d.accepted.load(std::memory_order_relaxed);
  std::unique_lock lock(d.mutex);
  while (d.processed.load(std::memory_order_acquire) < target) {
    d.flush_requested = true;
    d.wake.notify_all();
    d.done.wait_for(lock, std::chrono::milliseconds(5));
  }
}

const std::filesystem::path& TraceRecorder::path() const noexcept {
  return impl_->path;
}
std::uint64_t TraceRecorder::recorded(TraceDirection direction) const noexcept {
  return impl_->by_direction[direction == TraceDirection::kTx ? 1 : 0].load(
      std::memory_order_relaxed);
}
std::uint64_t TraceRecorder::dropped() const noexcept {
  return impl_->dropped.load(std::memory_order_relaxed);
}
std::uint64_t TraceRecorder::written() const noexcept {
  return impl_->written.load(std::memory_order_relaxed);
}
std::uint64_t TraceRecorder::write_errors() const noexcept {
  return impl_->write_errors.load(std::memory_order_relaxed);
}

}  // namespace krhr::can
