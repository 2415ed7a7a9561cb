// Flow-stress laws of solver/materials/flow_stress.hpp: each law against its formula written out by
// hand, its documented clamps, that every parameter has an effect, and analytic slopes against
// central differences.
#include "solver/materials/flow_stress.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "tests/support/heap_guard.hpp"

namespace forgetwin::solver {
namespace {

// Relative tolerance of a law against its hand-written formula: the two evaluate the same
// expression in a different order, so a few ulps in double; float has 2^-24 = 6e-8 per operation.
template <typename S>
constexpr double FormulaTolerance() {
  return std::is_same_v<S, float> ? 1.0e-5 : 1.0e-12;
}

template <typename S>
class JohnsonCookTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(JohnsonCookTyped, Scalars);

// Eq. 31 written out in double, independently of the header's factorisation.
double JohnsonCookByHand(double A, double B, double n, double C, double rate0, double Tr, double Tm,
                         double m, double eps, double rate, double T) {
  const double t_star = (T - Tr) / (Tm - Tr);
  return (A + B * std::pow(eps, n)) * (1.0 + C * std::log(rate / rate0)) *
         (1.0 - std::pow(t_star, m));
}

struct State {
  double strain;       // 1
  double rate;         // 1/s
  double temperature;  // K
};

// Points inside every clamp: eps > 0, rate > rate0 = 0.1 1/s, Tr < T < Tm.
const std::vector<State> kJohnsonCookPoints = {
    {0.05, 0.2, 350.0}, {0.1, 1.0, 673.15}, {0.5, 10.0, 573.0}, {0.92, 100.0, 900.0}};

TYPED_TEST(JohnsonCookTyped, MatchesEquation31ByHand) {
  using S = TypeParam;
  const auto p = SeedTable1JohnsonCook<S>();
  for (const State& s : kJohnsonCookPoints) {
    const double expected = JohnsonCookByHand(420e6, 465e6, 0.5088, 0.862, 0.1, 298.15, 914.15,
                                              0.081, s.strain, s.rate, s.temperature);
    const double got = static_cast<double>(FlowStress(p, S(s.strain), S(s.rate), S(s.temperature)));
    EXPECT_NEAR(got / expected, 1.0, FormulaTolerance<S>()) << "eps " << s.strain;
  }
}

// The value of x as the program runs, hidden from the optimiser: GCC folds libm calls on
// constants at compile time with MPFR (correctly rounded), which may differ in the last bit from
// the run-time libm, so two calls with the same constant arguments inlined at different sites
// need not agree bit for bit. The solver never sees compile-time constants.
template <typename S>
S AtRunTime(S x) {
  volatile S v = x;
  return v;
}

TYPED_TEST(JohnsonCookTyped, RateBelowReferenceFloorsRateFactorAtOne) {
  using S = TypeParam;
  const auto p = SeedTable1JohnsonCook<S>();
  const S eps = AtRunTime(S(0.2)), temperature = AtRunTime(S(673.15));
  const S at_reference = FlowStress(p, eps, S(0.1), temperature);
  EXPECT_EQ(FlowStress(p, eps, S(0.01), temperature), at_reference);
  EXPECT_EQ(FlowStress(p, eps, S(0), temperature), at_reference);  // ln 0 never taken
}

TYPED_TEST(JohnsonCookTyped, TemperatureAtOrBelowReferenceGivesFullStrength) {
  using S = TypeParam;
  const auto p = SeedTable1JohnsonCook<S>();
  const S full = (p.A + p.B * std::pow(S(0.2), p.n)) * (S(1) + p.C * std::log(S(10)));
  EXPECT_NEAR(static_cast<double>(FlowStress(p, S(0.2), S(1), S(298.15)) / full), 1.0,
              FormulaTolerance<S>());
  EXPECT_NEAR(static_cast<double>(FlowStress(p, S(0.2), S(1), S(200)) / full), 1.0,
              FormulaTolerance<S>());
}

TYPED_TEST(JohnsonCookTyped, TemperatureAtOrAboveMeltGivesZero) {
  using S = TypeParam;
  const auto p = SeedTable1JohnsonCook<S>();
  EXPECT_EQ(FlowStress(p, S(0.2), S(1), S(914.15)), S(0));
  EXPECT_EQ(FlowStress(p, S(0.2), S(1), S(1200)), S(0));
}

TYPED_TEST(JohnsonCookTyped, ZeroOrNegativeStrainGivesA) {
  using S = TypeParam;
  const auto p = SeedTable1JohnsonCook<S>();
  // At the reference rate and temperature every other factor is exactly 1.
  EXPECT_EQ(FlowStress(p, S(0), S(0.1), S(298.15)), p.A);
  EXPECT_EQ(FlowStress(p, S(-0.01), S(0.1), S(298.15)), p.A);
}

// Each of the 8 parameters, m included, changes the stress by more than 0.1 % when raised 10 %
// (LAMMPS reads the thermal exponent and ignores it: the trap this test guards).
TEST(JohnsonCook, EveryParameterChangesTheStress) {
  using P = JohnsonCookParams<double>;
  const std::vector<double P::*> fields = {&P::A,
                                           &P::B,
                                           &P::n,
                                           &P::C,
                                           &P::reference_rate,
                                           &P::reference_temperature,
                                           &P::melt_temperature,
                                           &P::m};
  const P base = SeedTable1JohnsonCook<double>();
  const double reference = FlowStress(base, 0.3, 5.0, 673.15);
  for (std::size_t i = 0; i < fields.size(); ++i) {
    P changed = base;
    changed.*fields[i] *= 1.1;
    const double stress = FlowStress(changed, 0.3, 5.0, 673.15);
    EXPECT_GT(std::abs(stress / reference - 1.0), 1.0e-3) << "parameter index " << i;
  }
}

// The data README: Table 1 gives about 22 MPa at strain 0.1 and 29 MPa at 0.5 for 400 C and
// 0.1 1/s; checked within 5 %.
TEST(JohnsonCook, SeedTable1At400CMatchesDataReadme) {
  const auto p = SeedTable1JohnsonCook<double>();
  EXPECT_NEAR(FlowStress(p, 0.1, 0.1, 673.15) / 22.0e6, 1.0, 0.05);
  EXPECT_NEAR(FlowStress(p, 0.5, 0.1, 673.15) / 29.0e6, 1.0, 0.05);
}

// Central difference of f at x with relative step 1e-5: truncation ~1e-10 and rounding ~1e-11
// relative, well inside the 1e-6 the slope tests ask for.
double CentralDifference(const std::function<double(double)>& f, double x) {
  const double h = 1.0e-5 * std::abs(x);
  return (f(x + h) - f(x - h)) / (2.0 * h);
}

template <typename Params>
void ExpectSlopesMatchCentralDifferences(const Params& p, const std::vector<State>& points) {
  for (const State& s : points) {
    const FlowStressSlopes<double> got = FlowStressAndSlopes(p, s.strain, s.rate, s.temperature);
    EXPECT_EQ(got.stress, FlowStress(p, s.strain, s.rate, s.temperature));
    const double d_eps = CentralDifference(
        [&](double e) { return FlowStress(p, e, s.rate, s.temperature); }, s.strain);
    const double d_rate = CentralDifference(
        [&](double r) { return FlowStress(p, s.strain, r, s.temperature); }, s.rate);
    EXPECT_NEAR(got.d_stress_d_strain / d_eps, 1.0, 1.0e-6) << "eps " << s.strain;
    EXPECT_NEAR(got.d_stress_d_rate / d_rate, 1.0, 1.0e-6) << "eps " << s.strain;
  }
}

TEST(JohnsonCook, SlopesMatchCentralDifferences) {
  ExpectSlopesMatchCentralDifferences(SeedTable1JohnsonCook<double>(), kJohnsonCookPoints);
}

TEST(JohnsonCook, SlopesAreZeroOnTheClampedSide) {
  const auto p = SeedTable1JohnsonCook<double>();
  EXPECT_EQ(FlowStressAndSlopes(p, 0.0, 1.0, 673.15).d_stress_d_strain, 0.0);
  EXPECT_EQ(FlowStressAndSlopes(p, 0.2, 0.05, 673.15).d_stress_d_rate, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Hensel-Spittel: constants of the order published for aluminium alloys (T in C).
template <typename S>
HenselSpittelParams<S> SampleHenselSpittel() {
  HenselSpittelParams<S> p;
  p.A = S(450.0e6);   // Pa
  p.m1 = S(-0.0035);  // 1/C
  p.m2 = S(0.12);
  p.m3 = S(0.09);
  p.m4 = S(-0.004);
  p.m5 = S(-0.0008);  // 1/C
  p.m7 = S(-0.15);
  p.m8 = S(0.0002);  // 1/C
  p.m9 = S(0.05);
  return p;
}

double HenselSpittelByHand(const HenselSpittelParams<double>& p, double eps, double rate,
                           double T_K) {
  const double T = T_K - 273.15;  // C
  return p.A * std::exp(p.m1 * T) * std::pow(eps, p.m2) * std::pow(rate, p.m3) *
         std::exp(p.m4 / eps) * std::pow(1.0 + eps, p.m5 * T) * std::exp(p.m7 * eps) *
         std::pow(rate, p.m8 * T) * std::pow(T, p.m9);
}

const std::vector<State> kHotPoints = {
    {0.05, 0.01, 573.0}, {0.2, 0.1, 673.15}, {0.5, 1.0, 623.0}, {0.9, 10.0, 723.0}};

template <typename S>
class HenselSpittelTyped : public ::testing::Test {};
TYPED_TEST_SUITE(HenselSpittelTyped, Scalars);

TYPED_TEST(HenselSpittelTyped, MatchesFormulaWithCelsiusTemperature) {
  using S = TypeParam;
  const auto p = SampleHenselSpittel<S>();
  for (const State& s : kHotPoints) {
    const double expected =
        HenselSpittelByHand(SampleHenselSpittel<double>(), s.strain, s.rate, s.temperature);
    const double got = static_cast<double>(FlowStress(p, S(s.strain), S(s.rate), S(s.temperature)));
    EXPECT_NEAR(got / expected, 1.0, FormulaTolerance<S>()) << "eps " << s.strain;
  }
}

TEST(HenselSpittel, StrainRateAndTemperatureFloors) {
  const auto p = SampleHenselSpittel<double>();
  EXPECT_EQ(FlowStress(p, 0.0, 1.0, 673.15), FlowStress(p, p.strain_min, 1.0, 673.15));
  EXPECT_EQ(FlowStress(p, 0.2, 0.0, 673.15), FlowStress(p, 0.2, p.rate_min, 673.15));
  EXPECT_EQ(FlowStress(p, 0.2, 1.0, 200.0), FlowStress(p, 0.2, 1.0, 273.15 + p.temperature_min_C));
  EXPECT_TRUE(std::isfinite(FlowStress(p, 0.0, 0.0, 200.0)));
}

TEST(HenselSpittel, EveryParameterChangesTheStress) {
  using P = HenselSpittelParams<double>;
  const std::vector<double P::*> fields = {&P::A,  &P::m1, &P::m2, &P::m3, &P::m4,
                                           &P::m5, &P::m7, &P::m8, &P::m9};
  const P base = SampleHenselSpittel<double>();
  const double reference = FlowStress(base, 0.3, 5.0, 673.15);
  for (std::size_t i = 0; i < fields.size(); ++i) {
    P changed = base;
    changed.*fields[i] *= 1.1;
    EXPECT_GT(std::abs(FlowStress(changed, 0.3, 5.0, 673.15) / reference - 1.0), 1.0e-4)
        << "parameter index " << i;
  }
  // The floors act only when reached: raise each above the state's value.
  P floored = base;
  floored.strain_min = 0.4;
  EXPECT_NE(FlowStress(floored, 0.3, 5.0, 673.15), reference);
  floored = base;
  floored.rate_min = 6.0;
  EXPECT_NE(FlowStress(floored, 0.3, 5.0, 673.15), reference);
  floored = base;
  floored.temperature_min_C = 450.0;
  EXPECT_NE(FlowStress(floored, 0.3, 5.0, 673.15), reference);
}

TEST(HenselSpittel, SlopesMatchCentralDifferences) {
  ExpectSlopesMatchCentralDifferences(SampleHenselSpittel<double>(), kHotPoints);
}

// ---------------------------------------------------------------------------------------------
// Zener-Hollomon: strain-compensated constants of the order published for 7075 (alpha about
// 0.012 1/MPa, n about 5, Q about 150 kJ/mol, ln A about 25).
template <typename S>
ZenerHollomonParams<S> SampleZenerHollomon() {
  ZenerHollomonParams<S> p;
  p.alpha_per_Pa = {S(1.2e-8), S(2.0e-9), S(-1.0e-9), S(5.0e-10), S(-2.0e-10), S(1.0e-10)};
  p.n = {S(5.0), S(-1.0), S(0.8), S(-0.4), S(0.2), S(-0.1)};
  p.activation_energy_J_per_mol = {S(150.0e3), S(20.0e3), S(-15.0e3),
                                   S(8.0e3),   S(-3.0e3), S(1.0e3)};
  p.ln_A = {S(25.0), S(3.0), S(-2.0), S(1.0), S(-0.5), S(0.2)};
  p.polynomial_strain_max = S(0.95);
  p.onset_strain = S(0.03);
  return p;
}

double Poly(const StrainPolynomial<double>& c, double x) {
  double v = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k)
    v += c[k] * std::pow(x, static_cast<double>(k));
  return v;
}

double ZenerHollomonByHand(const ZenerHollomonParams<double>& p, double eps, double rate,
                           double T) {
  const double alpha = Poly(p.alpha_per_Pa, eps);
  const double n = Poly(p.n, eps);
  const double Q = Poly(p.activation_energy_J_per_mol, eps);
  const double A = std::exp(Poly(p.ln_A, eps));
  const double Z = rate * std::exp(Q / (8.314462618 * T));
  const double onset = p.onset_strain > 0.0 ? 1.0 - std::exp(-eps / p.onset_strain) : 1.0;
  return onset / alpha * std::asinh(std::pow(Z / A, 1.0 / n));
}

template <typename S>
class ZenerHollomonTyped : public ::testing::Test {};
TYPED_TEST_SUITE(ZenerHollomonTyped, Scalars);

TYPED_TEST(ZenerHollomonTyped, MatchesArrheniusSinhFormula) {
  using S = TypeParam;
  const auto p = SampleZenerHollomon<S>();
  for (const State& s : kHotPoints) {
    const double expected =
        ZenerHollomonByHand(SampleZenerHollomon<double>(), s.strain, s.rate, s.temperature);
    const double got = static_cast<double>(FlowStress(p, S(s.strain), S(s.rate), S(s.temperature)));
    EXPECT_NEAR(got / expected, 1.0, FormulaTolerance<S>()) << "eps " << s.strain;
  }
}

TEST(ZenerHollomon, OnsetStartsFromZeroAndZeroOnsetStrainKeepsPlainLaw) {
  auto p = SampleZenerHollomon<double>();
  EXPECT_EQ(FlowStress(p, 0.0, 1.0, 673.15), 0.0);
  const double with_onset = FlowStress(p, 0.06, 1.0, 673.15);
  p.onset_strain = 0.0;
  const double plain = FlowStress(p, 0.06, 1.0, 673.15);
  EXPECT_NEAR(with_onset / plain, 1.0 - std::exp(-2.0), 1.0e-14);
  EXPECT_NEAR(plain / ZenerHollomonByHand(p, 0.06, 1.0, 673.15), 1.0, 1.0e-12);
}

TEST(ZenerHollomon, PolynomialsFrozenBeyondStrainMaxAndRateFloored) {
  auto p = SampleZenerHollomon<double>();
  p.onset_strain = 0.0;  // the onset factor would still change with strain
  EXPECT_EQ(FlowStress(p, 1.5, 1.0, 673.15), FlowStress(p, p.polynomial_strain_max, 1.0, 673.15));
  EXPECT_EQ(FlowStress(p, -0.1, 1.0, 673.15), FlowStress(p, 0.0, 1.0, 673.15));
  EXPECT_EQ(FlowStress(p, 0.3, 0.0, 673.15), FlowStress(p, 0.3, p.rate_min, 673.15));
  EXPECT_EQ(FlowStressAndSlopes(p, 1.5, 1.0, 673.15).d_stress_d_strain, 0.0);
}

// Very high Zener-Hollomon parameter (cold, fast): asinh(e^y) for y > 20 without overflow, in
// float as well (e^{90} overflows float).
TEST(ZenerHollomon, HugeZStaysFiniteAndContinuous) {
  auto p = SampleZenerHollomon<float>();
  p.onset_strain = 0.0f;
  const float cold = FlowStress(p, 0.3f, 1.0e3f, 300.0f);
  EXPECT_TRUE(std::isfinite(cold));
  EXPECT_GT(cold, FlowStress(p, 0.3f, 1.0e3f, 400.0f));
  // Continuity across the y = 20 switch, double: the two branches agree to 1e-15 relative.
  double value_below{}, slope_below{}, value_above{}, slope_above{};
  detail::AsinhOfExp(20.0, value_below, slope_below);
  detail::AsinhOfExp(std::nextafter(20.0, 21.0), value_above, slope_above);
  EXPECT_NEAR(value_above / value_below, 1.0, 1.0e-15);
  EXPECT_NEAR(slope_above, slope_below, 1.0e-15);
}

// asinh(e^y) against long double's asinhl(expl(y)) from y = -40 to 60: within 4 ulp (1e-15
// relative) in value and slope, double.
TEST(ZenerHollomon, AsinhOfExpIsExactToAFewUlp) {
  double worst_value = 0, worst_slope = 0;
  for (int k = -4000; k <= 6000; ++k) {
    const double y = 0.01 * k + 0.003;
    double value{}, slope{};
    detail::AsinhOfExp(y, value, slope);
    const long double e = expl(static_cast<long double>(y));
    const long double exact = asinhl(e), exact_slope = e / sqrtl(1.0L + e * e);
    worst_value = std::max(worst_value, static_cast<double>(fabsl(value - exact) / exact));
    worst_slope =
        std::max(worst_slope, static_cast<double>(fabsl(slope - exact_slope) / exact_slope));
  }
  std::printf("asinh(e^y): value %.2e, slope %.2e relative\n", worst_value, worst_slope);
  EXPECT_LT(worst_value, 1.0e-15);
  EXPECT_LT(worst_slope, 1.0e-15);
}

TEST(ZenerHollomon, EveryCoefficientChangesTheStress) {
  using P = ZenerHollomonParams<double>;
  const P base = SampleZenerHollomon<double>();
  const double reference = FlowStress(base, 0.5, 1.0, 673.15);
  const std::vector<StrainPolynomial<double> P::*> polys = {
      &P::alpha_per_Pa, &P::n, &P::activation_energy_J_per_mol, &P::ln_A};
  for (std::size_t i = 0; i < polys.size(); ++i) {
    for (std::size_t k = 0; k < 6; ++k) {
      P changed = base;
      (changed.*polys[i])[k] *= 1.1;
      EXPECT_GT(std::abs(FlowStress(changed, 0.5, 1.0, 673.15) / reference - 1.0), 1.0e-6)
          << "polynomial " << i << " coefficient " << k;
    }
  }
  P changed = base;
  changed.onset_strain = 0.2;
  EXPECT_NE(FlowStress(changed, 0.5, 1.0, 673.15), reference);
  changed = base;
  changed.polynomial_strain_max = 0.4;
  EXPECT_NE(FlowStress(changed, 0.5, 1.0, 673.15), reference);
  changed = base;
  changed.rate_min = 2.0;
  EXPECT_NE(FlowStress(changed, 0.5, 1.0, 673.15), reference);
}

TEST(ZenerHollomon, SlopesMatchCentralDifferences) {
  ExpectSlopesMatchCentralDifferences(SampleZenerHollomon<double>(), kHotPoints);
  auto plain = SampleZenerHollomon<double>();
  plain.onset_strain = 0.0;
  ExpectSlopesMatchCentralDifferences(plain, kHotPoints);
}

// ---------------------------------------------------------------------------------------------
// Tabulated: 2 temperatures x 3 rates x 4 strains, every node value different (no two curves
// proportional), with a rise from zero stress at strain 0 as measured curves have.
template <typename S>
TabulatedFlowParams<S> SampleTable() {
  TabulatedFlowParams<S> p;
  p.temperatures = {S(600), S(700)};       // K
  p.strain_rates = {S(0.1), S(1), S(10)};  // 1/s
  p.strains = {S(0), S(0.02), S(0.1), S(0.5)};
  const double mpa[2][3][4] = {{{0, 90, 120, 100}, {0, 110, 150, 130}, {0, 125, 175, 160}},
                               {{0, 40, 60, 55}, {0, 55, 80, 70}, {0, 65, 100, 95}}};
  for (const auto& by_rate : mpa)
    for (const auto& curve : by_rate)
      for (double v : curve)
        p.stress.push_back(S(v * 1e6));  // Pa
  return p;
}

// The node value of SampleTable<double>() at (temperature i, rate j, strain k), Pa.
double Node(std::size_t i, std::size_t j, std::size_t k) {
  const auto p = SampleTable<double>();
  return p.stress[(i * p.strain_rates.size() + j) * p.strains.size() + k];
}

template <typename S>
class TabulatedTyped : public ::testing::Test {};
TYPED_TEST_SUITE(TabulatedTyped, Scalars);

// Exactly, in float and double: a node's weights are 0 on every axis (ln(r/r_j) = ln 1 = 0).
TYPED_TEST(TabulatedTyped, HitsItsNodesExactly) {
  using S = TypeParam;
  const auto p = SampleTable<S>();
  for (std::size_t i = 0; i < p.temperatures.size(); ++i)
    for (std::size_t j = 0; j < p.strain_rates.size(); ++j)
      for (std::size_t k = 0; k < p.strains.size(); ++k) {
        EXPECT_EQ(FlowStress(p, p.strains[k], p.strain_rates[j], p.temperatures[i]),
                  p.stress[(i * p.strain_rates.size() + j) * p.strains.size() + k])
            << i << " " << j << " " << k;
      }
}

// Between nodes: linear in strain, in ln(rate) (the geometric mean of two rates gives the mean
// of their stresses) and in temperature; a cell's centre gives the mean of its 8 corners.
TEST(Tabulated, LinearInStrainLnRateAndTemperatureBetweenNodes) {
  const auto p = SampleTable<double>();
  // Strain 0.02 + 0.3 (0.1 - 0.02) at 600 K, 1 1/s: 110 + 0.3 (150 - 110) MPa.
  EXPECT_NEAR(FlowStress(p, 0.044, 1.0, 600.0), 122.0e6, 1e-6);
  // Rate 10^0.25 between 1 and 10 1/s, at 700 K, strain 0.1: 80 + 0.25 (100 - 80) MPa.
  EXPECT_NEAR(FlowStress(p, 0.1, std::pow(10.0, 0.25), 700.0), 85.0e6, 1e-6);
  // 630 K between 600 and 700 K, at 0.1 1/s, strain 0.5: 100 + 0.3 (55 - 100) MPa.
  EXPECT_NEAR(FlowStress(p, 0.5, 0.1, 630.0), 86.5e6, 1e-6);
  double mean = 0.0;
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t j = 1; j < 3; ++j)
      for (std::size_t k = 1; k < 3; ++k)
        mean += Node(i, j, k) / 8.0;
  EXPECT_NEAR(FlowStress(p, 0.06, std::sqrt(10.0), 650.0), mean, 1e-6);
}

// Points inside cells (off the nodes, where the interpolant has kinks).
const std::vector<State> kTablePoints = {
    {0.01, 0.3, 610.0}, {0.05, 2.0, 650.0}, {0.3, 0.2, 690.0}, {0.45, 7.0, 640.0}};

TEST(Tabulated, SlopesMatchCentralDifferences) {
  ExpectSlopesMatchCentralDifferences(SampleTable<double>(), kTablePoints);
}

// Outside the table the end values are held, with a zero slope on the clamped argument; the
// other slopes stay those of the interpolant.
TEST(Tabulated, ClampsHoldTheEndValuesWithZeroSlope) {
  const auto p = SampleTable<double>();
  // Strain beyond the last node, and below the first.
  EXPECT_EQ(FlowStress(p, 0.9, 1.0, 600.0), Node(0, 1, 3));
  EXPECT_EQ(FlowStress(p, -0.01, 1.0, 600.0), Node(0, 1, 0));
  EXPECT_EQ(FlowStressAndSlopes(p, 0.9, 1.0, 600.0).d_stress_d_strain, 0.0);
  EXPECT_EQ(FlowStressAndSlopes(p, -0.01, 1.0, 600.0).d_stress_d_strain, 0.0);
  // Rate above the fastest, below the slowest, and 0 (no ln 0 taken).
  EXPECT_EQ(FlowStress(p, 0.1, 100.0, 700.0), Node(1, 2, 2));
  EXPECT_EQ(FlowStress(p, 0.1, 0.01, 700.0), Node(1, 0, 2));
  EXPECT_EQ(FlowStress(p, 0.1, 0.0, 700.0), Node(1, 0, 2));
  EXPECT_EQ(FlowStressAndSlopes(p, 0.1, 100.0, 700.0).d_stress_d_rate, 0.0);
  EXPECT_EQ(FlowStressAndSlopes(p, 0.1, 0.0, 700.0).d_stress_d_rate, 0.0);
  EXPECT_GT(FlowStressAndSlopes(p, 0.05, 0.0, 700.0).d_stress_d_strain, 0.0);
  // Temperature below the coolest and above the hottest.
  EXPECT_EQ(FlowStress(p, 0.5, 10.0, 300.0), Node(0, 2, 3));
  EXPECT_EQ(FlowStress(p, 0.5, 10.0, 900.0), Node(1, 2, 3));
  EXPECT_EQ(FlowStress(p, 0.3, 3.0, 300.0), FlowStress(p, 0.3, 3.0, 600.0));
  EXPECT_TRUE(std::isnan(FlowStress(p, std::nan(""), 1.0, 650.0)));
  EXPECT_TRUE(std::isnan(FlowStress(p, 0.2, 1.0, std::nan(""))));
}

// Every stress node has an effect: raising it by 10 MPa changes the stress inside each cell it
// bounds (sampled at the cell centres next to it).
TEST(Tabulated, EveryNodeChangesTheStressNearIt) {
  const auto base = SampleTable<double>();
  const double temperature = 650.0, rate = std::sqrt(10.0) / 10.0;  // centre of (0.1, 1) 1/s
  for (std::size_t n = 0; n < base.stress.size(); ++n) {
    auto changed = base;
    changed.stress[n] += 10.0e6;
    const std::size_t k = n % base.strains.size();
    const std::size_t j = (n / base.strains.size()) % base.strain_rates.size();
    const double strain = k + 1 < base.strains.size()
                              ? 0.5 * (base.strains[k] + base.strains[k + 1])
                              : 0.5 * (base.strains[k - 1] + base.strains[k]);
    const double r = j == 0 ? rate : rate * std::pow(10.0, static_cast<double>(j));
    EXPECT_GT(std::abs(FlowStress(changed, strain, r, temperature) -
                       FlowStress(base, strain, r, temperature)),
              1.0e5)
        << "node " << n;
  }
}

TEST(Tabulated, DispatchedThroughTheFlowLawVariant) {
  const FlowLaw<double> law = SampleTable<double>();
  EXPECT_EQ(Evaluate(law, 0.05, 2.0, 650.0), FlowStress(SampleTable<double>(), 0.05, 2.0, 650.0));
  EXPECT_EQ(EvaluateWithSlopes(law, 0.05, 2.0, 650.0).d_stress_d_rate,
            FlowStressAndSlopes(SampleTable<double>(), 0.05, 2.0, 650.0).d_stress_d_rate);
}

// The table's vectors are sized at set-up; looking up and interpolating allocates nothing.
TEST(Tabulated, EvaluationIsAllocationFree) {
  const FlowLaw<double> law = SampleTable<double>();
  const auto table = SampleTable<float>();
  double sum = 0.0;
  EXPECT_NO_HEAP_ALLOCATION({
    for (const State& s : kTablePoints) {
      sum += Evaluate(law, s.strain, s.rate, s.temperature);
      sum += EvaluateWithSlopes(law, s.strain, s.rate, s.temperature).d_stress_d_rate;
      sum += static_cast<double>(FlowStressAndSlopes(table, static_cast<float>(s.strain),
                                                     static_cast<float>(s.rate),
                                                     static_cast<float>(s.temperature))
                                     .d_stress_d_strain);
    }
  });
  EXPECT_TRUE(std::isfinite(sum));
}

// ---------------------------------------------------------------------------------------------
// Sellars-Tegart: the constants of the Zener-Hollomon sample, without an onset factor, the
// polynomials used on [0.02, 0.9].
template <typename S>
SellarsTegartParams<S> SampleSellarsTegart() {
  const ZenerHollomonParams<S> zh = SampleZenerHollomon<S>();
  SellarsTegartParams<S> p;
  p.alpha_per_Pa = zh.alpha_per_Pa;
  p.n = zh.n;
  p.activation_energy_J_per_mol = zh.activation_energy_J_per_mol;
  p.ln_A = zh.ln_A;
  p.strain_min = S(0.02);
  p.strain_max = S(0.9);
  return p;
}

// Z = rate exp(Q/(R T)) = A sinh(alpha sigma)^n solved for sigma, written out in double.
double SellarsTegartByHand(const SellarsTegartParams<double>& p, double eps, double rate,
                           double T) {
  const double e = std::clamp(eps, p.strain_min, p.strain_max);
  const double Z = rate * std::exp(Poly(p.activation_energy_J_per_mol, e) / (8.314462618 * T));
  const double A = std::exp(Poly(p.ln_A, e));
  return std::asinh(std::pow(Z / A, 1.0 / Poly(p.n, e))) / Poly(p.alpha_per_Pa, e);
}

template <typename S>
class SellarsTegartTyped : public ::testing::Test {};
TYPED_TEST_SUITE(SellarsTegartTyped, Scalars);

TYPED_TEST(SellarsTegartTyped, SolvesTheSinhLawForTheStress) {
  using S = TypeParam;
  const auto p = SampleSellarsTegart<S>();
  for (const State& s : kHotPoints) {
    const double expected =
        SellarsTegartByHand(SampleSellarsTegart<double>(), s.strain, s.rate, s.temperature);
    const double got = static_cast<double>(FlowStress(p, S(s.strain), S(s.rate), S(s.temperature)));
    EXPECT_NEAR(got / expected, 1.0, FormulaTolerance<S>()) << "eps " << s.strain;
  }
  // The law itself: sinh(alpha sigma)^n A = Z at the stress it returns.
  const auto d = SampleSellarsTegart<double>();
  const double eps = 0.3, rate = 2.0, T = 650.0;
  const double sigma = FlowStress(d, eps, rate, T);
  const double z = rate * std::exp(Poly(d.activation_energy_J_per_mol, eps) / (8.314462618 * T));
  EXPECT_NEAR(std::exp(Poly(d.ln_A, eps)) *
                  std::pow(std::sinh(Poly(d.alpha_per_Pa, eps) * sigma), Poly(d.n, eps)) / z,
              1.0, 1.0e-12);
}

// Inside [strain_min, strain_max] it is the Zener-Hollomon equation without the onset factor.
TEST(SellarsTegart, IsZenerHollomonWithoutOnsetInsideItsRange) {
  auto zh = SampleZenerHollomon<double>();
  zh.onset_strain = 0.0;
  const auto st = SampleSellarsTegart<double>();
  for (const State& s : kHotPoints) {
    EXPECT_EQ(FlowStress(st, s.strain, s.rate, s.temperature),
              FlowStress(zh, s.strain, s.rate, s.temperature));
  }
}

TEST(SellarsTegart, PolynomialsFrozenOutsideTheirRangeAndRateFloored) {
  const auto p = SampleSellarsTegart<double>();
  EXPECT_EQ(FlowStress(p, 0.0, 1.0, 673.15), FlowStress(p, p.strain_min, 1.0, 673.15));
  EXPECT_EQ(FlowStress(p, -0.1, 1.0, 673.15), FlowStress(p, p.strain_min, 1.0, 673.15));
  EXPECT_EQ(FlowStress(p, 1.5, 1.0, 673.15), FlowStress(p, p.strain_max, 1.0, 673.15));
  EXPECT_EQ(FlowStressAndSlopes(p, 0.01, 1.0, 673.15).d_stress_d_strain, 0.0);
  EXPECT_EQ(FlowStressAndSlopes(p, 1.5, 1.0, 673.15).d_stress_d_strain, 0.0);
  EXPECT_EQ(FlowStress(p, 0.3, 0.0, 673.15), FlowStress(p, 0.3, p.rate_min, 673.15));
  EXPECT_EQ(FlowStressAndSlopes(p, 0.3, 0.0, 673.15).d_stress_d_rate, 0.0);
  EXPECT_TRUE(std::isnan(FlowStress(p, std::nan(""), 1.0, 673.15)));
}

TEST(SellarsTegart, EveryCoefficientAndLimitChangesTheStress) {
  using P = SellarsTegartParams<double>;
  const P base = SampleSellarsTegart<double>();
  const double reference = FlowStress(base, 0.5, 1.0, 673.15);
  const std::vector<StrainPolynomial<double> P::*> polys = {
      &P::alpha_per_Pa, &P::n, &P::activation_energy_J_per_mol, &P::ln_A};
  for (std::size_t i = 0; i < polys.size(); ++i) {
    for (std::size_t k = 0; k < 6; ++k) {
      P changed = base;
      (changed.*polys[i])[k] *= 1.1;
      EXPECT_GT(std::abs(FlowStress(changed, 0.5, 1.0, 673.15) / reference - 1.0), 1.0e-6)
          << "polynomial " << i << " coefficient " << k;
    }
  }
  P changed = base;
  changed.strain_min = 0.6;
  EXPECT_NE(FlowStress(changed, 0.5, 1.0, 673.15), reference);
  changed = base;
  changed.strain_max = 0.4;
  EXPECT_NE(FlowStress(changed, 0.5, 1.0, 673.15), reference);
  changed = base;
  changed.rate_min = 2.0;
  EXPECT_NE(FlowStress(changed, 0.5, 1.0, 673.15), reference);
}

// Inside the polynomials' range (at strain_max itself the strain slope has a kink).
TEST(SellarsTegart, SlopesMatchCentralDifferences) {
  ExpectSlopesMatchCentralDifferences(
      SampleSellarsTegart<double>(),
      {{0.05, 0.01, 573.0}, {0.2, 0.1, 673.15}, {0.5, 1.0, 623.0}, {0.85, 10.0, 723.0}});
}

TEST(SellarsTegart, ActivationEnergyIsThePolynomialOnItsRange) {
  const auto p = SampleSellarsTegart<double>();
  double q{}, dq{};
  ActivationEnergyAndSlope(p, 0.3, q, dq);
  EXPECT_NEAR(q, Poly(p.activation_energy_J_per_mol, 0.3), 1.0e-9);
  EXPECT_NEAR(
      dq, CentralDifference([&](double e) { return Poly(p.activation_energy_J_per_mol, e); }, 0.3),
      1.0e-3);
  ActivationEnergyAndSlope(p, 0.95, q, dq);
  EXPECT_EQ(q, Poly(p.activation_energy_J_per_mol, p.strain_max));
  EXPECT_EQ(dq, 0.0);
}

// ---------------------------------------------------------------------------------------------
// The table interpolated in ln Z: SampleTable (600 and 700 K; 0.1, 1, 10 1/s) with the
// Sellars-Tegart sample for Q(eps) and beyond the rates.
template <typename S>
TabulatedLnZFlowParams<S> SampleLnZTable() {
  return {SampleTable<S>(), SampleSellarsTegart<S>()};
}

// The rate at temperature node T_i with the Z of (rate, T), by hand.
double EqualZRate(const SellarsTegartParams<double>& law, double eps, double rate, double T,
                  double T_i) {
  const double q =
      Poly(law.activation_energy_J_per_mol, std::clamp(eps, law.strain_min, law.strain_max));
  return rate * std::exp(q / 8.314462618 * (1.0 / T - 1.0 / T_i));
}

template <typename S>
class TabulatedLnZTyped : public ::testing::Test {};
TYPED_TEST_SUITE(TabulatedLnZTyped, Scalars);

// At a node the rate shift is exactly 0 and the weights 0 or 1: the measured stresses come back
// exactly, in float and double.
TYPED_TEST(TabulatedLnZTyped, HitsItsNodesExactly) {
  using S = TypeParam;
  const auto p = SampleLnZTable<S>();
  const auto& t = p.table;
  for (std::size_t i = 0; i < t.temperatures.size(); ++i)
    for (std::size_t j = 0; j < t.strain_rates.size(); ++j)
      for (std::size_t k = 0; k < t.strains.size(); ++k) {
        EXPECT_EQ(FlowStress(p, t.strains[k], t.strain_rates[j], t.temperatures[i]),
                  t.stress[(i * t.strain_rates.size() + j) * t.strains.size() + k])
            << i << " " << j << " " << k;
      }
}

// Between the temperature nodes: each node's row at the rate of equal Z (read as the plain table
// reads a row: linear in ln rate), weighted linearly in 1/T.
TEST(TabulatedLnZ, InterpolatesBetweenTemperaturesAtEqualZ) {
  const auto p = SampleLnZTable<double>();
  const double eps = 0.1, rate = 0.3, T = 620.0;
  const double r600 = EqualZRate(p.law, eps, rate, T, 600.0);
  const double r700 = EqualZRate(p.law, eps, rate, T, 700.0);
  ASSERT_GT(r600, 0.1);  // both inside the tabulated rates: no law ratio involved
  ASSERT_LT(r700, 10.0);
  const double at600 = FlowStress(p.table, eps, r600, 600.0);
  const double at700 = FlowStress(p.table, eps, r700, 700.0);
  const double w = (1.0 / 600.0 - 1.0 / T) / (1.0 / 600.0 - 1.0 / 700.0);
  EXPECT_NEAR(FlowStress(p, eps, rate, T) / (at600 + w * (at700 - at600)), 1.0, 1.0e-12);
  // Not the plain table's answer (linear in T at the same rate).
  EXPECT_GT(std::abs(FlowStress(p, eps, rate, T) / FlowStress(p.table, eps, rate, T) - 1.0), 0.02);
}

// Outside the tabulated temperatures only the nearest row is read, at the rate of equal Z: a
// colder billet is a faster one at the coolest node.
TEST(TabulatedLnZ, ExtrapolatesTemperatureAlongConstantZ) {
  const auto p = SampleLnZTable<double>();
  const double eps = 0.3, rate = 0.2, T = 590.0;
  const double r600 = EqualZRate(p.law, eps, rate, T, 600.0);
  ASSERT_LT(r600, 10.0);
  EXPECT_NEAR(FlowStress(p, eps, rate, T) / FlowStress(p.table, eps, r600, 600.0), 1.0, 1.0e-12);
  EXPECT_GT(FlowStress(p, eps, rate, T), FlowStress(p, eps, rate, 600.0));
  const double r700 = EqualZRate(p.law, eps, 2.5 * rate, 720.0, 700.0);
  ASSERT_GT(r700, 0.1);
  EXPECT_NEAR(FlowStress(p, eps, 2.5 * rate, 720.0) / FlowStress(p.table, eps, r700, 700.0), 1.0,
              1.0e-12);
}

// Beyond a row's tabulated rates: the end node's stress times the law's rate dependence,
// continuous at the end rate.
TEST(TabulatedLnZ, BeyondTheRatesFollowsTheLawsRateDependence) {
  const auto p = SampleLnZTable<double>();
  const double eps = 0.3;
  const double end = FlowStress(p, eps, 10.0, 700.0);
  const double ratio = FlowStress(p.law, eps, 100.0, 700.0) / FlowStress(p.law, eps, 10.0, 700.0);
  EXPECT_NEAR(FlowStress(p, eps, 100.0, 700.0) / (end * ratio), 1.0, 1.0e-12);
  EXPECT_NEAR(FlowStress(p, eps, 10.0 * (1.0 + 1.0e-9), 700.0) / end, 1.0, 1.0e-8);
  const double slow = FlowStress(p, eps, 0.1, 600.0);
  const double slow_ratio =
      FlowStress(p.law, eps, 0.001, 600.0) / FlowStress(p.law, eps, 0.1, 600.0);
  EXPECT_NEAR(FlowStress(p, eps, 0.001, 600.0) / (slow * slow_ratio), 1.0, 1.0e-12);
  // Rate 0 is raised to the law's floor, with no rate slope.
  EXPECT_EQ(FlowStress(p, eps, 0.0, 650.0), FlowStress(p, eps, p.law.rate_min, 650.0));
  EXPECT_EQ(FlowStressAndSlopes(p, eps, 0.0, 650.0).d_stress_d_rate, 0.0);
  EXPECT_TRUE(std::isnan(FlowStress(p, std::nan(""), 1.0, 650.0)));
  EXPECT_TRUE(std::isnan(FlowStress(p, 0.2, 1.0, std::nan(""))));
}

// Inside cells, beyond the rates and beyond the temperatures (the shifted rate moves with
// Q(eps), which the strain slope includes).
const std::vector<State> kLnZPoints = {{0.05, 2.0, 650.0}, {0.3, 0.2, 690.0},  {0.45, 7.0, 640.0},
                                       {0.3, 50.0, 660.0}, {0.2, 0.01, 620.0}, {0.3, 0.5, 580.0},
                                       {0.07, 3.0, 730.0}};

TEST(TabulatedLnZ, SlopesMatchCentralDifferences) {
  ExpectSlopesMatchCentralDifferences(SampleLnZTable<double>(), kLnZPoints);
}

// Q(eps) has an effect: a different activation energy moves every state between the
// temperature nodes, and none on them.
TEST(TabulatedLnZ, ActivationEnergyMovesTheStressBetweenTemperatureNodesOnly) {
  const auto base = SampleLnZTable<double>();
  auto changed = base;
  changed.law.activation_energy_J_per_mol[0] *= 1.2;
  EXPECT_GT(
      std::abs(FlowStress(changed, 0.3, 0.5, 650.0) / FlowStress(base, 0.3, 0.5, 650.0) - 1.0),
      1.0e-3);
  EXPECT_EQ(FlowStress(changed, 0.1, 1.0, 700.0), FlowStress(base, 0.1, 1.0, 700.0));
}

TEST(TabulatedLnZ, EvaluationIsAllocationFreeAndDispatchedThroughTheVariant) {
  const FlowLaw<double> law = SampleLnZTable<double>();
  const auto table = SampleLnZTable<float>();
  double sum = 0.0;
  EXPECT_NO_HEAP_ALLOCATION({
    for (const State& s : kLnZPoints) {
      sum += Evaluate(law, s.strain, s.rate, s.temperature);
      sum += EvaluateWithSlopes(law, s.strain, s.rate, s.temperature).d_stress_d_strain;
      sum += static_cast<double>(FlowStress(table, static_cast<float>(s.strain),
                                            static_cast<float>(s.rate),
                                            static_cast<float>(s.temperature)));
    }
  });
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_EQ(Evaluate(law, 0.3, 0.5, 650.0), FlowStress(SampleLnZTable<double>(), 0.3, 0.5, 650.0));
}

// ---------------------------------------------------------------------------------------------
TEST(FlowLaw, EvaluateDispatchesToEachLaw) {
  const State s{0.3, 2.0, 673.15};
  const FlowLaw<double> jc = SeedTable1JohnsonCook<double>();
  const FlowLaw<double> hs = SampleHenselSpittel<double>();
  const FlowLaw<double> zh = SampleZenerHollomon<double>();
  EXPECT_EQ(Evaluate(jc, s.strain, s.rate, s.temperature),
            FlowStress(SeedTable1JohnsonCook<double>(), s.strain, s.rate, s.temperature));
  EXPECT_EQ(Evaluate(hs, s.strain, s.rate, s.temperature),
            FlowStress(SampleHenselSpittel<double>(), s.strain, s.rate, s.temperature));
  EXPECT_EQ(Evaluate(zh, s.strain, s.rate, s.temperature),
            FlowStress(SampleZenerHollomon<double>(), s.strain, s.rate, s.temperature));
  const auto slopes = EvaluateWithSlopes(zh, s.strain, s.rate, s.temperature);
  EXPECT_EQ(slopes.d_stress_d_rate,
            FlowStressAndSlopes(SampleZenerHollomon<double>(), s.strain, s.rate, s.temperature)
                .d_stress_d_rate);
}

// A law at one temperature (the return mapping's Newton iteration; issue 18) gives the bits of
// the law itself, value and slopes, for each of the six laws, in double and float, at states
// inside and beyond the tables (rates 0 to 30 1/s, 550 to 760 K).
template <typename S>
void ExpectAtTemperatureGivesTheBitsOfTheLaw() {
  const FlowLaw<S> laws[] = {SeedTable1JohnsonCook<S>(), SampleHenselSpittel<S>(),
                             SampleZenerHollomon<S>(),   SampleTable<S>(),
                             SampleSellarsTegart<S>(),   SampleLnZTable<S>()};
  for (const FlowLaw<S>& law : laws)
    for (const double T : {550.0, 600.0, 673.15, 700.0, 760.0}) {
      const S temperature = AtRunTime(S(T));
      const FlowLawAtTemperature<S> at = AtTemperature(law, temperature);
      for (const double eps : {0.0, 0.02, 0.3, 1.4})
        for (const double rate : {0.0, 0.05, 2.0, 30.0}) {
          const S e = AtRunTime(S(eps)), r = AtRunTime(S(rate));
          const FlowStressSlopes<S> a = EvaluateWithSlopes(law, e, r, temperature);
          const FlowStressSlopes<S> b = EvaluateWithSlopes(at, e, r);
          EXPECT_EQ(a.stress, b.stress) << law.index() << " T " << T << " eps " << eps;
          EXPECT_EQ(a.d_stress_d_strain, b.d_stress_d_strain) << law.index();
          EXPECT_EQ(a.d_stress_d_rate, b.d_stress_d_rate) << law.index();
        }
    }
}

TEST(FlowLawAtTemperature, GivesTheBitsOfTheLawInDouble) {
  ExpectAtTemperatureGivesTheBitsOfTheLaw<double>();
}

TEST(FlowLawAtTemperature, GivesTheBitsOfTheLawInFloat) {
  ExpectAtTemperatureGivesTheBitsOfTheLaw<float>();
}

// The laws run inside the solver's Step(): evaluating them, with slopes, allocates nothing.
TEST(FlowLaw, EvaluationIsAllocationFree) {
  const FlowLaw<double> laws[] = {SeedTable1JohnsonCook<double>(), SampleHenselSpittel<double>(),
                                  SampleZenerHollomon<double>(), SampleSellarsTegart<double>()};
  double sum = 0.0;
  EXPECT_NO_HEAP_ALLOCATION({
    for (const FlowLaw<double>& law : laws) {
      sum += Evaluate(law, 0.3, 2.0, 673.15);
      sum += EvaluateWithSlopes(law, 0.3, 2.0, 673.15).d_stress_d_strain;
    }
  });
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace forgetwin::solver
