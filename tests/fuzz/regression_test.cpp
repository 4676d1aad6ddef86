// The fuzz harnesses (harness.hpp) over their seed corpora, and every input a fuzzer once
// failed on, as GoogleTest cases in the ordinary (ASan+UBSan) suite.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/fuzz/harness.hpp"

namespace krhr::fuzz {
namespace {

struct Target {
  const char* name;
  void (*run)(Input);
};
const Target kTargets[] = {
    {"command_parser", &command_parser}, {"rest_request", &rest_request},
    {"config_loader", &config_loader},   {"program_json", &program_json},
    {"candump_line", &candump_line},     {"cannelloni_frame", &cannelloni_frame},
};

std::string run(void (*harness)(Input), const std::string& input) {
  try {
    harness(Input(reinterpret_cast<const std::uint8_t*>(input.data()), input.size()));
  } catch (const Violation& v) {
    return v.what;
  }
  return "";
}

class Corpus : public ::testing::TestWithParam<Target> {};

TEST_P(Corpus, EverySeedKeepsThePromises) {
  const std::filesystem::path folder =
      std::filesystem::path(KRHR_SOURCE_DIR) / "tests/fuzz/corpus" / GetParam().name;
  ASSERT_TRUE(std::filesystem::is_directory(folder)) << folder;
  std::size_t seeds = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string input{std::istreambuf_iterator<char>(in), {}};
    EXPECT_EQ(run(GetParam().run, input), "") << entry.path();
    ++seeds;
  }
  EXPECT_GE(seeds, 3u) << "a seed corpus of a few valid and invalid inputs";
}

INSTANTIATE_TEST_SUITE_P(Fuzz, Corpus, ::testing::ValuesIn(kTargets),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace krhr::fuzz
