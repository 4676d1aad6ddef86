#include "server/store/database_path.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>

#include "server/store/session_store.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

// Sets an environment variable for the scope of a test and restores it afterwards.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value != nullptr) {
      setenv(name, value, 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_, old_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(DefaultDatabasePath, UsesXdgDataHomeWhenItIsAbsolute) {
  const ScopedEnv xdg("XDG_DATA_HOME", "/srv/data");
  EXPECT_EQ(default_database_path(), std::filesystem::path("/srv/data/krhr/krhr.db"));
}

TEST(DefaultDatabasePath, FallsBackToTheHomeFolderWithoutXdgDataHome) {
  const ScopedEnv xdg("XDG_DATA_HOME", nullptr);
  const ScopedEnv home("HOME", "/home/robot");
  EXPECT_EQ(default_database_path(),
            std::filesystem::path("/home/robot/.local/share/krhr/krhr.db"));
}

TEST(DefaultDatabasePath, IgnoresARelativeXdgDataHome) {
  const ScopedEnv xdg("XDG_DATA_HOME", "relative/data");
  const ScopedEnv home("HOME", "/home/robot");
  EXPECT_EQ(default_database_path(),
            std::filesystem::path("/home/robot/.local/share/krhr/krhr.db"));
}

TEST(DefaultDatabasePath, OpeningTheStoreCreatesTheFolders) {
  test::TempFolder folder;
  const ScopedEnv xdg("XDG_DATA_HOME", folder.path().c_str());
  const auto file = default_database_path();
  EXPECT_FALSE(std::filesystem::exists(file.parent_path()));
  SessionStore store(file);
  EXPECT_TRUE(std::filesystem::is_regular_file(file));
}

}  // namespace
}  // namespace krhr::store
