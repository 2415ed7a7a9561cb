// The classical updated-Lagrangian SPH solver beside the total-Lagrangian one (issue 8): the
// velocity-gradient patch test, momentum, the hypoelastic J2 return, an elastic vibration against
// the total-Lagrangian solver, determinism, zero allocation, capacity statuses, set-up errors, and
// the tensile instability that the seed (Section 6.2) says its formulation does not have.
#include "solver/explicit/ulsph.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "solver/core/neighbour_metrics.hpp"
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

// Aluminium, elastic-perfectly plastic at 200 MPa (Johnson-Cook with B = C = 0, cold).
Material<double> PerfectlyPlasticAluminium() {
  Material<double> m;
  m.density = 2810;
  m.youngs_modulus = 70e9;
  m.poisson_ratio = 0.33;
  JohnsonCookParams<double> jc;
  jc.A = 200e6, jc.B = 0, jc.C = 0, jc.n = 1, jc.m = 1;
  jc.reference_temperature = 1000, jc.melt_temperature = 2000;
  m.flow_law = jc;
  return m;
}

UlsphConfig<double> Config3D() {
  UlsphConfig<double> c;
  c.kernel.h_over_dx = 1.05;
  return c;
}

const Vec<double, 3> kZero3 = Vec<double, 3>::Zero();

// ---- velocity gradient ----

TEST(Ulsph, CorrectedVelocityGradientIsExactForALinearFieldAtEveryParticle) {
  // v = A x + b with a general A: the Randles-Libersky corrected L equals A at every particle of
  // a 3-D cylinder, free surfaces and edges included (1e-10 of |A|).
  const auto particles = MakeCylinder3D<double>(4e-3, 5e-3, 1e-3);
  UlsphSolver<double, 3> solver(particles, Rubber<double>(), Config3D());
  Mat<double, 3> A;
  A << 10, -3, 4, 7, -20, 1, -5, 2, 6;  // [1/s]
  const Vec<double, 3> b(0.1, -0.2, 0.3);
  ASSERT_EQ(
      solver
          .SetInitialState([](const Vec<double, 3>&) { return kZero3; },
                           [&](const Vec<double, 3>& X) -> Vec<double, 3> { return A * X + b; })
          .status,
      StepStatus::kOk);
  for (std::size_t i = 0; i < solver.size(); ++i) {
    ASSERT_LT((solver.velocity_gradient()[i] - A).norm(), 1e-10 * A.norm()) << "particle " << i;
  }
}

TEST(Ulsph, PlainVelocityGradientIsUniformlyScaledInTheInteriorAndWrongAtTheFaces) {
  // Without the correction, the same field gives L = c A in the interior of a plane-strain
  // lattice (particles more than 2h from every face; 1e-10), c the lattice's second kernel moment
  // (0.964 for Wendland C2 at h = 1.2 dx: the plain gradient is not even exact inside), and errs by
  // more than 10 % at the faces.
  const double dx = 1e-3;
  const auto particles = MakeBox<double, 2>(Geometry::kPlaneStrain, Vec<double, 2>::Zero(),
                                            Vec<double, 2>(12 * dx, 10 * dx), dx);
  UlsphConfig<double> config;
  config.corrected_gradient = false;
  UlsphSolver<double, 2> solver(particles, Rubber<double>(), config);
  Mat<double, 2> A;
  A << 3, -8, 5, 2;
  solver.SetInitialState([](const Vec<double, 2>&) { return Vec<double, 2>::Zero(); },
                         [&](const Vec<double, 2>& X) -> Vec<double, 2> { return A * X; });
  const double support = 2 * solver.smoothing_length();
  double c = 0, worst_face = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    const auto& X = particles.position[i];
    const Mat<double, 2>& L = solver.velocity_gradient()[i];
    const bool interior =
        X.minCoeff() > support && X[0] < 12 * dx - support && X[1] < 10 * dx - support;
    if (!interior) {
      worst_face = std::max(worst_face, (L - A).norm() / A.norm());
      continue;
    }
    if (c == 0) c = L.cwiseProduct(A).sum() / A.squaredNorm();
    ASSERT_LT((L - c * A).norm(), 1e-10 * A.norm()) << "particle " << i;
  }
  std::printf("plain SPH gradient: interior L = %.4f A, worst face error %.1f %%\n", c,
              100 * worst_face);
  EXPECT_NEAR(c, 1.0, 0.05);
  EXPECT_GT(worst_face, 0.1);
}

