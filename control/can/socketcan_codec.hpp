#pragma once

#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "control/can/can_bus.hpp"
#include "control/can/can_frame.hpp"

// The parts of SocketCanBus that need no kernel bus: conversions between krhr and Linux types,
// filter construction and error-frame decoding (linux/can/error.h).
namespace krhr::can {

// What a received `struct can_frame` turned out to be.
enum class LinuxFrameKind : std::uint8_t {
  kData,       // a classical data or remote frame with an 11-bit id: converted
  kError,      // an error frame (CAN_ERR_FLAG): decode it with decode_error_frame()
  kExtended,   // a 29-bit id (CAN_EFF_FLAG): krhr does not use them
  kBadLength,  // len above 8
};

// False (and `out` untouched) when the frame has an id above 0x7FF or a dlc above 8.
[[nodiscard]] bool to_linux_frame(const CanFrame& in, ::can_frame& out) noexcept;
// Converts only when the result is kData.
[[nodiscard]] LinuxFrameKind from_linux_frame(const ::can_frame& in, CanFrame& out) noexcept;

// CAN_RAW_FILTER entries that accept exactly the standard-id frames (data and remote) passing
// `filters`; empty `filters` accepts every standard-id frame. Throws std::invalid_argument for
// an id or mask outside 11 bits, or more than CAN_RAW_FILTER_MAX filters.
[[nodiscard]] std::vector<::can_filter> make_raw_filters(std::span<const CanFilter> filters);

// The events one error frame carries, in the order of the CAN_ERR_* class bits.
// BusEvent::detail of an error-frame event: bits 0-15 the class bit (CAN_ERR_*) that raised it,
// bits 16-23 its data byte (lost arbitration: data[0] bit; controller: data[1]; protocol:
// data[2] type; transceiver: data[4]), bits 24-31 a second byte (protocol: data[3] location;
// controller: the higher of the tx/rx error counters when CAN_ERR_CNT is set).
// Mapping: TX_TIMEOUT -> kNoAck (our frame went unacknowledged too long); CRTL rx/tx overflow ->
// kRxOverflow/kTxQueueFull, warning -> kErrorWarning, passive -> kErrorPassive, CRTL_ACTIVE ->
// kBusRestarted (error-active again), unspecified -> kErrorWarning; PROT and BUSERROR ->
// kProtocolError (once); TRX -> kTransceiverError; ACK -> kNoAck; BUSOFF -> kBusOff;
// RESTARTED -> kBusRestarted.
struct ErrorFrameEvents {
  static constexpr std::size_t kMaxEvents = 12;
  std::array<BusEvent, kMaxEvents> events{};
  std::size_t count = 0;
  [[nodiscard]] std::span<const BusEvent> view() const& noexcept { return {events.data(), count}; }
  std::span<const BusEvent> view() const&& = delete;  // would dangle
};
// No events for a frame without CAN_ERR_FLAG.
[[nodiscard]] ErrorFrameEvents decode_error_frame(const ::can_frame& frame) noexcept;

// Frames newly dropped by the socket between two SO_RXQ_OVFL counter readings (the kernel
// counter is cumulative and wraps at 2^32).
[[nodiscard]] constexpr std::uint32_t rx_overflow_delta(std::uint32_t previous,
                                                        std::uint32_t current) noexcept {
  return current - previous;
}

// The message of the exception thrown when `step` ("socket(PF_CAN)", "if_nametoindex", ...)
// failed with errno `err` while opening `interface_name`. Names the interface and says when the
// kernel has no SocketCAN support or the interface does not exist.
[[nodiscard]] std::string describe_open_failure(std::string_view interface_name,
                                                std::string_view step, int err);

}  // namespace krhr::can
