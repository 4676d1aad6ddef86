#include "control/can/udp_can_bus.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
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

std::string format_endpoint(const UdpEndpoint& e) {
  const bool v6 = e.host.find(':') != std::string::npos;
  return "udp://" + (v6 ? "[" + e.host + "]" : e.host) + ":" + std::to_string(e.port) +
         "?local=" + std::to_string(e.local_port);
}

bool is_loopback(const sockaddr* addr) {
  if (addr->sa_family == AF_INET) {
    const auto* in = reinterpret_cast<const sockaddr_in*>(addr);
    return (ntohl(in->sin_addr.s_addr) >> 24) == 127;
  }
  if (addr->sa_family == AF_INET6) {
    const auto* in6 = reinterpret_cast<const sockaddr_in6*>(addr);
    return IN6_IS_ADDR_LOOPBACK(&in6->sin6_addr);
  }
  return false;
}

// Binds `fd` to the local port on the wildcard address of the remote's family, or on loopback
// when the remote is on this machine (nothing from the network can reach the port then).
int bind_local(int fd, const sockaddr* remote, std::uint16_t local_port) {
  if (remote->sa_family == AF_INET6) {
    sockaddr_in6 local{};
    local.sin6_family = AF_INET6;
    local.sin6_port = htons(local_port);
    local.sin6_addr = is_loopback(remote) ? in6addr_loopback : in6addr_any;
    return ::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof(local));
  }
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_port = htons(local_port);
  local.sin_addr.s_addr = htonl(is_loopback(remote) ? INADDR_LOOPBACK : INADDR_ANY);
  return ::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof(local));
}

}  // namespace

UdpCanBus::UdpCanBus(std::string name, const UdpEndpoint& endpoint, Options options)
    : name_(std::move(name)),
      endpoint_text_(format_endpoint(endpoint)),
      rx_packet_(cannelloni::kMaxPacketBytes + 1),
      rx_frames_(cannelloni::kMaxFramesPerPacket),
      stash_(options.stash_capacity == 0 ? 1 : options.stash_capacity),
      events_(options.event_capacity == 0 ? 1 : options.event_capacity) {
  const auto fail = [&](const std::string& why) {
    throw std::runtime_error("CAN bus '" + name_ + "' (" + endpoint_text_ + "): " + why);
  };
  if (endpoint.port == 0 || endpoint.local_port == 0) fail("ports must be 1..65535");
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(endpoint.port);
  if (const int rc = ::getaddrinfo(endpoint.host.c_str(), port.c_str(), &hints, &found); rc != 0) {
    fail("cannot resolve '" + endpoint.host + "': " + ::gai_strerror(rc));
  }
  std::string last_error = "no address";
  for (const addrinfo* a = found; a != nullptr && fd_ < 0; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) {
      last_error = std::string("socket(): ") + std::strerror(errno);
      continue;
    }
    if (bind_local(fd, a->ai_addr, endpoint.local_port) != 0) {
      last_error =
          "bind to local port " + std::to_string(endpoint.local_port) + ": " +
          std::strerror(errno) +
          (errno == EADDRINUSE ? " (another program, or another --can entry, has it)" : "");
      ::close(fd);
      continue;
    }
    if (::connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
      last_error = std::string("connect(): ") + std::strerror(errno);
      ::close(fd);
      continue;
    }
    fd_ = fd;
  }
  ::freeaddrinfo(found);
  if (fd_ < 0) fail(last_error);
  // A deep receive queue rides out a stalled reader; the kernel caps it at net.core.rmem_max
  // unless the process may force it.
  const int bytes = options.receive_buffer_bytes;
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof(bytes)) != 0) {
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof(bytes));
  }
}

UdpCanBus::~UdpCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpCanBus::raise(BusEventKind kind, std::uint32_t detail) noexcept {
  if (!events_.push(BusEvent{kind, detail})) ++counters_.events_lost;
}

SendResult UdpCanBus::send(const CanFrame& frame) noexcept {
  const std::size_t size =
      cannelloni::encode_packet(tx_seq_, std::span<const CanFrame>(&frame, 1), tx_packet_);
  if (size == 0) return SendResult::kError;
  // A refused earlier datagram (ICMP port unreachable) is reported on the next call: note it
  // and send this one again.
  for (int attempt = 0; attempt < 2; ++attempt) {
    ssize_t n = 0;
    do {
      n = ::send(fd_, tx_packet_.data(), size, MSG_DONTWAIT | MSG_NOSIGNAL);
    } while (n < 0 && errno == EINTR);
    if (n == static_cast<ssize_t>(size)) {
      ++tx_seq_;
      ++counters_.packets_sent;
      return SendResult::kOk;
    }
    if (n >= 0) {
      raise(BusEventKind::kTransceiverError, EIO);
      return SendResult::kError;
    }
    const int err = errno;
    if (err == ECONNREFUSED) {
      ++counters_.unanswered_sends;
      raise(BusEventKind::kNoAck, static_cast<std::uint32_t>(err));
      continue;
    }
    if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS) {
      raise(BusEventKind::kTxQueueFull, static_cast<std::uint32_t>(err));
      return SendResult::kTxQueueFull;
    }
    raise(BusEventKind::kTransceiverError, static_cast<std::uint32_t>(err));
    return SendResult::kError;
  }
  // Refused twice: nobody is listening yet; the frame left like one nobody acknowledges.
  ++tx_seq_;
  return SendResult::kOk;
}

