// The committed inputs of one fuzz target (tests/fuzz/CMakeLists.txt): every file of its seed
// corpus and of its regressions (the crashes the fuzzer found, each fixed) through the target's
// LLVMFuzzerTestOneInput, in every build, so that a fixed crash stays fixed without libFuzzer.
// The target aborts on a broken invariant and the sanitizer build catches memory errors.
// FUZZ_SUITE (the test suite's name, FuzzInputs_<target>) comes from the build.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> FilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

void RunAll(const fs::path& dir, std::size_t& count) {
  for (const fs::path& file : FilesIn(dir)) {
    std::ifstream in(file, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    SCOPED_TRACE(file.string());
    EXPECT_EQ(
        LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()),
        0);
    ++count;
  }
}

TEST(FUZZ_SUITE, SeedCorpusRunsClean) {
  std::size_t count = 0;
  RunAll(FUZZ_CORPUS_DIR, count);
  EXPECT_GT(count, 0u) << "no seed inputs in " << FUZZ_CORPUS_DIR;
}

TEST(FUZZ_SUITE, RegressionInputsRunClean) {
  std::size_t count = 0;
  RunAll(FUZZ_REGRESSIONS_DIR, count);
  RecordProperty("inputs", static_cast<int>(count));
}

}  // namespace
