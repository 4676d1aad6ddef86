#include "server/store/database_path.hpp"

#include <pwd.h>
#include <unistd.h>

#include <cstdlib>

#include "server/store/store_error.hpp"

namespace krhr::store {

namespace {
std::filesystem::path home_folder() {
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') return home;
  if (const passwd* user = getpwuid(getuid()); user != nullptr && user->pw_dir != nullptr) {
    return user->pw_dir;
  }
  throw StoreError(
      "no default database: neither XDG_DATA_HOME nor HOME is set and the user has no home "
      "folder; give one with --db FILE");
}
}  // namespace

std::filesystem::path default_database_path() {
  std::filesystem::path data_home;
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg != nullptr && *xdg == '/') {
    data_home = xdg;
  } else {
    data_home = home_folder() / ".local" / "share";
  }
  return data_home / "krhr" / "krhr.db";
}

}  // namespace krhr::store
