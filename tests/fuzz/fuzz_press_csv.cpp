// libFuzzer target (issue 17): the CSV press-log reader (replay/presslog/csv_reader.hpp) on
// arbitrary bytes. A log it cannot read must end in std::runtime_error with a message (what
// forge-replay prints before exiting 2); anything else (a crash, a sanitizer report, another
// exception) is a bug. A log it reads must hold only finite times within kMaxAbsTime_s.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

#include "replay/presslog/csv_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  forgetwin::presslog::CsvReadCounts counts;
  try {
    for (const auto& sample : forgetwin::presslog::ParsePressCsv(in, "fuzz.csv", &counts)) {
      if (!std::isfinite(sample.time_s) ||
          std::abs(sample.time_s) > forgetwin::presslog::kMaxAbsTime_s) {
        std::abort();  // the reader promises finite times within range
      }
    }
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).empty()) std::abort();  // an error must say what is wrong
  }
  return 0;
}