// ---- conservation ----

TEST(Ulsph, PairFormConservesLinearMomentumWithViscosityAndArtificialStress) {
  // A cylinder compressed, sheared and spun at once, every force term on (stress, viscosity,
  // artificial stress), 300 steps and no constraints: the total momentum stays within 1e-12 of
  // sum m |v| (the pair forces are equal and opposite bit for bit; only the sums round).
  const auto particles = MakeCylinder3D<double>(4e-3, 6e-3, 1e-3);
  auto config = Config3D();
  config.viscosity_linear = 0.5;
  config.viscosity_quadratic = 0.5;
  config.artificial_stress = 0.3;
  UlsphSolver<double, 3> solver(particles, Rubber<double>(), config);
  solver.SetInitialState([](const Vec<double, 3>&) { return kZero3; },
                         [](const Vec<double, 3>& X) -> Vec<double, 3> {
                           return {40 * X[1] + 30 * X[2], -20 * X[0], -100 * X[2] + 0.2};
                         });
  const auto p0 = solver.LinearMomentum();
  double scale = 0;
  for (std::size_t i = 0; i < solver.size(); ++i)
    scale += solver.mass(i) * solver.state().v[i].norm();
  const double dt = solver.StableTimeStep();
  for (int s = 0; s < 300; ++s)
    ASSERT_EQ(solver.Step(dt).status, StepStatus::kOk) << "step " << s;
  EXPECT_LT((solver.LinearMomentum() - p0).norm(), 1e-12 * scale);
  // The body did deform: the stress is far from zero.
  double stress = 0;
  for (const auto& sigma : solver.cauchy_stress())
    stress = std::max(stress, sigma.norm());
  EXPECT_GT(stress, 1e3);
}

// ---- constitutive update ----

TEST(Ulsph, HypoelasticRadialReturnFlowsAtTheFlowStressOfTheSameLaw) {
  // A material point driven in isochoric shear-free extension at a constant rate: once yielded,
  // |s| = sqrt(2/3) sigma_y(eps_p, rate, T) of the Johnson-Cook law to the return tolerance, and
  // the plastic rate approaches the imposed rate. Each argument of the law has its effect: a
  // faster rate and a lower temperature raise the flow stress.
  const double mu = LameFromYoung(70e9, 0.33).mu;
  const FlowLaw<double> law = SeedTable1JohnsonCook<double>();
  auto run = [&](double rate, double temperature) {
    PlasticPoint<double> point;
    Mat3<double> s = Mat3<double>::Zero();
    const Mat3<double> dev_d = rate * Eigen::Vector3d(1, -0.5, -0.5).asDiagonal();
    const double dt = 1e-4 / rate;
    RadialReturnResult<double> r;
    for (int k = 0; k < 2000; ++k) {
      r = J2RadialReturn(mu, law, Mat3<double>(s + 2 * mu * dt * dev_d), temperature, dt, point);
      EXPECT_TRUE(r.converged);
      s = r.deviator;
    }
    const double flow = Evaluate(law, point.plastic_strain, point.plastic_rate, temperature);
    EXPECT_NEAR(s.norm(), std::sqrt(2.0 / 3.0) * flow, 1e-9 * flow);
    EXPECT_NEAR(point.plastic_rate, rate, 2e-2 * rate);  // the rest is the hardening's elastic part
    EXPECT_GT(r.dissipation, 0);
    return s.norm();
  };
  const double base = run(1.0, 673.15);
  EXPECT_GT(run(10.0, 673.15), 1.05 * base);
  EXPECT_GT(run(1.0, 573.15), 1.01 * base);
}

// ---- against the total-Lagrangian solver ----

