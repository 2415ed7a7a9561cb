// Particle-steps per second of TlsphSolver::Step() on one core, for the seed's billet
// (25.4 mm x 25.4 mm cylinder): 3-D and axisymmetric at the same spacing, float, double and the
// fixed-point Fixed (issue 13; in its mm-ms-g units, solver/scalar/model_units.hpp).
// items_per_second is the figure (particle-steps / s). The argument is particles across the
// radius: 9 gives 4,608 particles in 3-D (dx = 1.41 mm).
#include <benchmark/benchmark.h>

#include "solver/explicit/tlsph.hpp"

namespace forgetwin::solver {
namespace {

// SI -> the scalar's units: mm, MPa and g/mm^3 for fixed point, SI for float and double.
template <typename S>
constexpr double kLengthUnit = ScalarTraits<S>::kFixedPoint ? 1e3 : 1;
template <typename S>
constexpr double kStressUnit = ScalarTraits<S>::kFixedPoint ? 1e-6 : 1;

template <typename S>
Material<S> Aluminium() {
  Material<S> m;
  m.density = S(2810 * kStressUnit<S>);  // kg/m^3 -> g/mm^3 is the same 1e-6
  m.youngs_modulus = S(70e9 * kStressUnit<S>);
  m.poisson_ratio = S(0.33);
  return m;
}

template <typename S, int Dim>
void RunSteps(benchmark::State& bench, const ReferenceParticles<S, Dim>& particles,
              SolverConfig<S> config) {
  TlsphSolver<S, Dim> solver(particles, Aluminium<S>(), config);
  // A small compressive velocity field so that the stress is not zero.
  solver.SetInitialState([](const Vec<S, Dim>&) { return Vec<S, Dim>::Zero(); },
                         [](const Vec<S, Dim>& X) {
                           Vec<S, Dim> v = Vec<S, Dim>::Zero();
                           v[Dim - 1] = S(-0.1) * X[Dim - 1] / S(0.0254 * kLengthUnit<S>);
                           return v;
                         });
  const S dt = solver.StableTimeStep();
  for (auto _ : bench) {
    solver.Step(dt);
    benchmark::DoNotOptimize(solver.state().f.data());
  }
  bench.SetItemsProcessed(bench.iterations() * static_cast<std::int64_t>(solver.size()));
  bench.counters["particles"] = static_cast<double>(solver.size());
  bench.counters["neighbours"] =
      static_cast<double>(solver.model().pair_count()) / static_cast<double>(solver.size());
}

template <typename S>
void BM_Step_3D(benchmark::State& bench) {
  const auto n = static_cast<int>(bench.range(0));
  const S radius = S(0.0127 * kLengthUnit<S>), dx = radius / S(n);
  SolverConfig<S> config;
  config.kernel.h_over_dx = S(1.05);
  RunSteps<S, 3>(bench, MakeCylinder3D<S>(radius, S(2) * radius, dx), config);
}

template <typename S>
void BM_Step_Axisym(benchmark::State& bench) {
  const auto n = static_cast<int>(bench.range(0));
  const S radius = S(0.0127 * kLengthUnit<S>), dx = radius / S(n);
  RunSteps<S, 2>(bench, MakeAxisymmetricCylinder<S>(radius, S(2) * radius, dx), SolverConfig<S>{});
}

// The same 4,608-particle billet on 1 and 2 threads (SolverConfig::threads); wall-clock time,
// since the workers' CPU time is not the caller's.
template <typename S>
void BM_Step_3D_Threads(benchmark::State& bench) {
  const S radius = S(0.0127 * kLengthUnit<S>), dx = radius / S(9);
  SolverConfig<S> config;
  config.kernel.h_over_dx = S(1.05);
  config.threads = static_cast<int>(bench.range(0));
  RunSteps<S, 3>(bench, MakeCylinder3D<S>(radius, S(2) * radius, dx), config);
}

BENCHMARK(BM_Step_3D<double>)->Name("BM_Step_3D_double")->Arg(9)->Arg(2);
BENCHMARK(BM_Step_3D<float>)->Name("BM_Step_3D_float")->Arg(9)->Arg(2);
BENCHMARK(BM_Step_Axisym<double>)->Name("BM_Step_Axisym_double")->Arg(9)->Arg(2);
BENCHMARK(BM_Step_Axisym<float>)->Name("BM_Step_Axisym_float")->Arg(9)->Arg(2);
BENCHMARK(BM_Step_3D_Threads<double>)
    ->Name("BM_Step_3D_double_threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime();
BENCHMARK(BM_Step_3D_Threads<float>)
    ->Name("BM_Step_3D_float_threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime();
BENCHMARK(BM_Step_3D<Fixed>)->Name("BM_Step_3D_fixed")->Arg(9)->Arg(2);
BENCHMARK(BM_Step_Axisym<Fixed>)->Name("BM_Step_Axisym_fixed")->Arg(9)->Arg(2);

}  // namespace
}  // namespace forgetwin::solver

BENCHMARK_MAIN();
