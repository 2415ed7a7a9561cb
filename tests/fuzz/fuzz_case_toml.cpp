// libFuzzer target (issue 17): the case reader (solver/sim/case.hpp) on arbitrary TOML text,
// material files resolved against cases/ (so that `material_file = "materials/..."` in the seed
// corpus reads the committed materials). Bad content must end in std::runtime_error (CaseError,
// MaterialTomlError) or std::invalid_argument with a message, as forge-sim and forge-twin
// report it before exiting 2; a crash, a sanitizer report or another exception is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "solver/sim/case.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const forgetwin::sim::Case c =
        forgetwin::sim::ParseCase(text, "fuzz.toml", FORGETWIN_SOURCE_DIR "/cases");
    (void)c;
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).empty()) std::abort();
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).empty()) std::abort();
  }
  return 0;
}
