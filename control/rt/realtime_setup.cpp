#include "control/rt/realtime_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace krhr::rt {
namespace {

[[gnu::noinline]] void prefault_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 4096;
  volatile unsigned char probe[kChunk];
  probe[0] = 0;
  if (bytes > kChunk) prefault_stack(bytes - kChunk);
  (void)probe[0];
}

void append(std::string& message, const std::string& what) {
  if (!message.empty()) message += "; ";
  message += what;
}

}  // namespace

RealtimeOutcome make_thread_realtime(const RealtimeRequest& request) {
  RealtimeOutcome outcome;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    outcome.memory_locked = true;
  } else {
    append(outcome.message, std::string("mlockall refused: ") + std::strerror(errno));
  }

  sched_param param{};
  param.sched_priority = request.priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc == 0) {
    outcome.fifo_scheduling = true;
  } else {
    append(outcome.message, "SCHED_FIFO priority " + std::to_string(request.priority) +
                                " refused: " + std::strerror(rc) +
                                " (needs CAP_SYS_NICE or an rtprio limit, see README)");
  }

  if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(request.cpu, &set);
    const int arc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (arc == 0) {
      outcome.affinity_set = true;
    } else {
      append(outcome.message,
             "CPU affinity " + std::to_string(request.cpu) + " refused: " + std::strerror(arc));
    }
  }
  prefault_stack(request.stack_prefault_bytes);
  return outcome;
}

}  // namespace krhr::rt
