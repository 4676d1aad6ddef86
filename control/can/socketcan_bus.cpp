#include "control/can/socketcan_bus.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "control/can/fd_wait.hpp"
#include "control/can/socketcan_codec.hpp"

namespace krhr::can {
namespace {

class FdGuard {
 public:
  explicit FdGuard(int fd) : fd_(fd) {}
  ~FdGuard() {
    if (fd_ >= 0) ::close(fd_);
  }
  FdGuard(const FdGuard&) = delete;
  FdGuard& operator=(const FdGuard&) = delete;
  int release() { return std::exchange(fd_, -1); }
  [[nodiscard]] int get() const { return fd_; }

 private:
  int fd_;
};

void check(bool ok, const std::string& name, std::string_view step) {
  if (!ok) throw std::runtime_error(describe_open_failure(name, step, errno));
}

}  // namespace

SocketCanBus::SocketCanBus(std::string interface_name, Options options)
    : name_(std::move(interface_name)),
      stash_(options.stash_capacity == 0 ? 1 : options.stash_capacity),
      events_(options.event_capacity == 0 ? 1 : options.event_capacity) {
  if (name_.empty() || name_.size() >= IFNAMSIZ) {
    throw std::invalid_argument("CAN interface name '" + name_ + "' must have 1 to " +
                                std::to_string(IFNAMSIZ - 1) + " characters");
  }
  FdGuard fd(::socket(PF_CAN, SOCK_RAW, CAN_RAW));
  check(fd.get() >= 0, name_, "socket(PF_CAN, SOCK_RAW, CAN_RAW)");
  const unsigned index = ::if_nametoindex(name_.c_str());
  check(index != 0, name_, "if_nametoindex");

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  check(::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0, name_,
        "bind");

  const can_err_mask_t err_mask = CAN_ERR_MASK;
  check(::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) == 0,
        name_, "setsockopt(CAN_RAW_ERR_FILTER)");
  const int on = 1;
  check(::setsockopt(fd.get(), SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on)) == 0, name_,
        "setsockopt(SO_RXQ_OVFL)");
  const int flags = ::fcntl(fd.get(), F_GETFL, 0);
  check(flags >= 0 && ::fcntl(fd.get(), F_SETFL, flags | O_NONBLOCK) == 0, name_,
        "fcntl(O_NONBLOCK)");
  fd_ = fd.release();
  set_filters({});
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

void SocketCanBus::raise(BusEventKind kind, std::uint32_t detail) noexcept {
  if (!events_.push(BusEvent{kind, detail})) ++events_lost_;
}

SendResult SocketCanBus::send(const CanFrame& frame) noexcept {
  ::can_frame raw{};
  if (!to_linux_frame(frame, raw)) return SendResult::kError;
  ssize_t n = 0;
  do {
    n = ::write(fd_, &raw, sizeof(raw));
  } while (n < 0 && errno == EINTR);
  if (n == static_cast<ssize_t>(sizeof(raw))) return SendResult::kOk;
  if (n >= 0) {
    last_errno_ = EIO;
    raise(BusEventKind::kTransceiverError, EIO);
    return SendResult::kError;
  }
  last_errno_ = errno;
  const auto detail = static_cast<std::uint32_t>(last_errno_);
  if (last_errno_ == ENOBUFS || last_errno_ == EAGAIN) {
    raise(BusEventKind::kTxQueueFull, detail);
    return SendResult::kTxQueueFull;
  }
  if (last_errno_ == ENETDOWN) {
    raise(BusEventKind::kBusOff, detail);
    return SendResult::kBusOff;
  }
  raise(BusEventKind::kTransceiverError, detail);
  return SendResult::kError;
}

bool SocketCanBus::read_one() noexcept {
  ::can_frame raw{};
  iovec iov{&raw, sizeof(raw)};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof(control);
  ssize_t n = 0;
  do {
    n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  } while (n < 0 && errno == EINTR);
  if (n < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      last_errno_ = errno;
      raise(BusEventKind::kTransceiverError, static_cast<std::uint32_t>(last_errno_));
    }
    return false;
  }
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
      std::uint32_t counter = 0;
      std::memcpy(&counter, CMSG_DATA(c), sizeof(counter));
      const std::uint32_t lost = rx_overflow_delta(last_overflow_counter_, counter);
      last_overflow_counter_ = counter;
      if (lost != 0) {
        kernel_drops_ += lost;
        raise(BusEventKind::kRxOverflow, lost);
      }
    }
  }
  if (n != static_cast<ssize_t>(sizeof(raw))) {
    ++frames_ignored_;
    return true;
  }
  CanFrame frame;
  switch (from_linux_frame(raw, frame)) {
    case LinuxFrameKind::kData:
      if (!stash_.push(frame)) raise(BusEventKind::kRxOverflow, 1);
      break;
    case LinuxFrameKind::kError: {
      const ErrorFrameEvents decoded = decode_error_frame(raw);
      for (const BusEvent& e : decoded.view())
        raise(e.kind, e.detail);
      break;
    }
    case LinuxFrameKind::kExtended:
    case LinuxFrameKind::kBadLength:
      ++frames_ignored_;
      break;
  }
  return true;
}

bool SocketCanBus::receive(CanFrame& frame) noexcept {
  while (stash_.empty() && read_one()) {
  }
  return stash_.pop(frame);
}

bool SocketCanBus::poll_event(BusEvent& event) noexcept {
  while (events_.empty() && stash_.size() < stash_.capacity() && read_one()) {
  }
  return events_.pop(event);
}

bool SocketCanBus::wait_readable(std::chrono::nanoseconds timeout) noexcept {
  if (!stash_.empty()) return true;
  const int r = wait_fd_readable(fd_, timeout);
  if (r >= 0) return (r & POLLIN) != 0;
  last_errno_ = -r;
  raise(BusEventKind::kTransceiverError, static_cast<std::uint32_t>(last_errno_));
  return false;
}

void SocketCanBus::set_filters(std::span<const CanFilter> filters) {
  const std::vector<::can_filter> raw = make_raw_filters(filters);
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, raw.data(),
                   static_cast<socklen_t>(raw.size() * sizeof(::can_filter))) != 0) {
    throw std::runtime_error("CAN interface '" + name_ +
                             "': setsockopt(CAN_RAW_FILTER) failed: " + std::strerror(errno));
  }
}

}  // namespace krhr::can
