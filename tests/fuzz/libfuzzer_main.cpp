// The libFuzzer entry point of fuzz_<target>: KRHR_FUZZ_TARGET names the harness (harness.hpp).
#include <cstdio>
#include <cstdlib>

#include "tests/fuzz/harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    krhr::fuzz::KRHR_FUZZ_TARGET(krhr::fuzz::Input(data, size));
  } catch (const krhr::fuzz::Violation& v) {
    std::fprintf(stderr, "krhr fuzz: %s: %s\n", KRHR_FUZZ_TARGET_NAME, v.what.c_str());
    std::abort();
  }
  return 0;
}
