#pragma once

// Runs the built krhr binary (path in KRHR_BINARY) as a subprocess through the shell, with a
// file as stdin, and captures stdout and the exit code.
#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

namespace krhr::app::test {

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::filesystem::path scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::random_device rd;
    auto d = std::filesystem::temp_directory_path() / ("krhr-app-test-" + std::to_string(rd()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `env`: assignments for the shell before the command, e.g. "KRHR_TOKEN=x".
inline RunResult run_krhr(const std::string& args, const std::string& stdin_text = "",
                          const std::string& env = "") {
  const auto dir = scratch_dir();
  const auto in = dir / "stdin.txt";
  const auto out = dir / "stdout.txt";
  const auto err = dir / "stderr.txt";
  std::ofstream(in) << stdin_text;
  const std::string cmd = env + " '" + KRHR_BINARY + "' " + args + " < '" + in.string() + "' > '" +
                          out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

inline std::string config_arg(const char* name = "robot.json") {
  return std::string("--config '") + KRHR_SOURCE_DIR + "/config/" + name + "'";
}

}  // namespace krhr::app::test
