#include "server/store/store_reserve.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <system_error>

namespace krhr::store {

StoreReserve::StoreReserve(const std::filesystem::path& database, std::uint64_t bytes) noexcept
    : file_(database.string() + "-reserve") {
  const int fd = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (fd < 0) return;
  reserved_ = ::posix_fallocate(fd, 0, static_cast<off_t>(bytes)) == 0;
  ::close(fd);
  if (!reserved_) {
    std::error_code ec;
    std::filesystem::remove(file_, ec);
  }
}

StoreReserve::~StoreReserve() {
  (void)release();
}

bool StoreReserve::release() noexcept {
  if (!reserved_) return false;
  reserved_ = false;
  std::error_code ec;
  return std::filesystem::remove(file_, ec);
}

}  // namespace krhr::store
