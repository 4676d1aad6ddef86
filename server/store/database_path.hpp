#pragma once

#include <filesystem>

namespace krhr::store {

// Where `--db` points when it is not given: $XDG_DATA_HOME/krhr/krhr.db, or
// ~/.local/share/krhr/krhr.db when XDG_DATA_HOME is unset or not absolute (as the XDG base
// directory spec says). The folders are created when the store opens the file.
// Throws StoreError if neither XDG_DATA_HOME nor a home folder is known.
[[nodiscard]] std::filesystem::path default_database_path();

}  // namespace krhr::store
