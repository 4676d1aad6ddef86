#pragma once

#include <cstdint>
#include <filesystem>

namespace krhr::store {

// Disk space set aside for the end of a session: a file `<database>-reserve` of `bytes`,
// allocated at start (posix_fallocate, so the file system really holds the blocks). When the
// disk fills, the station deletes it (release()) to write what it kept back and to close the
// session with its reason; without it a full disk could not even take the closing UPDATE.
// Never throws: when there is no room for it at start, there is simply no reserve
// (reserved() false). Deleted with the object (a crash leaves it for the next start to reuse).
class StoreReserve {
 public:
  StoreReserve(const std::filesystem::path& database, std::uint64_t bytes) noexcept;
  ~StoreReserve();
  StoreReserve(const StoreReserve&) = delete;
  StoreReserve& operator=(const StoreReserve&) = delete;

  // Deletes the reserve file, giving its space back; true if there was one.
  bool release() noexcept;
  [[nodiscard]] bool reserved() const noexcept { return reserved_; }
  [[nodiscard]] const std::filesystem::path& file() const noexcept { return file_; }

 private:
  std::filesystem::path file_;
  bool reserved_ = false;
};

// What the station keeps in reserve: below the writer's resume margin (session_writer.hpp), so
// that releasing it never restarts the logging of samples into it.
inline constexpr std::uint64_t kStoreReserveBytes = 1ULL << 20;

}  // namespace krhr::store
