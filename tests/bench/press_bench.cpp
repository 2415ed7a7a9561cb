// Real-time factor of the press model (issue 5): press seconds simulated per wall second, one
// core, for the twin's default case (cases/axial-673K-2.54mm_s-tabulated.toml: the seed's axial
// test, 400 C, 2.54 mm/s, to 50 % height, 4 particles across the radius) as the axisymmetric
// model it is, and the same billet as a full 3-D model (h = 1.05 dx, as the 3-D tests use). One
// iteration is one whole stroke from the reference state (Reset, then AdvanceTo in the twin's
// 10 ms steps of a 100 Hz press). The counter real_time_factor is the figure; goal >= 10 for the
// axisymmetric model.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <type_traits>

#include "solver/implicit/fixed_pattern_ldlt.hpp"
#include "solver/implicit/supernodal_ldlt.hpp"
#include "solver/sim/case.hpp"

namespace forgetwin::solver {
namespace {

constexpr double kSampleInterval = 0.01;  // [s], a 100 Hz press

sim::Case DefaultCase() {
  return sim::ReadCase(std::string(FORGETWIN_SOURCE_DIR) +
                       "/cases/axial-673K-2.54mm_s-tabulated.toml");
}

// One stroke of the case from the reference state, in the twin's 10 ms samples.
template <int Dim>
void Stroke(PressModel<double, Dim>& press, const sim::Case& c) {
  const double end_time = c.run.end_stroke / c.run.ram_speed;
  const auto samples = static_cast<int>(std::ceil(end_time / kSampleInterval));
  press.Reset(c.press.initial_temperature);
  for (int k = 1; k <= samples; ++k) {
    const double t = std::min(end_time, k * kSampleInterval);
    press.AdvanceTo(t, c.run.ram_speed * t);
  }
  benchmark::DoNotOptimize(press.Outputs().load_top);
}

template <int Dim>
void RunStrokes(benchmark::State& bench, const sim::Case& c) {
  PressModel<double, Dim> press(c.press);
  const double end_time = c.run.end_stroke / c.run.ram_speed;
  for (auto _ : bench)
    Stroke(press, c);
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

// The implicit quasi-static press model (issue 12) on the twin's implicit case
// (cases/axial-673K-2.54mm_s-tabulated-implicit.toml: heat on), args: particles across the radius,
// the friction coefficient in tenths (the target is measured at mu = 0.3; the log's
// case has 0) and the dies (0: the case's mirror dies, 1: penalty die faces, the contact that
// converges with friction). Counters: the real-time factor, increments per stroke, Newton
// iterations per increment, tangents and cut-backs (failed increments retried at half the travel)
// per stroke, residual evaluations per Newton iteration (each increment's first and the line
// search's extra ones included), and the share of the wall time in the residual, the tangent's
// assembly, the factorisation and the solves (the rest: heat, outputs, set-up of increments).
double Seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void BM_ImplicitCase(benchmark::State& bench) {
  sim::Case c = sim::ReadCase(std::string(FORGETWIN_SOURCE_DIR) +
                              "/cases/axial-673K-2.54mm_s-tabulated-implicit.toml");
  c.press.billet.particles_across_radius = static_cast<int>(bench.range(0));
  c.press.dies.friction_coefficient = 0.1 * static_cast<double>(bench.range(1));
  if (bench.range(2) == 1) c.press.dies.contact = DieContact::kPenalty;
  PressModel<double, 2> press(c.press);
  press.implicit_solver()->SetClock(&Seconds);
  const double end_time = c.run.end_stroke / c.run.ram_speed;
  std::int64_t strokes = 0;
  const double start = Seconds();
  for (auto _ : bench) {
    Stroke(press, c);
    ++strokes;
  }
  const double wall = Seconds() - start;
  const auto& totals = press.implicit_totals();
  const auto& timers = press.implicit_solver()->timers();
  const double n = static_cast<double>(strokes);
  bench.counters["real_time_factor"] = benchmark::Counter(
      end_time * static_cast<double>(bench.iterations()), benchmark::Counter::kIsRate);
  bench.counters["particles"] = static_cast<double>(press.particles().size());
  bench.counters["increments_per_stroke"] = static_cast<double>(totals.increments) / n;
  bench.counters["iterations_per_increment"] =
      static_cast<double>(totals.iterations) / static_cast<double>(totals.increments);
  bench.counters["tangents_per_stroke"] = static_cast<double>(totals.tangents) / n;
  bench.counters["cutbacks_per_stroke"] = static_cast<double>(totals.cutbacks) / n;
  bench.counters["load_kN"] = press.Outputs().load_top / 1e3;
  bench.counters["share_residual"] = timers.residual / wall;
  bench.counters["share_tangent"] = timers.tangent / wall;
  bench.counters["share_factorise"] = timers.factorise / wall;
  bench.counters["share_solve"] = timers.solve / wall;
  bench.counters["residuals_per_iteration"] =
      static_cast<double>(totals.residuals) / static_cast<double>(totals.iterations);
}

// The tangent of the implicit model assembled in the case's first ten samples (the mirror dies,
// mu = 0.3) with `across` particles across the radius.
Eigen::SparseMatrix<double, Eigen::ColMajor, int> ImplicitTangent(int across) {
  sim::Case c = sim::ReadCase(std::string(FORGETWIN_SOURCE_DIR) +
                              "/cases/axial-673K-2.54mm_s-tabulated-implicit.toml");
  c.press.billet.particles_across_radius = across;
  c.press.dies.friction_coefficient = 0.3;
  PressModel<double, 2> press(c.press);
  press.Reset(c.press.initial_temperature);
  for (int k = 1; k <= 10; ++k)
    press.AdvanceTo(k * kSampleInterval, c.run.ram_speed * k * kSampleInterval);
  return press.implicit_solver()->tangent();
}

// The supernodal factor's relaxed amalgamation share [%] is the benchmark's second arg.
template <typename Ldlt>
void Configure(Ldlt& ldlt, const benchmark::State& bench) {
  if constexpr (std::is_same_v<Ldlt, SupernodalLdlt>)
    ldlt = SupernodalLdlt(0.01 * static_cast<double>(bench.range(1)));
}

template <typename Ldlt>
void CountFactor(benchmark::State& bench, const Ldlt& ldlt, Eigen::Index unknowns) {
  bench.counters["unknowns"] = static_cast<double>(unknowns);
  bench.counters["min_pivot"] = ldlt.MinPivot();
  if constexpr (std::is_same_v<Ldlt, SupernodalLdlt>) {
    bench.counters["supernodes"] = ldlt.supernodes();
    bench.counters["stored_entries"] = static_cast<double>(ldlt.stored_entries());
  } else {
    bench.counters["stored_entries"] =
        static_cast<double>(ldlt.matrixL().nestedExpression().nonZeros());
  }
}

// The factorisation of that tangent alone (issue 12), args: particles across the radius and (the
// supernodal one) the relaxed amalgamation's allowed share of explicit zeros [%]. Counters:
// unknowns, supernodes (the supernodal one) and the factor's stored entries.
template <typename Ldlt>
void BM_FactoriseTangent(benchmark::State& bench) {
  const auto tangent = ImplicitTangent(static_cast<int>(bench.range(0)));
  Ldlt ldlt;
  Configure(ldlt, bench);
  ldlt.Analyse(tangent);
  for (auto _ : bench) {
    const bool ok = ldlt.Factorise(tangent);
    benchmark::DoNotOptimize(ok);
  }
  CountFactor(bench, ldlt, tangent.cols());
}

// One solve with the factor of that tangent (the Newton direction's back-substitution).
template <typename Ldlt>
void BM_SolveTangent(benchmark::State& bench) {
  const auto tangent = ImplicitTangent(static_cast<int>(bench.range(0)));
  Ldlt ldlt;
  Configure(ldlt, bench);
  ldlt.Analyse(tangent);
  if (!ldlt.Factorise(tangent)) bench.SkipWithError("zero pivot");
  const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(tangent.cols(), -1.0, 1.0);
  Eigen::VectorXd b = rhs;
  for (auto _ : bench) {
    b = rhs;
    ldlt.SolveInPlace(b);
    benchmark::DoNotOptimize(b.data());
  }
  CountFactor(bench, ldlt, tangent.cols());
}

BENCHMARK_TEMPLATE(BM_FactoriseTangent, FixedPatternLdlt)
    ->Args({16, 0})
    ->Args({32, 0})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_FactoriseTangent, SupernodalLdlt)
    ->ArgsProduct({{16, 32}, {0, 5, 10, 20, 30}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_SolveTangent, FixedPatternLdlt)
    ->Args({16, 0})
    ->Args({32, 0})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_SolveTangent, SupernodalLdlt)
    ->ArgsProduct({{16, 32}, {0, 5}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AxialCaseAxisymmetric)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ImplicitCase)
    ->ArgsProduct({{8, 16, 32}, {0, 3}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_AxialCaseFull3D)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace forgetwin::solver

BENCHMARK_MAIN();
