#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "server/store/program.hpp"

namespace krhr::server {

// Where taught programs are kept (the session database; a fake in tests). Implementations are
// called from io threads and must serialise themselves.
class ProgramRepository {
 public:
  virtual ~ProgramRepository() = default;
  // Creates or replaces the program; returns its id. Throws on a storage error.
  virtual std::int64_t save(std::string_view name, std::span<const store::Waypoint> waypoints) = 0;
  // Empty when there is no program of that name.
  [[nodiscard]] virtual std::optional<store::Program> load(std::string_view name) = 0;
};

}  // namespace krhr::server
