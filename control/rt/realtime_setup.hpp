#pragma once

#include <string>

namespace krhr::rt {

struct RealtimeRequest {
  int priority = 80;  // SCHED_FIFO priority, 1..99
  int cpu = -1;       // pin the control thread to this CPU; -1: no affinity
  std::size_t stack_prefault_bytes = 256 * 1024;
};

// What the calling thread got. `message` says what was refused and why, for the operator.
struct RealtimeOutcome {
  bool memory_locked = false;
  bool fifo_scheduling = false;
  bool affinity_set = false;
  std::string message;
  [[nodiscard]] bool fully_realtime() const { return memory_locked && fifo_scheduling; }
};

// Locks memory (mlockall), switches the calling thread to SCHED_FIFO, pins it if asked and
// pre-faults its stack. Never throws: what is not permitted is reported.
RealtimeOutcome make_thread_realtime(const RealtimeRequest& request);

}  // namespace krhr::rt
