// The total-Lagrangian SPH solver: conservation, objectivity, energy, the oscillating plate, the
// axisymmetric model, hourglass control, determinism and zero allocation (issue 3).
#include "solver/explicit/tlsph.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "tests/support/heap_guard.hpp"

namespace forgetwin::solver {
namespace {

template <typename S>
Material<S> Rubber() {  // the oscillating plate's material (Gray, Monaghan and Swift 2001)
  Material<S> m;
  m.density = S(1000);
  m.youngs_modulus = S(2e6);
  m.poisson_ratio = S(0.3975);
  return m;
}

SolverConfig<double> Config3D() {
  SolverConfig<double> c;
  c.kernel.h_over_dx = 1.05;
  return c;
}

TEST(Tlsph, RigidMotionConservesLinearAndAngularMomentum) {
  // A cylinder spinning about a tilted axis while translating: 1000 steps, no constraints.
  // Linear and angular momentum to 1e-10 relative.
  const auto particles = MakeCylinder3D<double>(4e-3, 6e-3, 1e-3);
  TlsphSolver<double, 3> solver(particles, Rubber<double>(), Config3D());
  const Vec<double, 3> omega(30.0, -20.0, 50.0), v0(0.3, -0.1, 0.2);
  solver.SetInitialState(
      [](const Vec<double, 3>&) { return Vec<double, 3>::Zero(); },
      [&](const Vec<double, 3>& X) -> Vec<double, 3> { return v0 + omega.cross(X); });
  const auto p0 = solver.LinearMomentum();
  const auto l0 = solver.AngularMomentum();
  const double dt = solver.StableTimeStep();
  for (int s = 0; s < 1000; ++s)
    ASSERT_EQ(solver.Step(dt).status, StepStatus::kOk);
  EXPECT_LT((solver.LinearMomentum() - p0).norm() / p0.norm(), 1e-10);
  EXPECT_LT((solver.AngularMomentum() - l0).norm() / l0.norm(), 1e-10);
}

TEST(Tlsph, NinetyDegreeRotationGivesNoStrainAndNoStress) {
  // x = R X + c with R a 90-degree rotation about z: F = R at every particle (1e-12), P = 0.
  const auto particles = MakeCylinder3D<double>(4e-3, 5e-3, 1e-3);
  TlsphSolver<double, 3> solver(particles, Rubber<double>(), Config3D());
  Mat<double, 3> rot;
  rot << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Vec<double, 3> shift(0.01, 0.02, -0.03);
  solver.SetInitialState(
      [&](const Vec<double, 3>& X) -> Vec<double, 3> { return rot * X + shift - X; },
      [](const Vec<double, 3>&) { return Vec<double, 3>::Zero(); });
  for (std::size_t i = 0; i < solver.size(); ++i) {
    ASSERT_LT((solver.state().F[i] - rot).cwiseAbs().maxCoeff(), 1e-12) << "particle " << i;
    ASSERT_LT(solver.state().P[i].cwiseAbs().maxCoeff(), 1e-12 * 2e6) << "particle " << i;
  }
}

template <int Dim>
double TotalEnergyDrift(TlsphSolver<double, Dim>& solver, int steps) {
  const double e0 = solver.KineticEnergy() + solver.StrainEnergy();
  double worst = 0;
  const double dt = solver.StableTimeStep();
  for (int s = 0; s < steps; ++s) {
    EXPECT_EQ(solver.Step(dt).status, StepStatus::kOk);
    const double e = solver.KineticEnergy() + solver.StrainEnergy();
    worst = std::max(worst, std::abs(e - e0) / e0);
  }
  return worst;
}

TEST(Tlsph, ElasticBodyReleasedFromStretchConservesEnergyOverTenPeriods) {
  // A free 12 x 4 x 4 mm bar (dx = 0.5 mm) released from the stretch of its first longitudinal
  // mode, u_x = e L/pi sin(pi (X - L/2) / L), with the Poisson contraction that goes with it. Its
  // period is about T = 2 L / c_bar, c_bar = sqrt(E / rho). No viscosity; ten periods; total
  // energy within 0.5 %.
  const double L = 12e-3, W = 4e-3, e = 0.02, nu = 0.3975;
  const auto particles = MakeBox<double, 3>(Geometry::kThreeD, Vec<double, 3>::Zero(),
                                            Vec<double, 3>(L, W, W), 0.5e-3);
  TlsphSolver<double, 3> solver(particles, Rubber<double>(), Config3D());
  solver.SetInitialState(
      [&](const Vec<double, 3>& X) -> Vec<double, 3> {
        const double a = M_PI * (X[0] - L / 2) / L;
        return {e * L / M_PI * std::sin(a), -nu * e * std::cos(a) * (X[1] - W / 2),
                -nu * e * std::cos(a) * (X[2] - W / 2)};
      },
      [](const Vec<double, 3>&) { return Vec<double, 3>::Zero(); });
  const double period = 2 * L / std::sqrt(2e6 / 1000.0);
  const int steps = static_cast<int>(10 * period / solver.StableTimeStep());
  EXPECT_LT(TotalEnergyDrift(solver, steps), 5e-3);
}

// The oscillating plate (Gray, Monaghan and Swift 2001): a cantilever L = 0.2 m, H = 0.02 m,
// clamped over 0.05 m, given the first-mode velocity profile v_y = V_f c0 f(x) / f(L).
double OscillatingPlatePeriod(int particles_across) {
  const double L = 0.2, H = 0.02, clamp = 0.05, dx = H / particles_across;
  auto particles = MakeBox<double, 2>(Geometry::kPlaneStrain, Vec<double, 2>(-clamp, -H / 2),
                                      Vec<double, 2>(L, H / 2), dx);
  SolverConfig<double> config;
  TlsphSolver<double, 2> solver(particles, Rubber<double>(), config);
  VelocityConstraint<double, 2> clamped;
  for (std::uint32_t i = 0; i < solver.size(); ++i)
    if (particles.position[i][0] < 0) clamped.particles.push_back(i);
  clamped.constrained = {true, true};
  solver.AddVelocityConstraint(clamped);
  const double k = 1.875 / L;
  auto mode = [&](double x) {
    const double c = (std::cos(k * L) + std::cosh(k * L)) / (std::sin(k * L) + std::sinh(k * L));
    return (std::cos(k * x) - std::cosh(k * x)) - c * (std::sin(k * x) - std::sinh(k * x));
  };
  const auto lame = LameFromYoung(2e6, 0.3975);
  const double c0 = std::sqrt(lame.bulk() / 1000.0);  // Gray et al.'s sound speed
  const double vf = 0.05;
  solver.SetInitialState([](const Vec<double, 2>&) { return Vec<double, 2>::Zero(); },
                         [&](const Vec<double, 2>& X) -> Vec<double, 2> {
                           return {0.0, X[0] > 0 ? vf * c0 * mode(X[0]) / mode(L) : 0.0};
                         });
  // Tip: the particle nearest (L, 0).
  std::size_t tip = 0;
  for (std::size_t i = 0; i < solver.size(); ++i)
    if ((particles.position[i] - Vec<double, 2>(L, 0)).norm() <
        (particles.position[tip] - Vec<double, 2>(L, 0)).norm())
      tip = i;
  // Period from the second zero crossing of the tip deflection (it starts at zero, moving up).
  const double dt = solver.StableTimeStep();
  double prev = 0, t_prev = 0;
  int crossings = 0;
  while (solver.state().time < 0.4) {
    EXPECT_EQ(solver.Step(dt).status, StepStatus::kOk);
    const double y = solver.state().x[tip][1] - particles.position[tip][1];
    const double t = solver.state().time;
    if (t > 0.02 && ((prev > 0) != (y > 0))) {
      ++crossings;
      const double t_cross = t_prev + (t - t_prev) * prev / (prev - y);
      if (crossings == 2) return t_cross;
    }
    prev = y;
    t_prev = t;
  }
  return 0;
}

TEST(Tlsph, OscillatingPlatePeriodWithinFivePercentOfThinPlateTheoryAndConverges) {
  const double nu = 0.3975, k = 1.875 / 0.2;
  const double omega = std::sqrt(2e6 * 0.02 * 0.02 * k * k * k * k / (12 * 1000 * (1 - nu * nu)));
  const double theory = 2 * M_PI / omega;  // 0.254 s
  std::vector<double> periods;
  for (int across : {6, 8, 12})
    periods.push_back(OscillatingPlatePeriod(across));
  for (std::size_t r = 0; r < periods.size(); ++r) {
    RecordProperty("period_" + std::to_string(r), std::to_string(periods[r]));
    std::printf("plate period at %d particles across: %.4f s (theory %.4f s, %+.2f %%)\n",
                std::array<int, 3>{6, 8, 12}[r], periods[r], theory,
                100 * (periods[r] / theory - 1));
  }
  EXPECT_NEAR(periods.back(), theory, 0.05 * theory);
  // Convergence: successive differences shrink.
  EXPECT_LT(std::abs(periods[2] - periods[1]), std::abs(periods[1] - periods[0]));
}

TEST(Tlsph, AxisymmetricUniformRadialExpansionGivesExactHoopStretchAndStress) {
  // u_r = e R, u_z = 0: F = diag(1+e, 1, 1+e) exactly (F_tt = r / R), at the axis and the surface
  // alike (1e-12), and the Neo-Hookean stress of that F (1e-9 relative).
  const auto particles = MakeAxisymmetricCylinder<double>(6e-3, 4e-3, 1e-3);
  TlsphSolver<double, 2> solver(particles, Rubber<double>(), SolverConfig<double>{});
  const double e = 0.03;
  solver.SetInitialState(
      [&](const Vec<double, 2>& X) -> Vec<double, 2> {
        return {e * X[0], 0};
      },
      [](const Vec<double, 2>&) { return Vec<double, 2>::Zero(); });
  Mat3<double> expected = Mat3<double>::Identity();
  expected(0, 0) = expected(2, 2) = 1 + e;
  const auto P = ElasticFirstPiola(ElasticLaw::kNeoHookean, LameFromYoung(2e6, 0.3975), expected);
  for (std::size_t i = 0; i < solver.size(); ++i) {
    ASSERT_LT((solver.state().F[i] - expected).cwiseAbs().maxCoeff(), 1e-12) << "particle " << i;
    ASSERT_LT((solver.state().P[i] - P).cwiseAbs().maxCoeff(), 1e-9 * P.norm()) << "particle " << i;
  }
}

// Slow frictionless compression of a short elastic cylinder between two particle layers driven in
// z (free in r): the mean axial stress on the top layer at 0.5 % strain [Pa].
template <int Dim>
double CompressedCylinderStress(const ReferenceParticles<double, Dim>& particles, double radius,
                                double height, double area, double h_over_dx) {
  SolverConfig<double> config;
  config.kernel.h_over_dx = h_over_dx;
  config.viscosity_linear = 0.5;  // settles the transients of the ramp
  TlsphSolver<double, Dim> solver(particles, Rubber<double>(), config);
  VelocityConstraint<double, Dim> top, bottom;
  const double dx = particles.spacing;
  for (std::uint32_t i = 0; i < solver.size(); ++i) {
    const double z = particles.position[i][Dim - 1];
    if (z > height - dx) top.particles.push_back(i);
    if (z < dx) bottom.particles.push_back(i);
  }
  top.constrained[Dim - 1] = bottom.constrained[Dim - 1] = true;
  const int top_id = solver.AddVelocityConstraint(top);
  solver.AddVelocityConstraint(bottom);
  const double transit = height / solver.WaveSpeed();
  const double ramp = 60 * transit, strain = 0.005;
  Vec<double, Dim> v = Vec<double, Dim>::Zero();
  v[Dim - 1] = -strain * (height - dx) / ramp;
  solver.SetConstraintVelocity(top_id, v);
  const double dt = solver.StableTimeStep();
  while (solver.state().time < ramp)
    solver.Step(dt);
  solver.SetConstraintVelocity(top_id, Vec<double, Dim>::Zero());
  double load = 0;
  int samples = 0;
  while (solver.state().time < ramp + 20 * transit) {
    solver.Step(dt);
    double f = 0;
    for (auto i : top.particles)
      f += solver.state().f[i][Dim - 1];
    load += f;
    ++samples;
  }
  (void)radius;
  return load / samples / area;
}

TEST(Tlsph, AxisymmetricElasticCompressionAgreesWithThreeDWithinTwoPercent) {
  const double R = 6e-3, H = 8e-3, dx = 1e-3;
  const auto axi = MakeAxisymmetricCylinder<double>(R, H, dx);
  const double axi_stress = CompressedCylinderStress<2>(axi, R, H, M_PI * R * R, 1.2);
  const auto full = MakeCylinder3D<double>(R, H, dx);
  std::size_t per_layer = 0;
  for (const auto& x : full.position)
    per_layer += x[2] < dx ? 1 : 0;
  const double area3 = static_cast<double>(per_layer) * dx * dx;
  const double full_stress = CompressedCylinderStress<3>(full, R, H, area3, 1.05);
  std::printf("axial stress at 0.5 %% strain: axisymmetric %.1f Pa, 3-D %.1f Pa, E eps = %.1f Pa\n",
              axi_stress, full_stress, 2e6 * 0.005);
  EXPECT_NEAR(axi_stress / full_stress, 1.0, 0.02);
}

// A zero-energy (hourglass) mode: the checkerboard velocity v_i = (-1)^(i+j) v0 e_x leaves the
// corrected F of an interior particle unchanged (the odd neighbours' gradients sum to zero), so
// without control nothing resists it. A 60 x 60 plate, so that waves from its free edges do not
// reach the centre within the run; returns the mean |u_x| of the central particles after each
// of `samples` equal intervals [m].
std::vector<double> CheckerboardAmplitude(double coefficient, int steps, int samples) {
  const double dx = 1e-3;
  const auto particles = MakeBox<double, 2>(Geometry::kPlaneStrain, Vec<double, 2>::Zero(),
                                            Vec<double, 2>(60 * dx, 60 * dx), dx);
  SolverConfig<double> config;
  config.hourglass_coefficient = coefficient;
  TlsphSolver<double, 2> solver(particles, Rubber<double>(), config);
  solver.SetInitialState([](const Vec<double, 2>&) { return Vec<double, 2>::Zero(); },
                         [&](const Vec<double, 2>& X) -> Vec<double, 2> {
                           const auto i = static_cast<int>(std::floor(X[0] / dx));
                           const auto j = static_cast<int>(std::floor(X[1] / dx));
                           return {(i + j) % 2 ? 0.01 : -0.01, 0};
                         });
  const double dt = solver.StableTimeStep();
  std::vector<double> amplitude;
  for (int s = 1; s <= steps; ++s) {
    solver.Step(dt);
    if (s % (steps / samples) != 0) continue;
    double sum = 0;
    int count = 0;
    for (std::size_t i = 0; i < solver.size(); ++i) {
      const auto& X = particles.position[i];
      if ((X - Vec<double, 2>(30 * dx, 30 * dx)).cwiseAbs().maxCoeff() < 3 * dx) {
        sum += std::abs(solver.state().x[i][0] - X[0]);
        ++count;
      }
    }
    amplitude.push_back(sum / count);
  }
  return amplitude;
}

TEST(Tlsph, HourglassControlStopsTheZeroEnergyModeGrowing) {
  // 200 steps (1.1 ms): uncontrolled, the mode drifts freely, its amplitude growing linearly
  // (v0 t = 11 um); controlled (alpha = 0.1), it oscillates with a bounded amplitude. Expect the
  // uncontrolled amplitude to grow by at least 1.8x from the 4th to the 8th sample, and to end
  // at least 5x above the largest controlled amplitude.
  const auto uncontrolled = CheckerboardAmplitude(0.0, 200, 8);
  const auto controlled = CheckerboardAmplitude(0.1, 200, 8);
  const double controlled_max = *std::max_element(controlled.begin(), controlled.end());
  std::printf(
      "checkerboard amplitude after 200 steps: %.3e m uncontrolled, max %.3e m controlled\n",
      uncontrolled.back(), controlled_max);
  EXPECT_GT(uncontrolled[7], 1.8 * uncontrolled[3]);
  EXPECT_GT(uncontrolled.back(), 5 * controlled_max);
}

template <typename S>
std::vector<unsigned char> RunAndSerialise() {
  const auto particles = MakeCylinder3D<S>(S(4e-3), S(4e-3), S(1e-3));
  SolverConfig<S> config;
  config.kernel.h_over_dx = S(1.05);
  config.viscosity_linear = S(0.2);
  TlsphSolver<S, 3> solver(particles, Rubber<S>(), config);
  solver.SetInitialState(
      [](const Vec<S, 3>& X) -> Vec<S, 3> {
        return {S(0.01) * X[1], S(0), S(-0.02) * X[2]};
      },
      [](const Vec<S, 3>& X) -> Vec<S, 3> {
        return {S(0), S(50) * X[0], S(0)};
      });
  for (int s = 0; s < 200; ++s)
    solver.Step(solver.StableTimeStep());
  std::vector<unsigned char> bytes;
  auto append = [&](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    bytes.insert(bytes.end(), c, c + n);
  };
  for (std::size_t i = 0; i < solver.size(); ++i) {
    append(solver.state().x[i].data(), sizeof(S) * 3);
    append(solver.state().v[i].data(), sizeof(S) * 3);
    append(solver.state().P[i].data(), sizeof(S) * 9);
  }
  return bytes;
}

TEST(Tlsph, TwoRunsGiveIdenticalBytesInDouble) {
  EXPECT_EQ(RunAndSerialise<double>(), RunAndSerialise<double>());
}
TEST(Tlsph, TwoRunsGiveIdenticalBytesInFloat) {
  EXPECT_EQ(RunAndSerialise<float>(), RunAndSerialise<float>());
}

TEST(Tlsph, StepMakesNoHeapAllocation) {
  const auto particles = MakeAxisymmetricCylinder<double>(4e-3, 4e-3, 1e-3);
  SolverConfig<double> config;
  config.viscosity_linear = 0.2;
  TlsphSolver<double, 2> solver(particles, Rubber<double>(), config);
  VelocityConstraint<double, 2> top;
  top.particles = {0, 1};
  top.constrained = {false, true};
  const int id = solver.AddVelocityConstraint(top);
  const double dt = solver.StableTimeStep();
  solver.Step(dt);
  test::HeapGuard guard;
  for (int s = 0; s < 10; ++s) {
    solver.SetConstraintVelocity(id, Vec<double, 2>(0, -0.01));
    solver.Step(dt);
  }
  EXPECT_EQ(guard.Allocations(), 0);
}

TEST(Tlsph, FloatAndDoubleAgreeOnAShortRun) {
  // Same case in both scalar types: positions agree to 1e-4 of the body size after 100 steps.
  auto run = [](auto zero) {
    using S = decltype(zero);
    const auto particles = MakeAxisymmetricCylinder<S>(S(4e-3), S(4e-3), S(1e-3));
    TlsphSolver<S, 2> solver(particles, Rubber<S>(), SolverConfig<S>{});
    solver.SetInitialState(
        [](const Vec<S, 2>& X) -> Vec<S, 2> {
          return {S(0.02) * X[0], S(-0.01) * X[1]};
        },
        [](const Vec<S, 2>&) { return Vec<S, 2>::Zero(); });
    const S dt = S(2e-6);
    for (int s = 0; s < 100; ++s)
      solver.Step(dt);
    std::vector<double> x;
    for (const auto& p : solver.state().x)
      x.push_back(double(p[0])), x.push_back(double(p[1]));
    return x;
  };
  const auto xd = run(0.0);
  const auto xf = run(0.0f);
  for (std::size_t k = 0; k < xd.size(); ++k)
    EXPECT_NEAR(xd[k], xf[k], 4e-7);
}

TEST(Tlsph, RejectsBadConfigurationNamingTheValue) {
  const auto particles = MakeAxisymmetricCylinder<double>(4e-3, 4e-3, 1e-3);
  SolverConfig<double> config;
  config.mass_scaling = 0.5;
  try {
    TlsphSolver<double, 2> solver(particles, Rubber<double>(), config);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mass_scaling must be >= 1, got 0.5"), std::string::npos)
        << e.what();
  }
}

TEST(Tlsph, ReportsACollapsedParticleInsteadOfThrowing) {
  const auto particles = MakeAxisymmetricCylinder<double>(4e-3, 4e-3, 1e-3);
  TlsphSolver<double, 2> solver(particles, Rubber<double>(), SolverConfig<double>{});
  solver.SetInitialState(
      [](const Vec<double, 2>& X) -> Vec<double, 2> {
        return {-0.97 * X[0], -0.97 * X[1]};
      },
      [](const Vec<double, 2>&) { return Vec<double, 2>::Zero(); });
  const auto report = solver.Step(1e-9);
  EXPECT_EQ(report.status, StepStatus::kJacobianOutOfRange);
  EXPECT_GE(report.particle, 0);
}

}  // namespace
}  // namespace forgetwin::solver
