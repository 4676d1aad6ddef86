#pragma once

#include <deque>

#include "control/rt/event.hpp"
#include "control/rt/sample.hpp"
#include "server/store/writer_items.hpp"

namespace krhr::store {

// The writer's memory of the last seconds of full-rate samples (it sees every cycle through the
// ring before decimating to log_hz), from which a fault's black box is cut: the samples of the
// `span_s` seconds up to the fault. Writer thread only; nothing of this runs on the control thread.
class BlackBoxWindow {
 public:
  explicit BlackBoxWindow(double span_s = 2.0, double keep_extra_s = 1.0)
      : span_s_(span_s), keep_s_(span_s + keep_extra_s) {}

  void add(const rt::Sample& sample) {
    samples_.push_back(sample);
    while (!samples_.empty() && samples_.back().t_s - samples_.front().t_s > keep_s_) {
      samples_.pop_front();
    }
  }

  // The black box of `fault` (an event of kind kFault): samples in [t - span, t].
  [[nodiscard]] BlackBox cut(const rt::Event& fault) const {
    BlackBox box;
    box.t_fault_s = fault.t_s;
    box.fault_code = fault.code;
    box.fault_text = std::string(fault.text_view());
    for (const rt::Sample& s : samples_) {
      if (s.t_s >= fault.t_s - span_s_ && s.t_s <= fault.t_s) box.samples.push_back(s);
    }
    return box;
  }

 private:
  double span_s_;
  double keep_s_;
  std::deque<rt::Sample> samples_;
};

}  // namespace krhr::store
