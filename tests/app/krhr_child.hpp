#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "tests/app/cli_test_support.hpp"

extern char** environ;

namespace krhr::app::test {

// The krhr binary (KRHR_BINARY, defined by the test target) as a child process, its standard
// output and error in files `<folder>/<name>.out` and `.err`. Killed when it goes out of scope.
class KrhrChild {
 public:
  using Clock = std::chrono::steady_clock;

  KrhrChild(std::vector<std::string> args, const std::filesystem::path& folder,
            const std::string& name = "krhr")
      : out_(folder / (name + ".out")), err_(folder / (name + ".err")) {
    args.insert(args.begin(), KRHR_BINARY);
    std::vector<char*> argv;
    for (auto& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, KRHR_BINARY, &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    started_ = Clock::now();
  }
  ~KrhrChild() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      (void)wait(std::chrono::seconds(10));
    }
  }
  KrhrChild(const KrhrChild&) = delete;
  KrhrChild& operator=(const KrhrChild&) = delete;

  [[nodiscard]] bool spawned() const { return pid_ > 0; }
  [[nodiscard]] pid_t pid() const { return pid_; }
  // True while the process runs (reaps it once it has ended).
  bool running() { return poll(); }
  [[nodiscard]] std::string out() const { return slurp(out_); }
  [[nodiscard]] std::string err() const { return slurp(err_); }
  [[nodiscard]] Clock::time_point started() const { return started_; }
  void signal(int sig) const {
    if (pid_ > 0 && !status_) ::kill(pid_, sig);
  }
  void kill9() { signal(SIGKILL); }

  // Waits until standard output holds `text`; false if the process ended first or on timeout.
  bool wait_for_output(const std::string& text, std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      if (out().find(text) != std::string::npos) return true;
      if (!poll()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  // The port of "krhr: operator station at http://127.0.0.1:PORT/?token=...", once printed.
  std::optional<unsigned short> port(std::chrono::seconds timeout) {
    static const std::regex url(R"(operator station at http://127\.0\.0\.1:(\d+)/\?token=)");
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline && poll()) {
      std::smatch m;
      const std::string text = out();
      if (std::regex_search(text, m, url)) return static_cast<unsigned short>(std::stoi(m[1]));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return std::nullopt;
  }

  // The exit code (-signal if killed); nothing on timeout.
  std::optional<int> wait(std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (poll()) {
      if (Clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return status_;
  }

 private:
  bool poll() {
    if (status_ || pid_ <= 0) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) != pid_) return true;
    status_ = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    return false;
  }

  std::filesystem::path out_, err_;
  pid_t pid_ = -1;
  std::optional<int> status_;
  Clock::time_point started_;
};

}  // namespace krhr::app::test
