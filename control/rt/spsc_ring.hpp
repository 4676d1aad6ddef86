#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>

namespace krhr::rt {

// Bounded single-producer single-consumer ring for trivially copyable items. The buffer is
// allocated once in the constructor; push and pop never allocate, never block, never lock.
// A push into a full ring fails and is counted in dropped(): the producer (the control thread)
// never waits for the consumer.
template <typename T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing items cross threads by copy");

 public:
  explicit SpscRing(std::size_t capacity)
      : capacity_(capacity + 1), buffer_(std::make_unique<T[]>(capacity + 1)) {}

  // Producer side.
  bool push(const T& item) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t next = head + 1 == capacity_ ? 0 : head + 1;
    if (next == tail_.load(std::memory_order_acquire)) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    buffer_[head] = item;
    head_.store(next, std::memory_order_release);
    return true;
  }

  // Consumer side.
  bool pop(T& item) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    item = buffer_[tail];
    tail_.store(tail + 1 == capacity_ ? 0 : tail + 1, std::memory_order_release);
    return true;
  }

  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_ - 1; }
  [[nodiscard]] std::size_t size() const noexcept {
    const std::size_t head = head_.load(std::memory_order_acquire);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    return head >= tail ? head - tail : head + capacity_ - tail;
  }
  // Items refused because the ring was full, since construction.
  [[nodiscard]] std::uint64_t dropped() const noexcept {
    return dropped_.load(std::memory_order_relaxed);
  }

 private:
  static constexpr std::size_t kLine = 64;
  const std::size_t capacity_;
  std::unique_ptr<T[]> buffer_;
  alignas(kLine) std::atomic<std::size_t> head_{0};
  alignas(kLine) std::atomic<std::size_t> tail_{0};
  alignas(kLine) std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace krhr::rt
