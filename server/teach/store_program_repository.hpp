#pragma once

#include <filesystem>
#include <mutex>

#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "server/teach/program_repository.hpp"

namespace krhr::server {

// Programs in the session database, over a connection of their own (io threads share it
// under a mutex).
class StoreProgramRepository final : public ProgramRepository {
 public:
  explicit StoreProgramRepository(const std::filesystem::path& db_path) : store_(db_path) {}

  std::int64_t save(std::string_view name, std::span<const store::Waypoint> waypoints) override {
    std::lock_guard lock(mutex_);
    return store_.save_program(name, waypoints);
  }

  std::optional<store::Program> load(std::string_view name) override {
    std::lock_guard lock(mutex_);
    try {
      return store_.load_program(name);
    } catch (const store::NotFoundError&) {
      return std::nullopt;
    }
  }

 private:
  std::mutex mutex_;
  store::SessionStore store_;
};

}  // namespace krhr::server
