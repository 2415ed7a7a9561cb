// The seed's Table 2 here (issue 8): its lateral compression (Section 6.2,
// cases/lateral-30mm_s-table1.toml: the 5313-particle hexagonal-prism billet on its side between
// penalty dies, Table 1 Johnson-Cook at 400 C, 30 mm/s) for the same number of steps in the
// total-Lagrangian press model and in the classical updated-Lagrangian one
// (solver/explicit/ulsph.hpp: neighbour search, kernel gradients and the correction every step).
// Same billet, dies, material, mass scaling and time step. The figure is the counter
// steps_per_second; the seed measured 2.54x (4 h 04 min against 1 h 36 min) for the
// total-Lagrangian scheme.
//
// One iteration advances the press by kStepsPerIteration steps, continuing the stroke from where
// the last one stopped (the first 20 iterations cover the first 12 % of the stroke, contact
// established), with the same fixed iteration count in both formulations so that they do the
// same steps. The argument 0 is the seed's case; 3 (the smoke test) the same case on a cubic
// lattice of 3 particles across the radius.
//
//   ./build/tests/bench/bench_formulations --benchmark_filter=/0/ --benchmark_repetitions=5
//
// Measured (release, 2 x 2.1 GHz, otherwise idle; medians of 5): total-Lagrangian 369 steps/s,
// updated-Lagrangian 155 steps/s, 2.38x. Where the time goes (perf): total-Lagrangian, the J2
// return and the Johnson-Cook evaluations ~45 % (the same work in both formulations), the
// pair loops the rest; updated-Lagrangian, the neighbour search ~50 %.
#include <benchmark/benchmark.h>

#include <string>

#include "solver/sim/case.hpp"

namespace forgetwin::solver {
namespace {

constexpr int kStepsPerIteration = 50;

sim::Case LateralCase(const char* file, int across) {
  sim::Case c = sim::ReadCase(std::string(FORGETWIN_SOURCE_DIR) + "/cases/" + file);
  if (across > 0) {  // a coarse cubic lattice instead of the seed's
    c.press.billet.hexagonal_spacing = 0;
    c.press.billet.layers = 0;
    c.press.billet.particles_across_radius = across;
  }
  return c;
}

template <typename Model>
void RunLateral(benchmark::State& bench, const char* file) {
  const sim::Case c = LateralCase(file, static_cast<int>(bench.range(0)));
  Model press(c.press);
  const double dt = press.time_step();
  const double end_time = c.run.end_stroke / c.run.ram_speed;
  double t = 0;
  for (auto _ : bench) {
    if (t + kStepsPerIteration * dt > end_time) {
      press.Reset(c.press.initial_temperature);
      t = 0;
    }
    t += kStepsPerIteration * dt;
    const auto report = press.AdvanceTo(t, c.run.ram_speed * t);
    if (report.status != StepStatus::kOk) {
      bench.SkipWithError(ToString(report.status));
      break;
    }
    benchmark::DoNotOptimize(press.Outputs().load_top);
  }
  bench.counters["steps_per_second"] = benchmark::Counter(
      static_cast<double>(kStepsPerIteration * bench.iterations()), benchmark::Counter::kIsRate);
  bench.counters["particles"] = static_cast<double>(press.particles().size());
  bench.counters["stroke_mm"] = 1e3 * press.Outputs().stroke;
}

void BM_LateralTotalLagrangian(benchmark::State& bench) {
  RunLateral<PressModel<double, 3>>(bench, "lateral-30mm_s-table1.toml");
}

void BM_LateralUpdatedLagrangian(benchmark::State& bench) {
  RunLateral<UlsphPressModel<double>>(bench, "lateral-30mm_s-table1-updated-lagrangian.toml");
}

BENCHMARK(BM_LateralTotalLagrangian)->Arg(0)->Iterations(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LateralUpdatedLagrangian)->Arg(0)->Iterations(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LateralTotalLagrangian)->Arg(3)->Iterations(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LateralUpdatedLagrangian)->Arg(3)->Iterations(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace forgetwin::solver

BENCHMARK_MAIN();
