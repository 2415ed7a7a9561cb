// The fixed-point replay's golden (issue 13): the 673 K log's first 2 s through the twin in
// fixed point (cases/axial-673K-2.54mm_s-tabulated-fixed.toml) gives predictions.csv byte for
// byte as committed. Label unit, so that both the release build (GCC -O3) and the sanitizer
// build (GCC -O1, ASan + UBSan) must produce the same file; forge-replay-golden prints it built
// by GCC -O0 and -O2, Clang and aarch64 GCC (replay_golden_*, tests/replay/CMakeLists.txt).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "replay/forge_replay/forge_replay.hpp"
#include "replay/forge_replay/outputs.hpp"
#include "tests/replay/replay_test_support.hpp"

namespace forgetwin::replay {
namespace {

namespace fs = std::filesystem;
using test::ReadFile;
using test::Scratch;
using test::WriteLogPrefix;

const fs::path kSource = FORGETWIN_SOURCE_DIR;
const fs::path kLog673 = kSource / "tests/data/press-logs/axial-7075-673K-2.54mm_s.csv";
const fs::path kTabulatedFixed673 = kSource / "cases/axial-673K-2.54mm_s-tabulated-fixed.toml";
const fs::path kGoldenFixed = kSource / "tests/golden/replay-673K-first2s-fixed-predictions.csv";

// Regenerate deliberately, in the same commit as a numerical change:
//   FORGETWIN_UPDATE_GOLDEN=1 ./test_fixed_golden_replay
TEST(ReplayGolden, FixedPointFirst2sOf673KLogMatchesCommittedPredictions) {
  const fs::path prefix = Scratch() / "axial-7075-673K-2.54mm_s-first2s.csv";
  WriteLogPrefix(kLog673, 2.0, prefix);
  const fs::path out = Scratch() / "out";
  ReplayToDirectory(kTabulatedFixed673, prefix, out);
  const std::string produced = ReadFile(out / "predictions.csv");
  if (std::getenv("FORGETWIN_UPDATE_GOLDEN") != nullptr) {
    WriteTextFile(kGoldenFixed, produced);
    std::printf("wrote %s\n", kGoldenFixed.c_str());
  }
  EXPECT_TRUE(produced == ReadFile(kGoldenFixed))
      << (out / "predictions.csv").string() << " differs from " << kGoldenFixed.string()
      << ". If the change is intended, regenerate it deliberately with\n"
      << "  FORGETWIN_UPDATE_GOLDEN=1 ./test_fixed_golden_replay";
}

}  // namespace
}  // namespace forgetwin::replay
