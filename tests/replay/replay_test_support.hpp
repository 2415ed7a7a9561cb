// Shared helpers of the replay tests: a scratch directory per test, whole files as text, and a
// press log cut at a press time.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace forgetwin::replay::test {

namespace fs = std::filesystem;

// A scratch directory in this build tree, per test.
inline fs::path Scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(FORGETWIN_BINARY_DIR) / "tests/replay/scratch" /
                       (std::string(info->test_suite_name()) + "." + info->name());
  fs::create_directories(dir);
  return dir;
}

inline std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The comment lines, the header and the rows of `from` with time_s < `end_s`, copied as text.
inline void WriteLogPrefix(const fs::path& from, double end_s, const fs::path& to) {
  std::ifstream in(from);
  std::ofstream out(to, std::ios::trunc);
  std::string line;
  while (std::getline(in, line)) {
    const bool data = !line.empty() && line[0] != '#' && line.rfind("time_s", 0) != 0;
    if (data && std::stod(line) >= end_s) break;
    out << line << '\n';
  }
}

}  // namespace forgetwin::replay::test
