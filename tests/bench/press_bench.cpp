// Real-time factor of the press model (issue 5): press seconds simulated per wall second, one
// core, for the twin's default case (cases/axial-673K-2.54mm_s-tabulated.toml: the seed's axial
// test, 400 C, 2.54 mm/s, to 50 % height, 4 particles across the radius) as the axisymmetric
// model it is, and the same billet as a full 3-D model (h = 1.05 dx, as the 3-D tests use). One
// iteration is one whole stroke from the reference state (Reset, then AdvanceTo in the twin's
// 10 ms steps of a 100 Hz press). The counter real_time_factor is the figure; goal >= 10 for the
// axisymmetric model.
#include <benchmark/benchmark.h>

#include <cmath>

#include "solver/sim/case.hpp"

namespace forgetwin::solver {
namespace {

constexpr double kSampleInterval = 0.01;  // [s], a 100 Hz press

sim::Case DefaultCase() {
  return sim::ReadCase(std::string(FORGETWIN_SOURCE_DIR) +
                       "/cases/axial-673K-2.54mm_s-tabulated.toml");
}

template <int Dim>
void RunStrokes(benchmark::State& bench, const sim::Case& c) {
  PressModel<double, Dim> press(c.press);
  const double end_time = c.run.end_stroke / c.run.ram_speed;
  const auto samples = static_cast<int>(std::ceil(end_time / kSampleInterval));
  for (auto _ : bench) {
    press.Reset(c.press.initial_temperature);
    for (int k = 1; k <= samples; ++k) {
      const double t = std::min(end_time, k * kSampleInterval);
      press.AdvanceTo(t, c.run.ram_speed * t);
    }
    benchmark::DoNotOptimize(press.Outputs().load_top);
  }
  bench.counters["real_time_factor"] = benchmark::Counter(
      end_time * static_cast<double>(bench.iterations()), benchmark::Counter::kIsRate);
  bench.counters["particles"] = static_cast<double>(press.particles().size());
  bench.counters["steps_per_stroke"] = end_time / press.time_step();
}

void BM_AxialCaseAxisymmetric(benchmark::State& bench) {
  RunStrokes<2>(bench, DefaultCase());
}

void BM_AxialCaseFull3D(benchmark::State& bench) {
  sim::Case c = DefaultCase();
  c.press.billet.model = BilletModel::kFull3D;
  c.press.solver.kernel.h_over_dx = 1.05;
  RunStrokes<3>(bench, c);
}

BENCHMARK(BM_AxialCaseAxisymmetric)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AxialCaseFull3D)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace forgetwin::solver

BENCHMARK_MAIN();
