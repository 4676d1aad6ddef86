#pragma once

#include "control/rt/event.hpp"

namespace krhr::controller {

// Where the controller reports what happened. On the control thread it is a lock-free queue:
// emit must not allocate or block.
class EventSink {
 public:
  virtual ~EventSink() = default;
  virtual void emit(const rt::Event& event) noexcept = 0;
};

}  // namespace krhr::controller
