#pragma once

#include <chrono>

namespace krhr::sim {

// Timing of the simulated drives on their buses (the `sim` section: drive_sync_latency_us).
// The bus itself needs no settings: its frames take their exact bit times at the bitrate of
// the drive plan.
struct SimBusTiming {
  // From the end of a SYNC to the drives' TPDOs being queued (SimDriveConfig explains the
  // default: one 25 kHz current-control period of the EPOS4).
  std::chrono::nanoseconds drive_sync_latency = std::chrono::microseconds(40);
};

}  // namespace krhr::sim
