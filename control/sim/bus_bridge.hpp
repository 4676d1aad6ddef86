#pragma once

#include <cstdint>
#include <functional>

#include "control/can/can_bus.hpp"
#include "control/can/virtual_bus.hpp"

namespace krhr::sim {

// Joins a simulated bus to an outside one (a UDP tunnel, a SocketCAN interface): every frame
// the simulated nodes put on the VirtualBus goes out, and every frame that comes in is put on
// the VirtualBus as if a node there had sent it. The outside master then talks to the
// simulated drives exactly as the station's own host ports do. Allocation-free; one thread.
class BusBridge final : public can::VirtualNode {
 public:
  BusBridge(can::VirtualBus& bus, can::CanBus& outside);
  ~BusBridge() override;
  BusBridge(const BusBridge&) = delete;
  BusBridge& operator=(const BusBridge&) = delete;

  void on_frame(can::VirtualBus& bus, const can::CanFrame& frame) noexcept override;

  // Moves what has arrived outside onto the simulated bus; returns how many frames. A SYNC
  // (COB-ID 0x080) first calls the hook set with on_sync(), if any.
  std::size_t pump() noexcept;
  // Set-up time: called for every SYNC from outside, before the simulated nodes see it.
  void on_sync(std::function<void()> hook) { on_sync_ = std::move(hook); }

  struct Counters {
    std::uint64_t frames_out = 0;  // simulated bus -> outside
    std::uint64_t frames_in = 0;   // outside -> simulated bus
    std::uint64_t send_failures = 0;
    std::uint64_t outside_events = 0;  // bus events of the outside bus (see its counters)
  };
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }
  [[nodiscard]] can::CanBus& outside() noexcept { return outside_; }

 private:
  can::VirtualBus& bus_;
  can::CanBus& outside_;
  std::function<void()> on_sync_;
  Counters counters_;
};

}  // namespace krhr::sim
