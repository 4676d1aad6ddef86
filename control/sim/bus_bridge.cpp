#include "control/sim/bus_bridge.hpp"

namespace krhr::sim {
namespace {
constexpr std::uint32_t kSyncId = 0x080;
}  // namespace

BusBridge::BusBridge(can::VirtualBus& bus, can::CanBus& outside) : bus_(bus), outside_(outside) {
  bus_.attach(*this);
}

BusBridge::~BusBridge() {
  bus_.detach(*this);
}

void BusBridge::on_frame(can::VirtualBus& /*bus*/, const can::CanFrame& frame) noexcept {
  if (outside_.send(frame) == can::SendResult::kOk) {
    ++counters_.frames_out;
  } else {
    ++counters_.send_failures;
  }
}

std::size_t BusBridge::pump() noexcept {
  can::BusEvent event;
  while (outside_.poll_event(event))
    ++counters_.outside_events;
  std::size_t moved = 0;
  can::CanFrame frame;
  while (outside_.receive(frame)) {
    if (on_sync_ && frame.id == kSyncId && !frame.rtr) on_sync_();
    bus_.transmit_from_node(*this, frame);
    ++moved;
  }
  counters_.frames_in += moved;
  return moved;
}

}  // namespace krhr::sim
