#include "server/app/config_location.hpp"

#include <system_error>
#include <vector>

namespace krhr::app {

std::filesystem::path locate_data_path(const std::string& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<fs::path> candidates;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path dir = exe.parent_path();
    candidates.push_back(dir / ".." / ".." / relative);              // build/<preset>/krhr
    candidates.push_back(dir / ".." / "share" / "krhr" / relative);  // <prefix>/bin/krhr
    candidates.push_back(dir / ".." / ".." / ".." / relative);       // build/sanitizers/tsan/krhr
  }
  candidates.push_back(fs::current_path(ec) / relative);
  for (const auto& c : candidates) {
    if (fs::exists(c, ec)) return fs::weakly_canonical(c, ec);
  }
  return relative;
}

}  // namespace krhr::app
