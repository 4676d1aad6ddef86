#pragma once

#include <string>
#include <vector>

#include "control/controller/params.hpp"
#include "server/store/param_store.hpp"

namespace krhr::server {

struct RestoredParams {
  controller::ParamSet values;     // what the controller starts with
  std::vector<std::string> lines;  // what was restored or kept, one line each, for the log
  int restored = 0;                // values taken from the database
};

// The live parameters at start: the configured values with those of the previous runs
// (`stored`, the database's live_params) over them. A stored value is used only if this
// station knows the parameter and the value passes the same checks as a change (range and
// the partner rules, against the result); otherwise the configured value stays and a line
// says why.
[[nodiscard]] RestoredParams restore_params(const controller::ParamSet& configured,
                                            const std::vector<store::LiveParam>& stored);

}  // namespace krhr::server
