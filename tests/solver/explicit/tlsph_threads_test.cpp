// Step() on a team of threads (issue 18): the same bits as on one thread, the same failure
// report, a fixed-point overflow on a worker surfaced, and no heap allocation on any thread.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "solver/explicit/tlsph.hpp"
#include "solver/press/press_model.hpp"
#include "tests/support/heap_guard.hpp"

namespace forgetwin::solver {
namespace {

Material<double> PlasticAluminium() {
  Material<double> m;
  m.flow_law = SeedTable1JohnsonCook<double>();
  return m;
}

// A 3-D billet compressed by a velocity field, with hourglass control and viscosity on, `steps`
// steps on `threads` threads; returns the solver for its state.
TlsphSolver<double, 3> CompressedBillet(int threads, int steps) {
  SolverConfig<double> config;
  config.kernel.h_over_dx = 1.05;
  config.viscosity_linear = 0.2;
  config.viscosity_quadratic = 0.1;
  config.threads = threads;
  TlsphSolver<double, 3> solver(MakeCylinder3D<double>(6e-3, 12e-3, 1e-3), PlasticAluminium(),
                                config);
  solver.SetUniformTemperature(673.15);
  solver.SetInitialState([](const Vec<double, 3>&) { return Vec<double, 3>::Zero(); },
                         [](const Vec<double, 3>& X) {
                           return Vec<double, 3>(1000.0 * X[0], 1000.0 * X[1], -4000.0 * X[2]);
                         });
  const double dt = solver.StableTimeStep();
  for (int s = 0; s < steps; ++s)
    EXPECT_EQ(solver.Step(dt).status, StepStatus::kOk);
  return solver;
}

template <typename T>
bool SameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

TEST(TlsphThreads, TwoAndThreeThreadsGiveTheBitsOfOne) {
  const auto one = CompressedBillet(1, 100);
  ASSERT_GT(one.PlasticWork(), 0.0);  // the billet yields: the return mapping runs
  for (int threads : {2, 3}) {
    const auto many = CompressedBillet(threads, 100);
    const auto& a = one.state();
    const auto& b = many.state();
    EXPECT_TRUE(SameBytes(a.x, b.x)) << threads << " threads: positions";
    EXPECT_TRUE(SameBytes(a.v, b.v)) << threads << " threads: velocities";
    EXPECT_TRUE(SameBytes(a.F, b.F)) << threads << " threads: deformation gradients";
    EXPECT_TRUE(SameBytes(a.P, b.P)) << threads << " threads: stresses";
    EXPECT_TRUE(SameBytes(a.plastic_work, b.plastic_work)) << threads << " threads: plastic work";
  }
}

PressConfig<double> FrictionAndHeatPress(int threads) {
  PressConfig<double> c;
  c.billet.particles_across_radius = 6;
  c.material.flow_law = SeedTable1JohnsonCook<double>();
  c.dies.contact = DieContact::kPenalty;
  c.dies.friction_coefficient = 0.3;
  c.thermal.enabled = true;
  c.thermal.top_die_temperature = c.thermal.bottom_die_temperature = 573.15;
  c.wave_speed_over_ram_speed = 1000;
  c.solver.threads = threads;
  return c;
}

std::vector<unsigned char> Bytes(const PressOutputs<double>& o) {
  std::vector<unsigned char> b(sizeof(o));
  std::memcpy(b.data(), &o, sizeof(o));
  return b;
}

TEST(TlsphThreads, PressModelWithFrictionAndHeatGivesTheBitsOfOneThread) {
  constexpr double kRamSpeed = 2.54e-3, kTime = 1.0;
  PressModel<double, 2> one(FrictionAndHeatPress(1));
  PressModel<double, 2> two(FrictionAndHeatPress(2));
  ASSERT_EQ(one.AdvanceTo(kTime, kRamSpeed * kTime).status, StepStatus::kOk);
  ASSERT_EQ(two.AdvanceTo(kTime, kRamSpeed * kTime).status, StepStatus::kOk);
  EXPECT_GT(one.Outputs().load_top, 0.0);
  EXPECT_EQ(Bytes(one.Outputs()), Bytes(two.Outputs()));
  EXPECT_TRUE(SameBytes(one.solver().state().temperature, two.solver().state().temperature));
}

TEST(TlsphThreads, AFailureOnTheWorkersParticlesIsReportedAsOnOneThread) {
  // Particle n - 1 (the last member's range) is crushed: det F leaves its range there first.
  auto crush_last = [](int threads) {
    SolverConfig<double> config;
    config.kernel.h_over_dx = 1.05;
    config.threads = threads;
    TlsphSolver<double, 3> solver(MakeCylinder3D<double>(4e-3, 4e-3, 1e-3), PlasticAluminium(),
                                  config);
    const auto last = solver.size() - 1;
    const Vec<double, 3> X_last = solver.model().position[last];
    solver.SetInitialState(
        [&](const Vec<double, 3>& X) {
          return X == X_last ? Vec<double, 3>(-0.97 * X) : Vec<double, 3>::Zero();
        },
        [](const Vec<double, 3>&) { return Vec<double, 3>::Zero(); });
    return solver.Step(1e-9);
  };
  const StepReport one = crush_last(1), two = crush_last(2);
  EXPECT_NE(one.status, StepStatus::kOk);
  EXPECT_EQ(two.status, one.status);
  EXPECT_EQ(two.particle, one.particle);
}

TEST(TlsphThreads, AFixedPointOverflowOnAWorkerReachesTheStepReport) {
  // mm-ms-g units (solver/scalar/model_units.hpp). The last particle moves at 2e9 mm/ms: its
  // drift over 2 ms (4e9 mm) leaves the Q31.32 range on the worker that owns it.
  SolverConfig<Fixed> config;
  config.kernel.h_over_dx = Fixed(1.05);
  config.threads = 2;
  Material<Fixed> m;
  m.density = Fixed(2810e-6);
  m.youngs_modulus = Fixed(70e3);
  TlsphSolver<Fixed, 3> solver(MakeCylinder3D<Fixed>(Fixed(4), Fixed(4), Fixed(1)), m, config);
  const Vec<Fixed, 3> X_last = solver.model().position[solver.size() - 1];
  solver.SetInitialState([](const Vec<Fixed, 3>&) { return Vec<Fixed, 3>::Zero(); },
                         [&](const Vec<Fixed, 3>& X) {
                           return X == X_last ? Vec<Fixed, 3>(Fixed(2e9), Fixed(0), Fixed(0))
                                              : Vec<Fixed, 3>::Zero();
                         });
  const StepReport r = solver.Step(Fixed(2));
  EXPECT_EQ(r.status, StepStatus::kScalarOverflow);
  ASSERT_NE(r.quantity, nullptr);
  EXPECT_STREQ(r.quantity, "position (drift)");
}

TEST(TlsphThreads, StepsAllocateNothingOnAnyThread) {
  SolverConfig<double> config;
  config.kernel.h_over_dx = 1.05;
  config.threads = 2;
  TlsphSolver<double, 3> solver(MakeCylinder3D<double>(4e-3, 4e-3, 1e-3), PlasticAluminium(),
                                config);
  const double dt = solver.StableTimeStep();
  solver.Step(dt);
  const std::int64_t before = test::ProcessAllocationCount();
  for (int s = 0; s < 20; ++s)
    solver.Step(dt);
  EXPECT_EQ(test::ProcessAllocationCount() - before, 0);
}

TEST(TlsphThreads, RejectsAThreadCountOutOfRangeNamingIt) {
  SolverConfig<double> config;
  config.threads = 0;
  try {
    TlsphSolver<double, 3> solver(MakeCylinder3D<double>(4e-3, 4e-3, 1e-3), PlasticAluminium(),
                                  config);
    FAIL() << "threads = 0 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("threads must be in [1, 16], got 0"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace forgetwin::solver
