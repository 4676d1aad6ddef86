#pragma once

// The fuzz harnesses: one function per target, taking one input. They are compiled twice: into
// the libFuzzer executables fuzz_<target> (clang, tests/fuzz/libfuzzer_main.cpp) and into the
// GoogleTest unit fuzz_regression_test (every seed of tests/fuzz/corpus/<target>/ and every
// input that once failed, tests/fuzz/regression_test.cpp).
//
// A harness feeds the input to the code under test as the network or a file would, and checks
// what came back against the interface's promises (a clear error naming what was wrong, or a
// result that survives a round trip). A broken promise throws Violation: in a fuzzer that ends
// the run as a crash (the input is saved), in the GoogleTest unit it fails the case.

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace krhr::fuzz {

using Input = std::span<const std::uint8_t>;

// Not derived from std::exception's usual families, so that no `catch (const std::exception&)`
// of the code under test could take it for its own.
struct Violation {
  std::string what;
};

[[noreturn]] inline void fail(std::string what) {
  throw Violation{std::move(what)};
}
inline void check(bool ok, std::string_view what) {
  if (!ok) fail(std::string(what));
}

inline std::string_view as_text(Input data) {
  return {reinterpret_cast<const char*>(data.data()), data.size()};
}

// WebSocket command messages (server/api/command_parser): parse_command_text.
void command_parser(Input data);
// REST requests (server/api/rest_api, session_routes, kinematics_routes): the method, the
// target with its query, the headers and the body of one request, through the router.
void rest_request(Input data);
// The robot configuration file (control/config): load_robot_config and the sections the
// binary reads at start.
void config_loader(Input data);
// Program bodies of POST/PUT /api/programs (server/api/session_routes): accepted programs
// read back equal and post again.
void program_json(Input data);
// candump log lines (control/can/can_trace): parsed lines format and parse back equal.
void candump_line(Input data);
// cannelloni UDP packets (control/can/cannelloni_codec): decode_packet; classic frames encode
// back to the same bytes.
void cannelloni_frame(Input data);
// A new target: its function here, its line in tests/fuzz/CMakeLists.txt (krhr_fuzz_targets),
// in regression_test.cpp (kTargets), a seed folder corpus/<target>/ and the README's list.

}  // namespace krhr::fuzz
