#include "control/can/socketcan_codec.hpp"

#include <linux/can/error.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace krhr::can {
namespace {

class EventList {
 public:
  explicit EventList(ErrorFrameEvents& out) : out_(out) {}
  void add(BusEventKind kind, std::uint32_t class_bit, std::uint8_t primary = 0,
           std::uint8_t secondary = 0) noexcept {
    if (out_.count == ErrorFrameEvents::kMaxEvents) return;
    const std::uint32_t detail =
        (class_bit & 0xFFFFu) | (std::uint32_t{primary} << 16) | (std::uint32_t{secondary} << 24);
    out_.events[out_.count++] = BusEvent{kind, detail};
  }

 private:
  ErrorFrameEvents& out_;
};

void decode_controller(const ::can_frame& f, EventList& list) noexcept {
  const std::uint8_t status = f.data[1];
  const std::uint8_t counter =
      (f.can_id & CAN_ERR_CNT) != 0 ? std::max(f.data[6], f.data[7]) : std::uint8_t{0};
  const auto add = [&](BusEventKind kind) { list.add(kind, CAN_ERR_CRTL, status, counter); };
  if (status == CAN_ERR_CRTL_UNSPEC) add(BusEventKind::kErrorWarning);
  if ((status & CAN_ERR_CRTL_RX_OVERFLOW) != 0) add(BusEventKind::kRxOverflow);
  if ((status & CAN_ERR_CRTL_TX_OVERFLOW) != 0) add(BusEventKind::kTxQueueFull);
  if ((status & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) {
    add(BusEventKind::kErrorWarning);
  }
  if ((status & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
    add(BusEventKind::kErrorPassive);
  }
  if ((status & CAN_ERR_CRTL_ACTIVE) != 0) add(BusEventKind::kBusRestarted);
}

}  // namespace

bool to_linux_frame(const CanFrame& in, ::can_frame& out) noexcept {
  if (in.id > kMaxStandardId || in.dlc > kMaxDlc) return false;
  ::can_frame f{};
  f.can_id = in.id | (in.rtr ? CAN_RTR_FLAG : 0u);
  f.len = in.dlc;
  if (!in.rtr) std::copy_n(in.data.begin(), in.dlc, f.data);
  out = f;
  return true;
}

LinuxFrameKind from_linux_frame(const ::can_frame& in, CanFrame& out) noexcept {
  if ((in.can_id & CAN_ERR_FLAG) != 0) return LinuxFrameKind::kError;
  if ((in.can_id & CAN_EFF_FLAG) != 0) return LinuxFrameKind::kExtended;
  if (in.len > kMaxDlc) return LinuxFrameKind::kBadLength;
  CanFrame f;
  f.id = in.can_id & CAN_SFF_MASK;
  f.rtr = (in.can_id & CAN_RTR_FLAG) != 0;
  f.dlc = in.len;
  if (!f.rtr) std::copy_n(in.data, in.len, f.data.begin());
  out = f;
  return LinuxFrameKind::kData;
}

std::vector<::can_filter> make_raw_filters(std::span<const CanFilter> filters) {
  if (filters.size() > CAN_RAW_FILTER_MAX) {
    throw std::invalid_argument("CAN filters: " + std::to_string(filters.size()) +
                                " given, at most " + std::to_string(CAN_RAW_FILTER_MAX) +
                                " allowed");
  }
  std::vector<::can_filter> raw;
  if (filters.empty()) {
    // EFF flag in the mask, not in the id: every standard-id frame and only those.
    raw.push_back(::can_filter{0, CAN_EFF_FLAG});
    return raw;
  }
  raw.reserve(filters.size());
  for (std::size_t i = 0; i < filters.size(); ++i) {
    const CanFilter& f = filters[i];
    if (f.id > kMaxStandardId || f.mask > kMaxStandardId) {
      throw std::invalid_argument("CAN filter " + std::to_string(i) + ": id " +
                                  std::to_string(f.id) + " / mask " + std::to_string(f.mask) +
                                  " outside the 11-bit range 0..2047");
    }
    raw.push_back(::can_filter{f.id, f.mask | CAN_EFF_FLAG});
  }
  return raw;
}

ErrorFrameEvents decode_error_frame(const ::can_frame& f) noexcept {
  ErrorFrameEvents out;
  if ((f.can_id & CAN_ERR_FLAG) == 0) return out;
  EventList list(out);
  const canid_t cls = f.can_id & CAN_ERR_MASK;
  if ((cls & CAN_ERR_TX_TIMEOUT) != 0) list.add(BusEventKind::kNoAck, CAN_ERR_TX_TIMEOUT);
  if ((cls & CAN_ERR_LOSTARB) != 0) {
    list.add(BusEventKind::kLostArbitration, CAN_ERR_LOSTARB, f.data[0]);
  }
  if ((cls & CAN_ERR_CRTL) != 0) decode_controller(f, list);
  if ((cls & CAN_ERR_PROT) != 0) {
    list.add(BusEventKind::kProtocolError, CAN_ERR_PROT, f.data[2], f.data[3]);
  } else if ((cls & CAN_ERR_BUSERROR) != 0) {
    list.add(BusEventKind::kProtocolError, CAN_ERR_BUSERROR);
  }
  if ((cls & CAN_ERR_TRX) != 0) list.add(BusEventKind::kTransceiverError, CAN_ERR_TRX, f.data[4]);
  if ((cls & CAN_ERR_ACK) != 0) list.add(BusEventKind::kNoAck, CAN_ERR_ACK);
  if ((cls & CAN_ERR_BUSOFF) != 0) list.add(BusEventKind::kBusOff, CAN_ERR_BUSOFF);
  if ((cls & CAN_ERR_RESTARTED) != 0) list.add(BusEventKind::kBusRestarted, CAN_ERR_RESTARTED);
  return out;
}

std::string describe_open_failure(std::string_view interface_name, std::string_view step, int err) {
  std::string message = "cannot open CAN interface '" + std::string(interface_name) +
                        "': " + std::string(step) + " failed: " + std::strerror(err);
  if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) {
    message +=
        " (this kernel has no SocketCAN support for PF_CAN raw sockets; load the can and can_raw "
        "modules, or run without --can to use the simulation)";
  } else if (err == ENODEV || err == ENXIO) {
    message +=
        " (no such network interface; list them with 'ip link show type can' or create a "
        "virtual one: 'ip link add dev " +
        std::string(interface_name) + " type vcan')";
  }
  return message;
}

}  // namespace krhr::can