// First longitudinal mode of a free 12 x 4 x 4 mm rubber bar (dx = 0.5 mm), started from its
// velocity profile v_x = v0 sin(pi (X - L/2) / L) with v0 = 0.01 m/s (strain amplitude 2e-4):
// the period from the second zero crossing of the bar's mean elongation [s].
template <typename Solver>
double LongitudinalPeriod(Solver& solver, const ReferenceParticles<double, 3>& particles,
                          double L) {
  solver.SetInitialState([](const Vec<double, 3>&) { return kZero3; },
                         [&](const Vec<double, 3>& X) -> Vec<double, 3> {
                           return {0.01 * std::sin(M_PI * (X[0] - L / 2) / L), 0, 0};
                         });
  const double dt = solver.StableTimeStep();
  double previous = 0, t_previous = 0;
  int crossings = 0;
  for (int s = 1; s < 100000; ++s) {
    EXPECT_EQ(solver.Step(dt).status, StepStatus::kOk);
    double e = 0;
    for (std::size_t i = 0; i < particles.size(); ++i) {
      e += (particles.position[i][0] > L / 2 ? 1 : -1) *
           (solver.state().x[i][0] - particles.position[i][0]);
    }
    const double t = solver.state().time;
    if (s > 5 && (previous > 0) != (e > 0) && ++crossings == 2) {
      return t_previous + (t - t_previous) * previous / (previous - e);
    }
    previous = e;
    t_previous = t;
  }
  return 0;
}

TEST(Ulsph, ElasticVibrationPeriodAgreesWithTheTotalLagrangianSolverWithinFivePercent) {
  // Measured: thin-rod theory 2 L / sqrt(E / rho) = 0.5367 ms; TL 0.5457 ms; UL 0.5670 ms
  // (+3.9 %; +1.9 % at dx = 0.25 mm, so the gap is the UL scheme's first-order surface error).
  const double L = 12e-3, W = 4e-3;
  const auto particles =
      MakeBox<double, 3>(Geometry::kThreeD, kZero3, Vec<double, 3>(L, W, W), 0.5e-3);
  SolverConfig<double> tl_config;
  tl_config.kernel.h_over_dx = 1.05;
  TlsphSolver<double, 3> tl(particles, Rubber<double>(), tl_config);
  UlsphSolver<double, 3> ul(particles, Rubber<double>(), UlsphConfigFrom(tl_config));
  const double tl_period = LongitudinalPeriod(tl, particles, L);
  const double ul_period = LongitudinalPeriod(ul, particles, L);
  std::printf("longitudinal period: TL %.4e s, UL %.4e s (%+.2f %%)\n", tl_period, ul_period,
              100 * (ul_period / tl_period - 1));
  ASSERT_GT(tl_period, 0);
  EXPECT_NEAR(ul_period / tl_period, 1.0, 0.05);
}

// ---- determinism, allocation, statuses ----

