// libFuzzer target (issue 17): the LCM log reader (replay/presslog/lcm_log.hpp) on arbitrary
// bytes written to a scratch file (lcm::LogFile reads files only). A file that is not a log of
// press measurements must end in std::runtime_error with a message (forge-replay then exits 2);
// a crash, a hang, a sanitizer report or another exception is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "replay/presslog/lcm_log.hpp"

namespace {

const std::filesystem::path& ScratchFile() {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("forgetwin-fuzz-" + std::to_string(getpid()) + ".lcmlog");
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::FILE* file = std::fopen(ScratchFile().c_str(), "wb");
  if (file == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, file) != size) std::abort();
  std::fclose(file);
  try {
    forgetwin::presslog::PressLogReader reader(ScratchFile());
    forgetwin::presslog::PressLogEvent event;
    while (reader.Next(event)) {
    }
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).empty()) std::abort();
  }
  return 0;
}
