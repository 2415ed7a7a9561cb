// The total-Lagrangian solver on the fixed-point scalar (issue 13): the oscillating plate's
// period and the free bar's energy against double, the overflow status, determinism and zero
// allocation. Fixed runs in the mm-ms-g units of solver/scalar/model_units.hpp; double in SI.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "solver/explicit/tlsph.hpp"
#include "solver/scalar/model_units.hpp"
#include "tests/support/heap_guard.hpp"

namespace forgetwin::solver {
namespace {

namespace u = model_units;

// The unit factors of a scalar: SI for double, mm-ms-g for Fixed.
template <typename S>
struct Units {
  static constexpr bool kFixed = ScalarTraits<S>::kFixedPoint;
  static constexpr double kLength = kFixed ? u::UnitsOf<Fixed>::kLength : 1;
  static constexpr double kTime = kFixed ? u::UnitsOf<Fixed>::kTime : 1;
  static constexpr double kVelocity = kFixed ? u::UnitsOf<Fixed>::kVelocity : 1;
  static constexpr double kStress = kFixed ? u::UnitsOf<Fixed>::kStress : 1;
  static constexpr double kDensity = kFixed ? u::UnitsOf<Fixed>::kDensity : 1;
  static constexpr double kEnergy = kFixed ? u::UnitsOf<Fixed>::kEnergy : 1;
  static S Length(double m) { return S(m * kLength); }
  static double LengthSi(S x) { return static_cast<double>(x) / kLength; }
};

template <typename S>
Material<S> Rubber() {  // the oscillating plate's material (Gray, Monaghan and Swift 2001)
  using U = Units<S>;
  Material<S> m;
  m.density = S(1000 * U::kDensity);
  m.youngs_modulus = S(2e6 * U::kStress);
  m.poisson_ratio = S(0.3975);
  return m;
}

// The oscillating plate of tests/solver/explicit/tlsph_test.cpp (a cantilever L = 0.2 m,
// H = 0.02 m clamped over 0.05 m, first-mode velocity profile) in the scalar S and its units;
// returns the period [s] from the second zero crossing of the tip deflection.
template <typename S>
double OscillatingPlatePeriod(int particles_across) {
  using U = Units<S>;
  const double L = 0.2, H = 0.02, clamp = 0.05, dx = H / particles_across;
  auto particles =
      MakeBox<S, 2>(Geometry::kPlaneStrain, Vec<S, 2>(U::Length(-clamp), U::Length(-H / 2)),
                    Vec<S, 2>(U::Length(L), U::Length(H / 2)), U::Length(dx));
  TlsphSolver<S, 2> solver(particles, Rubber<S>(), SolverConfig<S>{});
  VelocityConstraint<S, 2> clamped;
  for (std::uint32_t i = 0; i < solver.size(); ++i)
    if (particles.position[i][0] < S(0)) clamped.particles.push_back(i);
  clamped.constrained = {true, true};
  solver.AddVelocityConstraint(clamped);
  const double k = 1.875 / L;
  auto mode = [&](double x) {
    const double c = (std::cos(k * L) + std::cosh(k * L)) / (std::sin(k * L) + std::sinh(k * L));
    return (std::cos(k * x) - std::cosh(k * x)) - c * (std::sin(k * x) - std::sinh(k * x));
  };
  const auto lame = LameFromYoung(2e6, 0.3975);
  const double c0 = std::sqrt(lame.bulk() / 1000.0), vf = 0.05;
  solver.SetInitialState([](const Vec<S, 2>&) { return Vec<S, 2>::Zero(); },
                         [&](const Vec<S, 2>& X) -> Vec<S, 2> {
                           const double x = U::LengthSi(X[0]);
                           const double vy = x > 0 ? vf * c0 * mode(x) / mode(L) : 0.0;
                           return {S(0), S(vy * U::kVelocity)};
                         });
  std::size_t tip = 0;
  const Vec<S, 2> tip_position(U::Length(L), S(0));
  for (std::size_t i = 0; i < solver.size(); ++i)
    if ((particles.position[i] - tip_position).norm() <
        (particles.position[tip] - tip_position).norm())
      tip = i;
  const S dt = solver.StableTimeStep();
  double prev = 0, t_prev = 0;
  int crossings = 0;
  while (static_cast<double>(solver.state().time) / U::kTime < 0.4) {
    EXPECT_EQ(solver.Step(dt).status, StepStatus::kOk);
    const double y = U::LengthSi(solver.state().x[tip][1] - particles.position[tip][1]);
    const double t = static_cast<double>(solver.state().time) / U::kTime;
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

void ExpectPlatePeriodWithinOnePercentOfDouble(int across) {
  const double fixed = OscillatingPlatePeriod<Fixed>(across);
  const double reference = OscillatingPlatePeriod<double>(across);
  std::printf("plate period at %d across: fixed %.6f s, double %.6f s (%+.5f %%)\n", across, fixed,
              reference, 100 * (fixed / reference - 1));
  ASSERT_GT(reference, 0);
  EXPECT_NEAR(fixed / reference, 1.0, 1e-2);
}

TEST(TlsphFixed, OscillatingPlatePeriodWithinOnePercentOfDouble) {
  ExpectPlatePeriodWithinOnePercentOfDouble(4);  // 200 particles, a few seconds
}

TEST(TlsphFixedLong, OscillatingPlatePeriodWithinOnePercentOfDoubleAtSixAcross) {
  ExpectPlatePeriodWithinOnePercentOfDouble(6);  // the double test's coarsest, about a minute
}

// The free bar of tlsph_test.cpp released from the stretch of its first longitudinal mode (12 x
// 4 x 4 mm; the double test's dx = 0.5 mm): worst relative drift of kinetic + strain energy over
// ten periods.
template <typename S>
double BarEnergyDrift(double dx) {
  using U = Units<S>;
  const double L = 12e-3, W = 4e-3, e = 0.02, nu = 0.3975;
  const auto particles =
      MakeBox<S, 3>(Geometry::kThreeD, Vec<S, 3>::Zero(),
                    Vec<S, 3>(U::Length(L), U::Length(W), U::Length(W)), U::Length(dx));
  SolverConfig<S> config;
  config.kernel.h_over_dx = S(1.05);
  TlsphSolver<S, 3> solver(particles, Rubber<S>(), config);
  solver.SetInitialState(
      [&](const Vec<S, 3>& Xs) -> Vec<S, 3> {
        const double X = U::LengthSi(Xs[0]), Y = U::LengthSi(Xs[1]), Z = U::LengthSi(Xs[2]);
        const double a = M_PI * (X - L / 2) / L;
        return {U::Length(e * L / M_PI * std::sin(a)),
                U::Length(-nu * e * std::cos(a) * (Y - W / 2)),
                U::Length(-nu * e * std::cos(a) * (Z - W / 2))};
      },
      [](const Vec<S, 3>&) { return Vec<S, 3>::Zero(); });
  const double period = 2 * L / std::sqrt(2e6 / 1000.0);
  const S dt = solver.StableTimeStep();
  const int steps = static_cast<int>(10 * period * U::kTime / static_cast<double>(dt));
  const double e0 = static_cast<double>(solver.KineticEnergy() + solver.StrainEnergy());
  double worst = 0;
  for (int s = 0; s < steps; ++s) {
    EXPECT_EQ(solver.Step(dt).status, StepStatus::kOk);
    const double en = static_cast<double>(solver.KineticEnergy() + solver.StrainEnergy());
    worst = std::max(worst, std::abs(en - e0) / e0);
  }
  return worst;
}

TEST(TlsphFixed, ElasticBodyReleasedFromStretchDriftsInEnergyAsDoubleDoes) {
  // At dx = 1 mm (192 particles, seconds) the double run itself drifts by 0.64 % over ten
  // periods (the double test's 0.5 % bound is at 0.5 mm, TlsphFixedLong below): fixed point
  // within a tenth of double's drift, and below 1 %.
  const double fixed = BarEnergyDrift<Fixed>(1e-3), reference = BarEnergyDrift<double>(1e-3);
  std::printf("bar energy drift over ten periods at dx = 1 mm: fixed %.4e, double %.4e\n", fixed,
              reference);
  EXPECT_NEAR(fixed, reference, 0.1 * reference);
  EXPECT_LT(fixed, 1e-2);
}

TEST(TlsphFixedLong, ElasticBodyReleasedFromStretchConservesEnergyAtTheDoubleTestsSpacing) {
  const double drift = BarEnergyDrift<Fixed>(0.5e-3);  // 1536 particles, about a minute
  std::printf("bar energy drift over ten periods at dx = 0.5 mm: fixed %.3e\n", drift);
  EXPECT_LT(drift, 5e-3);
}

TlsphSolver<Fixed, 3> SpinningCylinder() {
  const auto particles = MakeCylinder3D<Fixed>(Fixed(4), Fixed(6), Fixed(1));  // mm
  SolverConfig<Fixed> config;
  config.kernel.h_over_dx = Fixed(1.05);
  TlsphSolver<Fixed, 3> solver(particles, Rubber<Fixed>(), config);
  const Vec<Fixed, 3> omega(Fixed(0.03), Fixed(-0.02), Fixed(0.05));  // rad/ms
  const Vec<Fixed, 3> v0(Fixed(0.3), Fixed(-0.1), Fixed(0.2));        // mm/ms
  solver.SetInitialState(
      [](const Vec<Fixed, 3>&) { return Vec<Fixed, 3>::Zero(); },
      [&](const Vec<Fixed, 3>& X) -> Vec<Fixed, 3> { return v0 + omega.cross(X); });
  return solver;
}

std::vector<unsigned char> StateBytes(const State<Fixed, 3>& s) {
  std::vector<unsigned char> b;
  auto add = [&b](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    b.insert(b.end(), c, c + n);
  };
  add(s.x.data(), s.x.size() * sizeof(s.x[0]));
  add(s.v.data(), s.v.size() * sizeof(s.v[0]));
  add(s.P.data(), s.P.size() * sizeof(s.P[0]));
  return b;
}

TEST(TlsphFixed, TwoRunsGiveIdenticalBytesAndTheStepMakesNoHeapAllocation) {
  auto run = [](bool guarded) {
    auto solver = SpinningCylinder();
    const Fixed dt = solver.StableTimeStep();
    solver.Step(dt);
    {
      std::optional<test::HeapGuard> guard;
      if (guarded) guard.emplace();
      for (int s = 0; s < 200; ++s)
        EXPECT_EQ(solver.Step(dt).status, StepStatus::kOk);
    }
    return StateBytes(solver.state());
  };
  EXPECT_EQ(run(true), run(false));
}

TEST(TlsphFixed, RigidMotionConservesMomentumToTheResolution) {
  auto solver = SpinningCylinder();
  const auto p0 = solver.LinearMomentum();
  const Fixed dt = solver.StableTimeStep();
  for (int s = 0; s < 500; ++s)
    ASSERT_EQ(solver.Step(dt).status, StepStatus::kOk);
  // Rounding is symmetric, pair forces are not exactly antisymmetric in fixed point: 1e-6.
  const double drift = static_cast<double>((solver.LinearMomentum() - p0).norm() / p0.norm());
  EXPECT_LT(drift, 1e-6);
}

TEST(TlsphFixed, AnOverflowIsReportedWithTheOperationAndTheQuantity) {
  auto solver = SpinningCylinder();
  solver.SetInitialState([](const Vec<Fixed, 3>&) { return Vec<Fixed, 3>::Zero(); },
                         [](const Vec<Fixed, 3>&) {
                           return Vec<Fixed, 3>(Fixed(1e9), Fixed(0), Fixed(0));  // mm/ms
                         });
  const StepReport r = solver.Step(Fixed(10));  // 1e10 mm of drift: beyond 2^31
  ASSERT_EQ(r.status, StepStatus::kScalarOverflow);
  EXPECT_STREQ(r.operation, "multiplication");
  EXPECT_STREQ(r.quantity, "position (drift)");
  EXPECT_STREQ(ToString(r.status), "fixed-point overflow");
}

}  // namespace
}  // namespace forgetwin::solver