bool UdpCanBus::passes(const CanFrame& frame) const noexcept {
  if (filters_.empty()) return true;
  return std::any_of(filters_.begin(), filters_.end(),
                     [&](const CanFilter& f) { return (frame.id & f.mask) == (f.id & f.mask); });
}

void UdpCanBus::accept(const cannelloni::DecodedFrame& d) noexcept {
  switch (d.kind) {
    case cannelloni::FrameKind::kStandard:
      if (!passes(d.frame)) return;
      ++counters_.frames_received;
      if (!stash_.push(d.frame)) raise(BusEventKind::kRxOverflow, 1);
      return;
    case cannelloni::FrameKind::kError: {
      ::can_frame raw{};
      raw.can_id = d.frame.id | CAN_ERR_FLAG;
      raw.len = d.frame.dlc;
      std::copy(d.frame.data.begin(), d.frame.data.end(), raw.data);
      const ErrorFrameEvents decoded = decode_error_frame(raw);
      for (const BusEvent& e : decoded.view())
        raise(e.kind, e.detail);
      return;
    }
    case cannelloni::FrameKind::kExtended:
    case cannelloni::FrameKind::kFd:
    case cannelloni::FrameKind::kBadLength:
    case cannelloni::FrameKind::kBadId:
      ++counters_.frames_ignored;
      return;
  }
}

bool UdpCanBus::read_one() noexcept {
  ssize_t n = 0;
  do {
    n = ::recv(fd_, rx_packet_.data(), rx_packet_.size(), MSG_DONTWAIT);
  } while (n < 0 && errno == EINTR);
  if (n < 0) {
    const int err = errno;
    if (err == EAGAIN || err == EWOULDBLOCK) return false;
    if (err == ECONNREFUSED) {
      ++counters_.unanswered_sends;
      raise(BusEventKind::kNoAck, static_cast<std::uint32_t>(err));
      return true;  // the error is consumed; datagrams may follow
    }
    raise(BusEventKind::kTransceiverError, static_cast<std::uint32_t>(err));
    return false;
  }
  ++counters_.packets_received;
  const cannelloni::DecodeResult r = cannelloni::decode_packet(
      std::span<const std::uint8_t>(rx_packet_.data(), static_cast<std::size_t>(n)), rx_frames_);
  if (r.error != cannelloni::DecodeError::kNone) {
    ++counters_.malformed_packets;
    raise(BusEventKind::kProtocolError, static_cast<std::uint32_t>(r.error));
    return true;
  }
  if (rx_seq_known_ && r.seq_no != rx_next_seq_) {
    const auto missing = static_cast<std::uint8_t>(r.seq_no - rx_next_seq_);
    counters_.packets_missing += missing;
    raise(BusEventKind::kRxOverflow, missing);
  }
  rx_seq_known_ = true;
  rx_next_seq_ = static_cast<std::uint8_t>(r.seq_no + 1);
  for (std::size_t i = 0; i < r.count; ++i)
    accept(rx_frames_[i]);
  return true;
}

bool UdpCanBus::receive(CanFrame& frame) noexcept {
  while (stash_.empty() && read_one()) {
  }
  return stash_.pop(frame);
}

bool UdpCanBus::poll_event(BusEvent& event) noexcept {
  // A packet holds up to kMaxFramesPerPacket frames, but the peers send one or a few: read
  // ahead only while the stash has room for a typical packet.
  while (events_.empty() && stash_.size() + 64 <= stash_.capacity() && read_one()) {
  }
  return events_.pop(event);
}

bool UdpCanBus::wait_readable(std::chrono::nanoseconds timeout) noexcept {
  if (!stash_.empty()) return true;
  const int r = wait_fd_readable(fd_, timeout);
  if (r >= 0) return (r & (POLLIN | POLLERR)) != 0;
  raise(BusEventKind::kTransceiverError, static_cast<std::uint32_t>(-r));
  return false;
}

void UdpCanBus::set_filters(std::span<const CanFilter> filters) {
  filters_.assign(filters.begin(), filters.end());
}

}  // namespace krhr::can
