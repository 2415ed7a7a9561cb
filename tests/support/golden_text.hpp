// The golden comparison of the bit-identity probes (forge-fixed-golden, forge-replay-golden):
// header-only and standard C++ only, so that the probes build with any compiler for any CPU.
#pragma once

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace forgetwin::test {

// Compares `text` with the file `golden_path` byte for byte. Returns 0 when identical (and says
// so), 1 when not (and prints the first line that differs, both versions), 2 when the file cannot
// be read (on stderr, with `program` and the path).
inline int CompareWithGolden(const std::string& text, const std::string& golden_path,
                             const char* program) {
  std::ifstream file(golden_path, std::ios::binary);
  if (!file) {
    std::fprintf(stderr, "%s: --compare '%s': cannot read the file\n", program,
                 golden_path.c_str());
    return 2;
  }
  std::stringstream golden_stream;
  golden_stream << file.rdbuf();
  const std::string golden = golden_stream.str();
  if (golden == text) {
    std::printf("identical to %s (%zu bytes)\n", golden_path.c_str(), text.size());
    return 0;
  }
  std::istringstream got(text), want(golden);
  std::string g, w;
  for (int n = 1;; ++n) {
    const bool more_g = static_cast<bool>(std::getline(got, g));
    const bool more_w = static_cast<bool>(std::getline(want, w));
    if (!more_g && !more_w) break;
    if (g != w || more_g != more_w) {
      std::printf("differs from %s first at line %d:\n  golden: %s\n  this:   %s\n",
                  golden_path.c_str(), n, more_w ? w.c_str() : "(end)",
                  more_g ? g.c_str() : "(end)");
      break;
    }
  }
  return 1;
}

}  // namespace forgetwin::test
