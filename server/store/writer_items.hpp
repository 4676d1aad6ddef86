#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "control/rt/sample.hpp"
#include "server/store/role.hpp"

namespace krhr::store {

// A parameter change, submitted to the SessionWriter by a non-real-time thread.
struct ParamChange {
  double t_s = 0;  // session time
  std::string name;
  double old_value = 0;
  double new_value = 0;
  std::string unit;
  Role role = Role::kOperator;
};

// The cycles before a fault at full rate, submitted to the SessionWriter by a non-real-time
// thread (whoever holds the control side's black-box copy).
struct BlackBox {
  double t_fault_s = 0;
  std::int32_t fault_code = 0;
  std::string fault_text;
  std::vector<rt::Sample> samples;  // in time order
};

}  // namespace krhr::store
