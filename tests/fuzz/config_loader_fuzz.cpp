#include <sys/mman.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "control/config/controller_config.hpp"
#include "control/config/drives_config.hpp"
#include "control/config/robot_config.hpp"
#include "control/config/sim_config.hpp"
#include "tests/fuzz/harness.hpp"

namespace krhr::fuzz {
namespace {

// The input as a file the loader opens by name (a memfd: no disk I/O per input).
class InputFile {
 public:
  InputFile() : fd_(memfd_create("krhr-fuzz-config", 0)) {
    check(fd_ >= 0, "memfd_create failed");
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  const std::string& hold(Input data) {
    check(ftruncate(fd_, 0) == 0, "ftruncate failed");
    std::size_t done = 0;
    while (done < data.size()) {
      const ssize_t n =
          pwrite(fd_, data.data() + done, data.size() - done, static_cast<off_t>(done));
      check(n > 0, "pwrite failed");
      done += static_cast<std::size_t>(n);
    }
    return path_;
  }

 private:
  int fd_;
  std::string path_;
};

// The loader's promise: a std::runtime_error whose message starts with the file name (then
// names the key and what is allowed), nothing else.
void expect_clear_error(const std::exception& e, const std::string& path) {
  check(typeid(e) == typeid(std::runtime_error),
        std::string("escaped as ") + typeid(e).name() + ": " + e.what());
  check(std::string_view(e.what()).starts_with(path + ": "),
        std::string("message does not name the file: ") + e.what());
}

}  // namespace

// The sections krhr reads at start (server/app/station_command.cpp settings_from): geometry,
// drives, sim, controller. An accepted geometry and sim section survive their round trip.
void config_loader(Input data) {
  static InputFile file;
  const std::string& path = file.hold(data);
  try {
    const config::RobotConfig robot = config::load_robot_config(path);
    (void)config::parse_drives_config(robot.raw, path);
    const auto sim = config::sim_params_from_document(robot.raw, path);
    (void)config::controller_config_from_document(robot.raw, path);

    const nlohmann::json geometry = config::geometry_to_json(robot.geometry);
    check(config::geometry_to_json(config::parse_geometry(geometry, "round trip")) == geometry,
          "geometry changed in its round trip: " + geometry.dump());
    const nlohmann::json sim_json = config::sim_params_to_json(sim);
    check(config::sim_params_to_json(config::parse_sim_section(sim_json, "round trip")) == sim_json,
          "sim section changed in its round trip: " + sim_json.dump());
  } catch (const std::exception& e) {
    expect_clear_error(e, path);
  }
}

}  // namespace krhr::fuzz
