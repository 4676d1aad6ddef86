#pragma once

#include <chrono>

namespace krhr::can {

// Waits at most `timeout` (on CLOCK_MONOTONIC, EINTR-safe) for `fd` to become readable.
// Returns the poll revents (> 0) when something is there, 0 on timeout, -errno on failure.
[[nodiscard]] int wait_fd_readable(int fd, std::chrono::nanoseconds timeout) noexcept;

}  // namespace krhr::can
