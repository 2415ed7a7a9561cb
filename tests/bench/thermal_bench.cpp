// Cost of one HeatConduction::Advance() (solver/heat/thermal.hpp) on the explicit path (dt = 0.5
// dt_T, one forward-Euler step) and on the CVODE path (dt = 100 dt_T), for the seed's billet
// (radius 12.7 mm, height 25.4 mm) in axisymmetry and in 3-D (h = 1.05 dx), 7075 at 400 C
// (k 150 W/m/K, c 960 J/kg/K, rho 2810 kg/m^3), dies at 200 C (h = 2e4 W/m^2/K) on both ends,
// air on the side (h = 20 W/m^2/K), plastic heating 5e7 W/m^3, a 5 % upset.
// The first argument is the number of particles across the radius (9: dx = 1.41 mm; 2 is the
// smoke size). The explicit benchmarks' second argument: 0 keeps F fixed, so the F-dependent
// coefficients are reused (refresh_strain 1e-4: as when F moves by ~1e-6 a mechanical step); 1
// alternates F between two values 2e-4 apart, so they are recomputed at every call. The CVODE
// benchmarks' second is the re-initialisation policy (0: when the state was changed from outside,
// the default; 1: every Advance). Counters: particles, and CVODE's internal steps per Advance.
// Every 20 Advances (tens of seconds of press time at dt = 100 dt_T) the billet is reset to 400 C
// with the timer paused, so that the figures are those of a stroke's transient, one
// re-initialisation per stroke included, not of a steady state.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "solver/heat/thermal.hpp"

namespace forgetwin::solver {
namespace {

template <int Dim>
ReferenceModel<double, Dim> Billet(int across) {
  const double radius = 0.0127, dx = radius / across;
  if constexpr (Dim == 2) {
    return BuildReferenceModel(MakeAxisymmetricCylinder<double>(radius, 2 * radius, dx),
                               KernelConfig<double>{});
  } else {
    return BuildReferenceModel(MakeCylinder3D<double>(radius, 2 * radius, dx),
                               KernelConfig<double>{KernelType::kWendlandC2, 1.05});
  }
}

// Dies on the +-z faces, air on the side faces.
template <int Dim>
void SetBoundary(HeatConduction<double, Dim>& heat) {
  const auto faces =
      FindSurfaceFaces(heat.model(), Dim == 2 ? SurfaceShape::kBox : SurfaceShape::kCylinder);
  const int z = Dim - 1;
  for (std::size_t i = 0; i < heat.size(); ++i) {
    const auto& a = faces.area[i];
    const double top = a[SurfaceFaces<double, Dim>::Face(z, true)];
    const double bottom = a[SurfaceFaces<double, Dim>::Face(z, false)];
    heat.contact_area()[i] = top + bottom;
    heat.contact_normal()[i] = (top > 0 ? 1.0 : -1.0) * Vec<double, Dim>::Unit(z);
    heat.contact_temperature()[i] = 473.15;
    double side = 0;
    for (int axis = 0; axis < z; ++axis) {
      side += a[SurfaceFaces<double, Dim>::Face(axis, true)] +
              a[SurfaceFaces<double, Dim>::Face(axis, false)];
    }
    heat.convection_area()[i] = side;
    Vec<double, Dim> radial = heat.model().position[i];
    radial[z] = 0;
    heat.convection_normal()[i] = radial.normalized();
  }
}

template <int Dim>
void RunAdvance(benchmark::State& bench, double dt_factor, ReinitPolicy policy,
                bool alternate = false) {
  const auto model = Billet<Dim>(static_cast<int>(bench.range(0)));
  ThermalConfig<double> config;
  config.contact_conductance = 2e4;
  config.convection_coefficient = 20;
  config.reinit = policy;
  HeatConduction<double, Dim> heat(model, ThermalMaterial<double>{}, config);
  SetBoundary(heat);
  const double l = 1.05;  // upset: lateral stretch l, axial 1 / l^2 (hoop l in axisymmetry)
  const Mat3<double> upset = Dim == 2 ? Vec<double, 3>(l, 1 / (l * l), l).asDiagonal()
                                      : Vec<double, 3>(l, l, 1 / (l * l)).asDiagonal();
  const std::vector<Mat3<double>> f(model.size(), upset);
  std::vector<Mat3<double>> g = f;  // F moved by 2e-4, beyond refresh_strain
  for (auto& m : g)
    m(0, 0) += 2e-4;
  const std::vector<double> source(model.size(), 5e7);
  std::vector<double> t(model.size(), 673.15);
  const double dt = dt_factor * heat.DiffusionLimit(f, t);
  long steps = 0, count = 0;
  for (auto _ : bench) {
    if (count++ % 20 == 0) {
      bench.PauseTiming();
      std::fill(t.begin(), t.end(), 673.15);
      bench.ResumeTiming();
    }
    const auto report = heat.Advance(dt, alternate && count % 2 == 0 ? g : f, source, t);
    steps += report.steps;
    benchmark::DoNotOptimize(t.data());
  }
  bench.counters["particles"] = static_cast<double>(model.size());
  bench.counters["steps_per_advance"] =
      static_cast<double>(steps) /
      static_cast<double>(std::max<benchmark::IterationCount>(1, bench.iterations()));
}

void BM_ThermalExplicit_Axisym(benchmark::State& bench) {
  RunAdvance<2>(bench, 0.5, ReinitPolicy::kWhenStateChanged, bench.range(1) == 1);
}
void BM_ThermalExplicit_3D(benchmark::State& bench) {
  RunAdvance<3>(bench, 0.5, ReinitPolicy::kWhenStateChanged, bench.range(1) == 1);
}
void BM_ThermalCvode_Axisym(benchmark::State& bench) {
  RunAdvance<2>(
      bench, 100,
      bench.range(1) == 0 ? ReinitPolicy::kWhenStateChanged : ReinitPolicy::kEveryAdvance);
}
void BM_ThermalCvode_3D(benchmark::State& bench) {
  RunAdvance<3>(
      bench, 100,
      bench.range(1) == 0 ? ReinitPolicy::kWhenStateChanged : ReinitPolicy::kEveryAdvance);
}

BENCHMARK(BM_ThermalExplicit_Axisym)
    ->Args({9, 0})
    ->Args({9, 1})
    ->Args({2, 0})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ThermalExplicit_3D)
    ->Args({9, 0})
    ->Args({9, 1})
    ->Args({2, 0})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ThermalCvode_Axisym)
    ->Args({9, 0})
    ->Args({9, 1})
    ->Args({2, 0})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ThermalCvode_3D)
    ->Args({9, 0})
    ->Args({9, 1})
    ->Args({2, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace forgetwin::solver

BENCHMARK_MAIN();
