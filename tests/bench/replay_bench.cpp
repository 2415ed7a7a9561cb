// Replay speed (issue 7): wall time of the whole replay of the 673 K log (5.9 s of press time,
// 100 Hz) through the twin with the calibrated case, reading the log included. Goal: < 0.6 s
// (ten times real time) on one core. Argument: the press seconds replayed (0 = the whole log);
// the smoke run uses 1 s.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <vector>

#include "replay/forge_replay/replay_run.hpp"
#include "solver/sim/case.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kSource = FORGETWIN_SOURCE_DIR;

void BM_Replay673K(benchmark::State& state) {
  const auto press_case =
      forgetwin::sim::ReadCase(kSource / "cases/axial-673K-2.54mm_s-calibrated.toml");
  const fs::path log = kSource / "tests/data/press-logs/axial-7075-673K-2.54mm_s.csv";
  const double end_s = static_cast<double>(state.range(0));
  double press_s = 0;
  for (auto _ : state) {
    std::vector<forgetwin::lcmt_press_measurement> m = forgetwin::replay::ReadMeasurements(log);
    if (end_s > 0) {
      std::erase_if(m, [&](const auto& x) { return static_cast<double>(x.utime) * 1e-6 >= end_s; });
    }
    const auto run = forgetwin::replay::RunReplay(press_case.press, m);
    press_s = run.last_time_s - run.first_time_s;
    benchmark::DoNotOptimize(run.rows.data());
  }
  state.counters["press_s"] = press_s;
}
BENCHMARK(BM_Replay673K)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
