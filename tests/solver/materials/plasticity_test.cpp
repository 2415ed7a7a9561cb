// J2 thermo-viscoplastic return mapping (solver/materials/plasticity.hpp): homogeneous uniaxial
// compression of a material point against the flow laws, adiabatic heating, and the solver's small
// block.
#include "solver/materials/plasticity.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver/explicit/tlsph.hpp"

namespace forgetwin::solver {
namespace {

const LameConstants<double> kAluminium = LameFromYoung(70e9, 0.33);

struct UniaxialResult {
  double axial_stress;  // Cauchy, compressive positive [Pa]
  double plastic_strain, plastic_rate;
  double work;  // int sigma d(eps) per current volume, compressive positive [J/m^3]
};

// Compresses a material point to a true strain at a constant true strain rate, stress-free
// laterally (the lateral stretch found by a secant iteration each step).
UniaxialResult CompressMaterialPoint(const FlowLaw<double>& law, double strain, double rate,
                                     double temperature, int steps = 800,
                                     double* temperature_rise = nullptr, double rho_c = 0) {
  PlasticPoint<double> point;
  Mat3<double> F_old = Mat3<double>::Identity();
  double lateral = 1.0, work = 0, previous_axial = 0, T = temperature;
  const double dt = strain / rate / steps;
  UniaxialResult out{};
  for (int s = 1; s <= steps; ++s) {
    const double axial = std::exp(-rate * dt * s);
    auto lateral_stress = [&](double a, PlasticPoint<double> p, ReturnMappingResult<double>* r) {
      const Mat3<double> F = Eigen::Vector3d(a, a, axial).asDiagonal();
      *r = J2ReturnMapping(kAluminium, law, F_old, F, T, dt, p);
      const Mat3<double> sigma = r->P * F.transpose() / F.determinant();
      return sigma(0, 0);
    };
    ReturnMappingResult<double> r;
    double a0 = lateral, a1 = lateral * (1 + 1e-4);
    double f0 = lateral_stress(a0, point, &r), f1 = lateral_stress(a1, point, &r);
    for (int it = 0; it < 30 && std::abs(f1) > 1e-6 && f1 != f0; ++it) {
      const double a2 = a1 - f1 * (a1 - a0) / (f1 - f0);
      a0 = a1, f0 = f1, a1 = a2;
      f1 = lateral_stress(a1, point, &r);
    }
    lateral = a1;
    const Mat3<double> F = Eigen::Vector3d(lateral, lateral, axial).asDiagonal();
    r = J2ReturnMapping(kAluminium, law, F_old, F, T, dt, point);
    EXPECT_TRUE(r.converged);
    const double sigma_axial = -(r.P * F.transpose() / F.determinant())(2, 2);
    work += 0.5 * (sigma_axial + previous_axial) * rate * dt;
    previous_axial = sigma_axial;
    if (temperature_rise) T += 0.9 * r.dissipation / F.determinant() / rho_c;
    F_old = F;
    out = {sigma_axial, point.plastic_strain, point.plastic_rate, work};
  }
  if (temperature_rise) *temperature_rise = T - temperature;
  return out;
}

void ExpectFlowStressFollowsTheLaw(const FlowLaw<double>& law) {
  // Several (strain, rate, temperature): the axial Cauchy stress within 0.5 % of the law at the
  // point's plastic strain and rate.
  for (double strain : {0.1, 0.4, 0.7})
    for (double rate : {0.01, 1.0, 10.0})
      for (double T : {573.0, 673.0, 723.0}) {
        const auto r = CompressMaterialPoint(law, strain, rate, T);
        const double expected = Evaluate(law, r.plastic_strain, r.plastic_rate, T);
        EXPECT_NEAR(r.axial_stress / expected, 1.0, 5e-3)
            << "strain " << strain << " rate " << rate << " T " << T;
        EXPECT_NEAR(r.plastic_rate / rate, 1.0, 2e-2);
      }
}

TEST(J2ReturnMapping, UniaxialCompressionFollowsJohnsonCookEq31) {
  ExpectFlowStressFollowsTheLaw(SeedTable1JohnsonCook<double>());
}

TEST(J2ReturnMapping, UniaxialCompressionFollowsHenselSpittel) {
  HenselSpittelParams<double> hs;  // a plausible hot-working set (T in C inside the law)
  hs.A = 600e6, hs.m1 = -0.0025, hs.m2 = 0.05, hs.m3 = 0.12, hs.m4 = -0.004, hs.m7 = -0.3;
  ExpectFlowStressFollowsTheLaw(hs);
}

TEST(J2ReturnMapping, UniaxialCompressionFollowsZenerHollomon) {
  ZenerHollomonParams<double> zh;
  zh.alpha_per_Pa = {0.015e-6, 0, 0, 0, 0, 0};
  zh.n = {5.0, 0, 0, 0, 0, 0};
  zh.activation_energy_J_per_mol = {150e3, 0, 0, 0, 0, 0};
  zh.ln_A = {22.0, 0, 0, 0, 0, 0};
  ExpectFlowStressFollowsTheLaw(zh);
}

// A table sampled from a Hensel-Spittel set on a coarse grid, rising from zero stress at strain
// 0: the flow stress has kinks at every node (strain, rate and temperature), which the
// safeguarded Newton iteration must cross; CompressMaterialPoint expects convergence every step.
TEST(J2ReturnMapping, UniaxialCompressionFollowsATabulatedLawAcrossItsKinks) {
  HenselSpittelParams<double> hs;
  hs.A = 600e6, hs.m1 = -0.0025, hs.m2 = 0.05, hs.m3 = 0.12, hs.m4 = -0.004, hs.m7 = -0.3;
  TabulatedFlowParams<double> table;
  table.temperatures = {550.0, 650.0, 750.0};          // K
  table.strain_rates = {0.005, 0.05, 0.5, 5.0, 50.0};  // 1/s
  table.strains = {0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8};
  for (double T : table.temperatures)
    for (double rate : table.strain_rates)
      for (double eps : table.strains)
        table.stress.push_back(eps == 0.0 ? 0.0 : FlowStress(hs, eps, rate, T));
  ExpectFlowStressFollowsTheLaw(table);
}

TEST(J2ReturnMapping, AdiabaticHeatingMatchesPlasticWork) {
  // dT = beta int sigma d(eps) / (rho c), within 1 % (the elastic energy is a small part).
  const double rho_c = 2810.0 * 960.0, rise_expected_factor = 0.9 / rho_c;
  double rise = 0;
  const auto r =
      CompressMaterialPoint(SeedTable1JohnsonCook<double>(), 0.7, 1.0, 673.0, 1400, &rise, rho_c);
  EXPECT_GT(rise, 1.0);
  EXPECT_NEAR(rise / (rise_expected_factor * r.work), 1.0, 1e-2);
}

TEST(J2ReturnMapping, ElasticStepKeepsThePlasticState) {
  PlasticPoint<double> point;
  Mat3<double> F = Mat3<double>::Identity();
  F(2, 2) = 0.9999;  // 1e-4 strain: 7 MPa, far below the 400 C yield stress
  const auto r = J2ReturnMapping(kAluminium, FlowLaw<double>(SeedTable1JohnsonCook<double>()),
                                 Mat3<double>(Mat3<double>::Identity()), F, 673.0, 1e-3, point);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(point.plastic_strain, 0.0);
  EXPECT_EQ(r.dissipation, 0.0);
}

// A plastic step of compression with shear at 673 K from a point already at strain 0.2: the
// setting of the implicit solver's tangent (issue 18: the constitutive update).
struct PlasticStep {
  FlowLaw<double> law = SeedTable1JohnsonCook<double>();
  Mat3<double> F_old, F;
  PlasticPoint<double> point;
  double temperature = 673.0, dt = 1e-2;
  PlasticStep() {
    F_old = Eigen::Vector3d(1.10, 1.10, 0.83).asDiagonal();
    F = Eigen::Vector3d(1.104, 1.104, 0.8233).asDiagonal();
    F(0, 2) = 0.002;
    point.plastic_strain = 0.2;
    point.plastic_rate = 0.8;
    point.be_bar = Eigen::Vector3d(1.0002, 1.0002, 0.9996).asDiagonal();  // 13 MPa: elastic
  }
};

TEST(J2ReturnMappingFromYield, GivesTheBitsOfTheFullReturn) {
  // The yield check's flow stress handed in (the implicit solver evaluates it once an
  // increment) changes nothing.
  const PlasticStep c;
  PlasticPoint<double> full = c.point, given = c.point;
  const auto a = J2ReturnMapping(kAluminium, c.law, c.F_old, c.F, c.temperature, c.dt, full);
  const double yield0 = Evaluate(c.law, c.point.plastic_strain, 0.0, c.temperature);
  const auto b =
      J2ReturnMappingFromYield(kAluminium, c.law, c.F_old, c.F, c.temperature, c.dt, yield0, given);
  ASSERT_GT(a.iterations, 0);  // plastic
  EXPECT_TRUE(a.P == b.P);
  EXPECT_TRUE(full.be_bar == given.be_bar);
  EXPECT_EQ(full.plastic_strain, given.plastic_strain);
  EXPECT_EQ(a.dissipation, b.dissipation);
}

TEST(J2ReturnMappingNear, MatchesTheFullReturnToSecondOrderInTheDistance) {
  // Each component of F moved by h = 1e-7 (the tangent's forward differences): the linearised
  // return's stress within 1e-11 of |P| of the full one (measured 1.7e-12: the full iteration's
  // own tolerance, 2.2e-13 |s_trial| on the yield condition; the linearisation's error is second
  // order, about (h/eps)^2 |P|), so the forward-difference tangents agree within 1e-6 relative
  // (measured 5e-8).
  const PlasticStep c;
  PlasticPoint<double> point = c.point;
  const auto trial = J2ReturnMapping(kAluminium, c.law, c.F_old, c.F, c.temperature, c.dt, point);
  ASSERT_GT(trial.linearisation.dgamma, 0.0);
  const double h = 1e-7;
  double worst_stress = 0, worst_tangent = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      Mat3<double> F = c.F;
      F(a, b) += h;
      PlasticPoint<double> full_point = c.point, near_point = c.point;
      const auto full =
          J2ReturnMapping(kAluminium, c.law, c.F_old, F, c.temperature, c.dt, full_point);
      const auto near = J2ReturnMappingNear(kAluminium, c.law, c.F_old, F, c.temperature, c.dt,
                                            trial.linearisation, near_point);
      EXPECT_TRUE(near.converged);
      worst_stress = std::max(worst_stress, (near.P - full.P).norm() / full.P.norm());
      const Mat3<double> d_full = (full.P - trial.P) / h, d_near = (near.P - trial.P) / h;
      worst_tangent = std::max(worst_tangent, (d_near - d_full).norm() / d_full.norm());
      EXPECT_NEAR(near_point.plastic_strain, full_point.plastic_strain, 1e-13);
    }
  std::printf("linearised return: stress %.2e of |P|, tangent column %.2e\n", worst_stress,
              worst_tangent);
  EXPECT_LT(worst_stress, 1e-11);
  EXPECT_LT(worst_tangent, 1e-6);
}

TEST(J2ReturnMappingNear, ReturnsElasticallyInsideTheYieldSurfaceAndFullyAfterAnElasticStep) {
  const PlasticStep c;
  // A near-elastic root (dgamma 0) and a trial outside the surface: the full iteration.
  ReturnLinearisation<double> elastic;
  elastic.yield0 = Evaluate(c.law, c.point.plastic_strain, 0.0, c.temperature);
  PlasticPoint<double> full_point = c.point, near_point = c.point;
  const auto full =
      J2ReturnMapping(kAluminium, c.law, c.F_old, c.F, c.temperature, c.dt, full_point);
  const auto near = J2ReturnMappingNear(kAluminium, c.law, c.F_old, c.F, c.temperature, c.dt,
                                        elastic, near_point);
  EXPECT_TRUE(near.P == full.P);
  // Unloading (F back to F_old) from a plastic root: elastic, the plastic state kept.
  PlasticPoint<double> point = c.point;
  const auto trial = J2ReturnMapping(kAluminium, c.law, c.F_old, c.F, c.temperature, c.dt, point);
  PlasticPoint<double> unloaded = c.point;
  const auto back = J2ReturnMappingNear(kAluminium, c.law, c.F_old, c.F_old, c.temperature, c.dt,
                                        trial.linearisation, unloaded);
  EXPECT_EQ(back.iterations, 0);
  EXPECT_EQ(unloaded.plastic_strain, c.point.plastic_strain);
  // A root far from this trial (a quarter of its multiplier, slope understated): the step would
  // leave the bracket, so the full iteration answers, converged.
  ReturnLinearisation<double> far = trial.linearisation;
  far.dgamma *= 0.25;
  far.d_yield_d_dgamma = -1.9 * kAluminium.mu;
  PlasticPoint<double> far_point = c.point, exact_point = c.point;
  const auto from_far =
      J2ReturnMappingNear(kAluminium, c.law, c.F_old, c.F, c.temperature, c.dt, far, far_point);
  const auto exact =
      J2ReturnMapping(kAluminium, c.law, c.F_old, c.F, c.temperature, c.dt, exact_point);
  EXPECT_TRUE(from_far.converged);
  EXPECT_GT(from_far.iterations, 1);
  EXPECT_LT((from_far.P - exact.P).norm(), 1e-11 * exact.P.norm());
}

TEST(J2ReturnMapping, SolverBlockMatchesTheMaterialPoint) {
  // A small block whose every particle follows the homogeneous velocity v = L x: each particle's
  // stress equals the material point's under the same F history (1e-9 relative).
  const auto particles = MakeBox<double, 3>(Geometry::kThreeD, Vec<double, 3>::Zero(),
                                            Vec<double, 3>::Constant(4e-3), 1e-3);
  Material<double> material;
  material.flow_law = SeedTable1JohnsonCook<double>();
  SolverConfig<double> config;
  config.kernel.h_over_dx = 1.05;
  TlsphSolver<double, 3> solver(particles, material, config);
  solver.SetUniformTemperature(673.0);
  const double rate = 0.5;  // [1/s] in z, lateral rate/2: isochoric
  for (std::uint32_t i = 0; i < solver.size(); ++i) {
    VelocityConstraint<double, 3> c;
    c.particles = {i};
    c.constrained = {true, true, true};
    c.velocity =
        Vec<double, 3>(0.5 * rate * particles.position[i][0], 0.5 * rate * particles.position[i][1],
                       -rate * particles.position[i][2]);
    solver.AddVelocityConstraint(c);
  }
  PlasticPoint<double> point;
  Mat3<double> F_old = Mat3<double>::Identity();
  const double dt = 2e-4;
  ReturnMappingResult<double> expected;
  for (int s = 0; s < 500; ++s) {
    // Exact F of the drift x += dt v with constant v = L X: F = I + t L.
    const double t = dt * (s + 1);
    const Mat3<double> F =
        Eigen::Vector3d(1 + 0.5 * rate * t, 1 + 0.5 * rate * t, 1 - rate * t).asDiagonal();
    expected = J2ReturnMapping(kAluminium, *material.flow_law, F_old, F, 673.0, dt, point);
    F_old = F;
    ASSERT_EQ(solver.Step(dt).status, StepStatus::kOk);
  }
  for (std::size_t i = 0; i < solver.size(); ++i) {
    ASSERT_LT((solver.state().P[i] - expected.P).norm(), 1e-9 * expected.P.norm()) << i;
    ASSERT_NEAR(solver.state().plastic[i].plastic_strain, point.plastic_strain, 1e-9);
  }
  EXPECT_NEAR(solver.state().heat_source[0], 0.9 * expected.dissipation / dt,
              1e-9 * solver.state().heat_source[0]);
}

}  // namespace
}  // namespace forgetwin::solver
