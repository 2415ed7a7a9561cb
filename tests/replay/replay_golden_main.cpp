// forge-replay-golden: the bit-identity probe of the fixed-point replay (issue 13).
//
// Replays the start of a CSV press log through the twin's own core, as forge-replay does
// (replay::RunReplay with the case's scalar and forge-replay's default twin configuration), and
// prints predictions.csv. It needs no LCM library and no SUNDIALS (thermal.cpp is built with
// FORGETWIN_WITHOUT_SUNDIALS: explicit heat only), so that it builds with any compiler for any
// CPU (tests/replay/CMakeLists.txt: GCC -O0, Clang -O2, aarch64 under qemu); with the fixed-point
// case every build must print tests/golden/replay-673K-first2s-fixed-predictions.csv, the file
// test_fixed_golden_replay checks forge-replay's own output against.
//
//   forge-replay-golden --case FILE --log FILE.csv --until SECONDS [--load-bits] [--compare FILE]
#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "replay/forge_replay/outputs.hpp"
#include "replay/forge_replay/replay_run.hpp"
#include "solver/sim/case.hpp"
#include "tests/support/golden_text.hpp"
#include "twin/measurement_conversion.hpp"

namespace {

constexpr const char* kProgram = "forge-replay-golden";

void PrintHelp() {
  std::printf(
      "usage: forge-replay-golden --case FILE --log FILE.csv --until SECONDS [--load-bits]\n"
      "                           [--compare FILE]\n"
      "Replays the samples of a CSV press log before press time SECONDS through the twin (the\n"
      "case's scalar, forge-replay's default configuration) and prints predictions.csv.\n"
      "Built without LCM and SUNDIALS, for every compiler and CPU; in fixed point every build\n"
      "must print the same bytes.\n"
      "  --case FILE     the press case (TOML), e.g.\n"
      "                  cases/axial-673K-2.54mm_s-tabulated-fixed.toml\n"
      "  --log FILE      the press log (CSV, ../shared/data/README.md's format)\n"
      "  --until S       replay the samples before press time S [s] (> 0)\n"
      "  --load-bits     print the predicted loads' bits instead (time [s], load [N] in C's\n"
      "                  %%a), to see where two builds in double first differ: predictions.csv's\n"
      "                  six decimals hide differences of the last bits\n"
      "  --compare FILE  compare with FILE: exit 0 if identical, else print the first\n"
      "                  differing line and exit 1\n");
}

// The log's samples before press time `until_s` [s]: the rows WriteLogPrefix() keeps
// (tests/replay/replay_test_support.hpp), up to the first at or after `until_s`.
std::vector<forgetwin::lcmt_press_measurement> Prefix(
    std::vector<forgetwin::lcmt_press_measurement> all, double until_s) {
  std::size_t keep = 0;
  while (keep < all.size() && forgetwin::twin::UtimeToTime(all[keep].utime) < until_s)
    ++keep;
  all.resize(keep);
  return all;
}

// One line per predicted sample: press time [s] and the predicted load [N], exact (hex float).
std::string LoadBits(const forgetwin::replay::ReplayRun& run) {
  std::string text = "time_s,predicted_load_N_hex\n";
  char line[96];
  for (const forgetwin::replay::ReplayRow& row : run.rows) {
    if (!forgetwin::replay::HasPrediction(row.status)) continue;
    std::snprintf(line, sizeof line, "%.6f,%a\n", row.time_s, row.predicted_load_N);
    text += line;
  }
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  std::string case_path, log_path, compare;
  double until_s = std::nan("");
  bool load_bits = false;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--help" || arg == "-h") {
      PrintHelp();
      return 0;
    }
    if (arg == "--load-bits") {
      load_bits = true;
      continue;
    }
    if (a + 1 >= argc) {
      std::fprintf(stderr, "%s: '%s' without a value, or unknown (see --help)\n", kProgram,
                   argv[a]);
      return 2;
    }
    const std::string value = argv[++a];
    if (arg == "--case") {
      case_path = value;
    } else if (arg == "--log") {
      log_path = value;
    } else if (arg == "--compare") {
      compare = value;
    } else if (arg == "--until") {
      try {
        until_s = std::stod(value);
      } catch (const std::exception&) {
        until_s = std::nan("");
      }
    } else {
      std::fprintf(stderr, "%s: unknown argument '%s' (see --help)\n", kProgram, arg.c_str());
      return 2;
    }
  }
  if (case_path.empty() || log_path.empty() || !(until_s > 0)) {
    std::fprintf(stderr, "%s: --case, --log and --until (> 0 s) are required (see --help)\n",
                 kProgram);
    return 2;
  }
  std::string text;
  try {
    using namespace forgetwin;
    const sim::Case press_case = sim::ReadCase(case_path);
    const std::vector<lcmt_press_measurement> samples =
        Prefix(replay::ReadCsvMeasurements(log_path), until_s);
    if (samples.empty()) {
      std::fprintf(stderr, "%s: %s: no sample before %g s\n", kProgram, log_path.c_str(), until_s);
      return 2;
    }
    replay::ReplayRun run;
    try {
      run = replay::RunReplay(press_case.press, samples, nullptr,
                              replay::ReplayTwinConfig(press_case, {}));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(case_path + ": " + e.what());  // as forge-replay says it
    }
    text = load_bits ? LoadBits(run) : replay::FormatPredictionsCsv(run.rows, run.estimated);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 2;
  }
  if (compare.empty()) {
    std::fputs(text.c_str(), stdout);
    return 0;
  }
  return forgetwin::test::CompareWithGolden(text, compare, kProgram);
}
