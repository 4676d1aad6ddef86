#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "control/can/can_bus.hpp"
#include "control/can/cannelloni_codec.hpp"
#include "control/can/fixed_ring.hpp"

namespace krhr::can {

struct UdpEndpoint {
  std::string host;  // IPv4 or IPv6 address, or a name (resolved once, at construction)
  std::uint16_t port = 0;
  std::uint16_t local_port = 0;
};

// A CAN bus tunnelled over UDP in cannelloni's format version 2 (cannelloni_codec.hpp): the
// kernel-free transport. Each frame sent is one datagram to HOST:PORT; datagrams are received on
// local port LPORT, and only from HOST:PORT (the socket is connected, so the kernel drops the
// rest). A `cannelloni -I can0 -R <this host> -r LPORT -l PORT` on a machine with SocketCAN
// joins a real bus; another krhr (`krhr sim-drives`) or any program that speaks the format can
// be the other end.
//
// Non-blocking; allocation-free after construction except set_filters() (one thread uses it at
// a time, like SocketCanBus). Bus events:
//   a malformed packet -> kProtocolError (detail: the DecodeError), its frames dropped;
//   a gap in the peer's sequence numbers -> kRxOverflow (detail: packets missing);
//   a frame that found the receive stash full -> kRxOverflow (detail 1);
//   nobody listening at HOST:PORT (ICMP port unreachable) -> kNoAck; the frame counts as sent,
//     as a CAN frame nobody acknowledges;
//   other socket failures -> kTransceiverError (detail: errno).
// Error frames a tunnel forwards become bus events as on SocketCAN (decode_error_frame());
// extended, CAN FD and malformed frames are counted in frames_ignored().
class UdpCanBus final : public CanBus {
 public:
  struct Options {
    std::size_t stash_capacity = 1024;  // frames received ahead of receive()
    std::size_t event_capacity = 64;
    int receive_buffer_bytes = 4 << 20;  // SO_RCVBUF asked for (the kernel may cap it)
  };
  // Throws std::runtime_error naming the endpoint when the host cannot be resolved or the
  // socket cannot be bound (local port in use, ...).
  UdpCanBus(std::string name, const UdpEndpoint& endpoint)
      : UdpCanBus(std::move(name), endpoint, Options{}) {}
  UdpCanBus(std::string name, const UdpEndpoint& endpoint, Options options);
  ~UdpCanBus() override;
  UdpCanBus(const UdpCanBus&) = delete;
  UdpCanBus& operator=(const UdpCanBus&) = delete;

  [[nodiscard]] std::string_view name() const noexcept override { return name_; }
  [[nodiscard]] SendResult send(const CanFrame& frame) noexcept override;
  [[nodiscard]] bool receive(CanFrame& frame) noexcept override;
  [[nodiscard]] bool wait_readable(std::chrono::nanoseconds timeout) noexcept override;
  [[nodiscard]] bool poll_event(BusEvent& event) noexcept override;
  void set_filters(std::span<const CanFilter> filters) override;

  // "udp://127.0.0.1:20000?local=20001"
  [[nodiscard]] const std::string& endpoint_text() const noexcept { return endpoint_text_; }
  [[nodiscard]] int fd() const noexcept { return fd_; }

  struct Counters {
    std::uint64_t packets_sent = 0;
    std::uint64_t packets_received = 0;
    std::uint64_t frames_received = 0;  // standard frames that passed the filters
    std::uint64_t malformed_packets = 0;
    std::uint64_t packets_missing = 0;   // gaps in the peer's sequence numbers
    std::uint64_t frames_ignored = 0;    // extended, FD, bad length or id
    std::uint64_t unanswered_sends = 0;  // ICMP port unreachable: nobody at HOST:PORT
    std::uint64_t events_lost = 0;
  };
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }

 private:
  bool read_one() noexcept;  // false when nothing more is readable now
  void accept(const cannelloni::DecodedFrame& d) noexcept;
  void raise(BusEventKind kind, std::uint32_t detail) noexcept;
  [[nodiscard]] bool passes(const CanFrame& frame) const noexcept;

  std::string name_;
  std::string endpoint_text_;
  int fd_ = -1;
  std::uint8_t tx_seq_ = 0;
  bool rx_seq_known_ = false;
  std::uint8_t rx_next_seq_ = 0;
  std::array<std::uint8_t, cannelloni::kHeaderBytes + cannelloni::kFrameHeaderBytes + kMaxDlc>
      tx_packet_{};
  std::vector<std::uint8_t> rx_packet_;
  std::vector<cannelloni::DecodedFrame> rx_frames_;
  std::vector<CanFilter> filters_;
  detail::FixedRing<CanFrame> stash_;
  detail::FixedRing<BusEvent> events_;
  Counters counters_;
};

}  // namespace krhr::can
