#pragma once

#include <cstddef>
#include <vector>

namespace krhr::can::detail {

// Single-threaded bounded FIFO. Storage is allocated once in the constructor; push and pop
// never allocate. A push into a full ring fails and leaves the ring unchanged.
template <typename T>
class FixedRing {
 public:
  explicit FixedRing(std::size_t capacity) : items_(capacity) {}

  [[nodiscard]] bool push(const T& item) noexcept {
    if (size_ == items_.size()) return false;
    items_[(head_ + size_) % items_.size()] = item;
    ++size_;
    return true;
  }
  [[nodiscard]] bool pop(T& item) noexcept {
    if (size_ == 0) return false;
    item = items_[head_];
    head_ = (head_ + 1) % items_.size();
    --size_;
    return true;
  }
  [[nodiscard]] const T& front() const noexcept { return items_[head_]; }
  // The most recently pushed item (size() > 0).
  [[nodiscard]] T& back() noexcept { return items_[(head_ + size_ - 1) % items_.size()]; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return items_.size(); }

 private:
  std::vector<T> items_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace krhr::can::detail
