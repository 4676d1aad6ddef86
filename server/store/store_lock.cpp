#include "server/store/store_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

namespace krhr::store {
namespace {

// The command line of process `pid`, arguments separated by spaces ("" if unknown).
std::string command_line(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!text.empty() && text.back() == '\0')
    text.pop_back();
  for (char& c : text) {
    if (c == '\0') c = ' ';
  }
  if (text.size() > 200) text = text.substr(0, 197) + "...";
  return text;
}

}  // namespace

StoreLock::StoreLock(const std::filesystem::path& file) {
  if (file.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
  }
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw StoreError(file.string() + ": cannot open the database: " + std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
  const int error = errno;
  ::close(fd_);
  fd_ = -1;
  if (error != EWOULDBLOCK) {
    throw StoreError(file.string() + ": cannot lock the database: " + std::strerror(error));
  }
  const auto owner = owner_of(file);
  throw StoreInUseError(file.string() + " is in use by " +
                        owner.value_or("another process (see /proc/locks)") +
                        ": one station per database; stop that one, or give this one another "
                        "--db FILE");
}

StoreLock::~StoreLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

std::optional<std::string> StoreLock::owner_of(const std::filesystem::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return std::nullopt;
  std::ostringstream id;
  id << std::hex;
  id.width(2);
  id.fill('0');
  id << major(st.st_dev) << ':';
  id.width(2);
  id << minor(st.st_dev) << ':' << std::dec << st.st_ino;
  // Lines like "1: FLOCK  ADVISORY  WRITE 1234 08:01:5678 0 EOF".
  std::ifstream locks("/proc/locks");
  std::string line;
  while (std::getline(locks, line)) {
    std::istringstream in(line);
    std::string index, kind, mode, access, inode;
    pid_t pid = 0;
    if (!(in >> index >> kind)) continue;
    if (kind == "->") {  // a waiter: "1: -> FLOCK ..."
      continue;
    }
    if (!(in >> mode >> access >> pid >> inode)) continue;
    if (kind != "FLOCK" || inode != id.str()) continue;
    const std::string command = command_line(pid);
    return "process " + std::to_string(pid) + (command.empty() ? "" : " (" + command + ")");
  }
  return std::nullopt;
}

}  // namespace krhr::store
