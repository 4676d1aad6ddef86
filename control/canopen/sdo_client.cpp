#include "control/canopen/sdo_client.hpp"

#include <algorithm>
#include <cstdio>

#include "control/canopen/cob_id.hpp"
#include "control/canopen/sdo_abort.hpp"
#include "control/canopen/sdo_transfer.hpp"

namespace krhr::canopen {
namespace {
std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", static_cast<unsigned>(v));
  return buf;
}

std::string_view send_failure_text(can::SendResult r) {
  switch (r) {
    case can::SendResult::kOk:
      return "ok";
    case can::SendResult::kTxQueueFull:
      return "transmit queue full";
    case can::SendResult::kBusOff:
      return "bus-off";
    case can::SendResult::kError:
      return "send error";
  }
  return "send error";
}
}  // namespace

std::string format_object(std::uint16_t index, std::uint8_t subindex) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04X:%02X", static_cast<unsigned>(index),
                static_cast<unsigned>(subindex));
  return buf;
}

SdoClient::SdoClient(can::CanBus& bus, std::uint8_t node_id, Clock& clock,
                     std::chrono::nanoseconds timeout)
    : bus_(bus), node_id_(node_id), clock_(clock), timeout_(timeout) {
  if (!is_valid_node_id(node_id)) {
    throw std::invalid_argument("SDO client: node id " + std::to_string(node_id) +
                                " is not allowed (1..127)");
  }
}

std::string SdoClient::describe(std::uint16_t index, std::uint8_t subindex) const {
  return "node " + std::to_string(node_id_) + " on " + std::string(bus_.name()) + ", object " +
         format_object(index, subindex);
}

std::vector<std::uint8_t> SdoClient::upload(std::uint16_t index, std::uint8_t subindex,
                                            bool* size_known) {
  SdoTransfer transfer = SdoTransfer::upload(node_id_, index, subindex);
  run(transfer, "SDO upload");
  if (size_known != nullptr) *size_known = transfer.segmented() || transfer.size_indicated();
  return transfer.data();
}

void SdoClient::download(std::uint16_t index, std::uint8_t subindex,
                         std::span<const std::uint8_t> data) {
  SdoTransfer transfer = SdoTransfer::download(node_id_, index, subindex,
                                               std::vector<std::uint8_t>(data.begin(), data.end()));
  run(transfer, "SDO download");
}

void SdoClient::run(SdoTransfer& transfer, const char* what) {
  const can::CanFrame first = transfer.first_request();
  const std::uint16_t index = load_le<std::uint16_t>(&first.data[1]);
  const std::uint8_t subindex = first.data[3];
  const auto fail = [&](const std::string& why, std::uint32_t code) -> void {
    throw SdoError(std::string(what) + " " + describe(index, subindex) + ": " + why, code);
  };
  const auto send = [&](const can::CanFrame& f) {
    const can::SendResult r = bus_.send(f);
    if (r != can::SendResult::kOk) {
      fail("could not send the request (" + std::string(send_failure_text(r)) + ")", kAbortGeneral);
    }
  };

  if (keep_alive_) keep_alive_();
  send(first);
  std::chrono::nanoseconds deadline = clock_.now() + timeout_;
  for (;;) {
    can::CanFrame rx;
    while (bus_.receive(rx)) {
      if (rx.id != kSdoTxBase + node_id_ || rx.rtr) {
        if (sink_) sink_(rx);
        continue;
      }
      const SdoStep step = transfer.on_response(rx);
      switch (step.kind) {
        case SdoStep::Kind::kDone:
          return;
        case SdoStep::Kind::kSend:
          send(step.frame);
          deadline = clock_.now() + timeout_;
          break;
        case SdoStep::Kind::kAborted:
          if (step.aborted_by_server) {
            fail("aborted by the node with " + hex32(step.abort_code) + " (" +
                     std::string(sdo_abort_text(step.abort_code)) + ")",
                 step.abort_code);
          }
          (void)bus_.send(step.frame);
          fail("aborted by the host with " + hex32(step.abort_code) + " (" +
                   std::string(sdo_abort_text(step.abort_code)) + ")",
               step.abort_code);
      }
    }
    const std::chrono::nanoseconds now = clock_.now();
    if (now >= deadline) {
      (void)bus_.send(transfer.abort_frame(kAbortTimeout));
      const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(timeout_).count();
      fail("no answer within " + std::to_string(ms) + " ms; sent abort " + hex32(kAbortTimeout) +
               " (" + std::string(sdo_abort_text(kAbortTimeout)) + ")",
           kAbortTimeout);
    }
    std::chrono::nanoseconds wait = deadline - now;
    if (keep_alive_) {
      keep_alive_();
      if (keep_alive_period_.count() > 0) wait = std::min(wait, keep_alive_period_);
    }
    (void)bus_.wait_readable(wait);
  }
}

void SdoClient::throw_size_mismatch(std::uint16_t index, std::uint8_t subindex, std::size_t got,
                                    std::size_t expected) const {
  throw SdoError("SDO upload " + describe(index, subindex) + ": the node sent " +
                     std::to_string(got) + " bytes, expected " + std::to_string(expected),
                 kAbortLengthMismatch);
}

}  // namespace krhr::canopen
