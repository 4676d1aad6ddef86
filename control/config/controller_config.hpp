#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string_view>

#include "control/controller/controller_config.hpp"

namespace krhr::config {

// The `controller` section: initial values of the live parameters (`params`, by name), the
// payload the gravity compensation carries, the workspace box and the safety walls. Every key
// is optional (defaults: controller::ControllerConfig{}); unknown keys are refused. Throws
// std::runtime_error naming the source, the key, the value and what is allowed.
[[nodiscard]] controller::ControllerConfig controller_config_from_document(
    const nlohmann::json& document, std::string_view source_name);

}  // namespace krhr::config
