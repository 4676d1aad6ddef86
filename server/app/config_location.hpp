#pragma once

#include <filesystem>
#include <string>

namespace krhr::app {

// Where the station finds its files when no option names them: next to the source tree the
// binary was built from (build/<preset>/krhr -> ../../config), the installed share/krhr, a tree
// nested in a build tree (build/sanitizers/tsan/krhr -> ../../../config), or the current
// directory. Returns the first that exists, else `relative` itself.
[[nodiscard]] std::filesystem::path locate_data_path(const std::string& relative);

}  // namespace krhr::app
