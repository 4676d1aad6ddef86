#pragma once

#include <algorithm>
#include <chrono>
#include <span>

#include "control/can/can_bus.hpp"
#include "control/canopen/clock.hpp"

namespace krhr::canopen {

// Set-up time: receives on every bus until `done()` or `deadline` (on `clock`), handing each
// frame to `on_frame(bus_index, frame)`. Waits on the first bus in 1 ms slices; frames of the
// others queue meanwhile.
template <typename OnFrame, typename Done>
void receive_until(std::span<can::CanBus* const> buses, Clock& clock,
                   std::chrono::nanoseconds deadline, OnFrame on_frame, Done done) {
  for (;;) {
    for (std::size_t b = 0; b < buses.size(); ++b) {
      can::CanFrame f;
      while (buses[b]->receive(f))
        on_frame(b, f);
    }
    if (done()) return;
    const std::chrono::nanoseconds now = clock.now();
    if (now >= deadline) return;
    const std::chrono::nanoseconds slice = std::chrono::milliseconds(1);
    (void)buses.front()->wait_readable(std::min(deadline - now, slice));
  }
}

}  // namespace krhr::canopen