template <typename S>
std::vector<unsigned char> RunAndSerialise() {
  const auto particles = MakeCylinder3D<S>(S(4e-3), S(4e-3), S(1e-3));
  UlsphConfig<S> config;
  config.kernel.h_over_dx = S(1.05);
  config.viscosity_linear = S(0.2);
  config.artificial_stress = S(0.3);
  UlsphSolver<S, 3> solver(particles, Rubber<S>(), config);
  solver.SetInitialState([](const Vec<S, 3>&) { return Vec<S, 3>::Zero(); },
                         [](const Vec<S, 3>& X) -> Vec<S, 3> {
                           return {S(20) * X[2], S(50) * X[0], S(-30) * X[2]};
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
    append(solver.cauchy_stress()[i].data(), sizeof(S) * 9);
  }
  return bytes;
}

TEST(Ulsph, TwoRunsGiveIdenticalBytesInDouble) {
  EXPECT_EQ(RunAndSerialise<double>(), RunAndSerialise<double>());
}
TEST(Ulsph, TwoRunsGiveIdenticalBytesInFloat) {
  EXPECT_EQ(RunAndSerialise<float>(), RunAndSerialise<float>());
}

TEST(Ulsph, StepMakesNoHeapAllocation) {
  // Every path of the step: neighbour search, correction, J2 return, viscosity, artificial
  // stress, constraints and an external force.
  const auto particles = MakeCylinder3D<double>(4e-3, 4e-3, 1e-3);
  auto config = Config3D();
  config.viscosity_linear = 0.2;
  config.artificial_stress = 0.3;
  UlsphSolver<double, 3> solver(particles, PerfectlyPlasticAluminium(), config);
  VelocityConstraint<double, 3> top;
  for (std::uint32_t i = 0; i < solver.size(); ++i)
    if (particles.position[i][2] > 3e-3) top.particles.push_back(i);
  top.constrained = {false, false, true};
  const int id = solver.AddVelocityConstraint(top);
  const double dt = solver.StableTimeStep();
  auto push = [](const State<double, 3>&, std::vector<Vec<double, 3>>& f) { f[0][0] += 1.0; };
  solver.Step(dt, push);
  test::HeapGuard guard;
  for (int s = 0; s < 10; ++s) {
    solver.SetConstraintVelocity(id, Vec<double, 3>(0, 0, -5));
    ASSERT_EQ(solver.Step(dt, push).status, StepStatus::kOk);
  }
  solver.ResetToReference(600);
  EXPECT_EQ(guard.Allocations(), 0);
}

TEST(Ulsph, ReportsAParticleWithMoreNeighboursThanItsCapacity) {
  // Capacity = the largest initial neighbour count exactly (factor 1): a uniform compression
  // brings more neighbours into every support, and the step reports the first particle whose
  // list is full instead of writing past it.
  const auto particles = MakeCylinder3D<double>(4e-3, 4e-3, 1e-3);
  auto config = Config3D();
  config.neighbour_capacity_factor = 1;
  UlsphSolver<double, 3> solver(particles, Rubber<double>(), config);
  EXPECT_EQ(solver.neighbour_capacity(), solver.initial_max_neighbours());
  solver.SetInitialState([](const Vec<double, 3>&) { return kZero3; },
                         [](const Vec<double, 3>& X) -> Vec<double, 3> { return -3000.0 * X; });
  StepReport report;
  for (int s = 0; s < 2000 && report.status == StepStatus::kOk; ++s)
    report = solver.Step(solver.StableTimeStep());
  EXPECT_EQ(report.status, StepStatus::kNeighbourCapacityExceeded);
  EXPECT_GE(report.particle, 0);
  EXPECT_STREQ(ToString(report.status), "neighbour capacity exceeded");
}

TEST(Ulsph, ReportsABodyThatOutgrowsItsCells) {
  // One particle set 30 mm off the body (alone, no neighbours) and flung away at 1000 m/s: the
  // bounding box soon needs more than the 8x the initial cells that were reserved.
  const auto particles = MakeCylinder3D<double>(4e-3, 4e-3, 1e-3);
  UlsphSolver<double, 3> solver(particles, Rubber<double>(), Config3D());
  const Vec<double, 3> first = particles.position[0];
  ASSERT_EQ(solver
                .SetInitialState(
                    [&](const Vec<double, 3>& X) -> Vec<double, 3> {
                      return X == first ? Vec<double, 3>(30e-3, 0, 0) : kZero3;
                    },
                    [&](const Vec<double, 3>& X) -> Vec<double, 3> {
                      return X == first ? Vec<double, 3>(1000, 0, 0) : kZero3;
                    })
                .status,
            StepStatus::kOk);
  StepReport report;
  int steps = 0;
  for (; steps < 5000 && report.status == StepStatus::kOk; ++steps) {
    report = solver.Step(solver.StableTimeStep());
  }
  EXPECT_EQ(report.status, StepStatus::kCellCapacityExceeded);
  EXPECT_GT(steps, 1);
}

TEST(Ulsph, RejectsWhatItDoesNotSupportNamingIt) {
  auto expect_throw = [](auto make, const std::string& text) {
    try {
      make();
      ADD_FAILURE() << "expected std::invalid_argument mentioning '" << text << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  const auto axi = MakeAxisymmetricCylinder<double>(4e-3, 4e-3, 1e-3);
  expect_throw([&] { UlsphSolver<double, 2> s(axi, Rubber<double>(), UlsphConfig<double>{}); },
               "axisymmetric");
  const auto quarter = MakeCylinder3D<double>(4e-3, 4e-3, 1e-3, true);
  expect_throw([&] { UlsphSolver<double, 3> s(quarter, Rubber<double>(), Config3D()); },
               "symmetry planes");
  auto stvk = Rubber<double>();
  stvk.elastic_law = ElasticLaw::kStVenantKirchhoff;
  const auto full = MakeCylinder3D<double>(4e-3, 4e-3, 1e-3);
  expect_throw([&] { UlsphSolver<double, 3> s(full, stvk, Config3D()); }, "St Venant-Kirchhoff");
  auto config = Config3D();
  config.neighbour_capacity_factor = 0.5;
  expect_throw([&] { UlsphSolver<double, 3> s(full, Rubber<double>(), config); },
               "neighbour_capacity_factor must be in [1, 100], got 0.5");
}

// ---- tensile instability (issue 8; seed Section 6.2) ----

// A plane-strain bar 16 x 4 mm (dx = 0.25 mm, 1024 particles) pulled along x by its end layers
// (two spacings each, x prescribed, y free) from a homogeneous stretching flow, to an engineering
// strain over `ramp` wave transits of its length, then held for `hold` transits. Returns the
// neighbourhood metrics at the end (a bad status fails the test and ends the run).
template <typename Solver>
NeighbourhoodMetrics<double> PullBar(Solver& solver, const ReferenceParticles<double, 2>& particles,
                                     double strain, double ramp = 20, double hold = 0) {
  const double L = 16e-3, dx = particles.spacing;
  VelocityConstraint<double, 2> left, right;
  for (std::uint32_t i = 0; i < particles.size(); ++i) {
    if (particles.position[i][0] < 2 * dx) left.particles.push_back(i);
    if (particles.position[i][0] > L - 2 * dx) right.particles.push_back(i);
  }
  left.constrained = right.constrained = {true, false};
  const double transit = L / solver.WaveSpeed();
  const double speed = 0.5 * strain * L / (ramp * transit);  // each end [m/s]
  left.velocity = Vec<double, 2>(-speed, 0);
  right.velocity = Vec<double, 2>(speed, 0);
  const int left_id = solver.AddVelocityConstraint(left);
  const int right_id = solver.AddVelocityConstraint(right);
  solver.SetInitialState([](const Vec<double, 2>&) { return Vec<double, 2>::Zero(); },
                         [&](const Vec<double, 2>& X) -> Vec<double, 2> {
                           return {speed * (2 * X[0] / L - 1), 0};
                         });
  const double dt = solver.StableTimeStep();
  const auto ramp_steps = static_cast<int>(ramp * transit / dt);
  const auto steps = ramp_steps + static_cast<int>(hold * transit / dt);
  for (int s = 0; s < steps; ++s) {
    if (s == ramp_steps) {
      solver.SetConstraintVelocity(left_id, Vec<double, 2>::Zero());
      solver.SetConstraintVelocity(right_id, Vec<double, 2>::Zero());
    }
    const auto report = solver.Step(dt);
    EXPECT_EQ(report.status, StepStatus::kOk) << ToString(report.status) << " at step " << s;
    if (report.status != StepStatus::kOk) break;
  }
  const double support = 2 * 1.2 * dx;
  const auto neighbours = FindInitialNeighbours<double, 2>(particles.position, support);
  return MeasureNeighbourhood<double, 2>(particles.position, solver.state().x, neighbours, support);
}

void Print(const char* what, const NeighbourhoodMetrics<double>& m) {
  std::printf(
      "%s: nearest-neighbour ratio max %.3f min %.3f, bond stretch %.3f, "
      "%d particles lost half their neighbours\n",
      what, m.max_nearest_ratio, m.min_nearest_ratio, m.max_bond_stretch, m.particles_lost_half);
}

ReferenceParticles<double, 2> Bar() {
  return MakeBox<double, 2>(Geometry::kPlaneStrain, Vec<double, 2>::Zero(),
                            Vec<double, 2>(16e-3, 4e-3), 0.25e-3);
}

TEST(Ulsph, ElasticBarInTensionFracturesNumericallyInClassicalSphButNotInTotalLagrangian) {
  // Rubber (E = 2 MPa, nu = 0.3) pulled to 30 %. Measured:
  //   TL: ratio max 0.997 min 0.876, bond stretch 1.52, 0 particles lost half (smooth stretch);
  //   UL: ratio max 1.08 min 0.62, bond stretch 15.1, 20 particles lost half: the columns pair
  //       up (clumping from 3 % strain on) and the bar parts across its middle.
  auto rubber = Rubber<double>();
  rubber.poisson_ratio = 0.3;
  const auto particles = Bar();
  SolverConfig<double> config;
  TlsphSolver<double, 2> tl(particles, rubber, config);
  UlsphSolver<double, 2> ul(particles, rubber, UlsphConfigFrom(config));
  const auto t = PullBar(tl, particles, 0.3);
  const auto u = PullBar(ul, particles, 0.3);
  Print("TL elastic 30 %", t);
  Print("UL elastic 30 %", u);
  EXPECT_EQ(t.particles_lost_half, 0);
  EXPECT_LT(t.max_nearest_ratio, 1.05);
  EXPECT_GT(t.min_nearest_ratio, 0.8);
  EXPECT_LT(t.max_bond_stretch, 2.0);
  EXPECT_GT(u.max_bond_stretch, 5.0);    // a gap of four spacings or more
  EXPECT_LT(u.min_nearest_ratio, 0.75);  // clumped pairs
}

TEST(Ulsph, PlasticBarInTensionFracturesNumericallyInClassicalSphButNotInTotalLagrangian) {
  // Aluminium, perfectly plastic at 200 MPa, pulled to 30 %; the plane-strain bar necks (a
  // physical, diffuse neck in TL). Measured:
  //   TL: ratio max 1.000 min 0.463 (across the neck), bond stretch 2.06, 0 particles lost half;
  //   UL: ratio max 1.004 min 0.576, bond stretch 3.41, 252 particles lost half.
  // (The bond stretch does not separate them here: the neck itself stretches TL's bonds.)
  const auto particles = Bar();
  SolverConfig<double> config;
  TlsphSolver<double, 2> tl(particles, PerfectlyPlasticAluminium(), config);
  UlsphSolver<double, 2> ul(particles, PerfectlyPlasticAluminium(), UlsphConfigFrom(config));
  const auto t = PullBar(tl, particles, 0.3);
  const auto u = PullBar(ul, particles, 0.3);
  Print("TL J2 30 %", t);
  Print("UL J2 30 %", u);
  EXPECT_EQ(t.particles_lost_half, 0);
  EXPECT_LT(t.max_nearest_ratio, 1.05);
  EXPECT_GT(u.particles_lost_half, 100);
}

TEST(Ulsph, ArtificialStressKeepsAHeldStretchMoreOrdered) {
  // The elastic bar pulled to 5 % over 5 transits and held for 5, with a little artificial
  // viscosity (alpha = 0.2; without any, the artificial stress itself drives the clumped pairs
  // unstable here). Measured: without artificial stress ratio min 0.63, bond stretch 3.35; with
  // eps = 0.3, n = 4 ratio min 0.88, bond stretch 1.41: fewer clumps, not none.
  auto rubber = Rubber<double>();
  rubber.poisson_ratio = 0.3;
  const auto particles = Bar();
  auto config = UlsphConfigFrom(SolverConfig<double>{});
  config.viscosity_linear = 0.2;
  UlsphSolver<double, 2> plain(particles, rubber, config);
  config.artificial_stress = 0.3;
  UlsphSolver<double, 2> stressed(particles, rubber, config);
  const auto p = PullBar(plain, particles, 0.05, 5, 5);
  const auto s = PullBar(stressed, particles, 0.05, 5, 5);
  Print("UL elastic 5 % held, no artificial stress", p);
  Print("UL elastic 5 % held, artificial stress 0.3", s);
  EXPECT_LT(p.min_nearest_ratio, 0.7);
  EXPECT_GT(p.max_bond_stretch, 2.5);
  EXPECT_GT(s.min_nearest_ratio, 0.85);
  EXPECT_LT(s.max_bond_stretch, 1.7);
}

}  // namespace
}  // namespace forgetwin::solver
