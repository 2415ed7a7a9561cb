// Hot-working flow-stress laws: sigma_y(plastic strain, plastic strain rate, temperature).
//
// Pure functions on plain parameter structs, templated on the scalar type S (float or double
// today; a fixed-point type later). The bodies use no `double`: constants are written as S(...)
// and the transcendental functions are called unqualified after `using std::...`, so that a
// scalar type with its own exp/log/pow found by argument-dependent lookup drops in.
//
// Common interface of every law (units: stress Pa, strain 1, rate 1/s, temperature K):
//   S FlowStress(const Params&, S plastic_strain, S plastic_rate, S temperature_K);
//   FlowStressSlopes<S> FlowStressAndSlopes(const Params&, S plastic_strain, S plastic_rate,
//                                           S temperature_K);
// The slopes are the analytic partial derivatives d(sigma)/d(eps) [Pa] and
// d(sigma)/d(rate) [Pa s] that the Newton return mapping of the plasticity update needs. Where a
// law clamps an argument (a floor or a cap), the slope with respect to that argument is the slope
// of the clamped function, i.e. zero on the clamped side.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <variant>
#include <vector>

#include "solver/core/types.hpp"

namespace forgetwin::solver {

// Flow stress and its partial derivatives at one state.
template <typename S>
struct FlowStressSlopes {
  S stress{};             // Pa, flow stress sigma_y
  S d_stress_d_strain{};  // Pa, d(sigma_y)/d(plastic strain) at fixed rate and temperature
  S d_stress_d_rate{};    // Pa s, d(sigma_y)/d(plastic strain rate) at fixed strain and temperature
};

// Universal gas constant, J/(mol K) (CODATA 2018, exact).
template <typename S>
constexpr S GasConstant() {
  return S(8.314462618);
}

// ---------------------------------------------------------------------------------------------
// Johnson-Cook, the seed's Eq. 31:
//   sigma = (A + B eps^n) (1 + C ln(rate/rate0)) (1 - T*^m),  T* = (T - Tr)/(Tm - Tr).
// Documented clamps: eps <= 0 gives the strain factor A; rate < rate0 floors the rate factor at 1
// (the ln term is clamped at 0, which also covers rate <= 0); T <= Tr gives a thermal factor of 1;
// T >= Tm gives 0 (no strength above the melt temperature).
template <typename S>
struct JohnsonCookParams {
  S A{};                      // Pa, yield stress at the reference rate and temperature
  S B{};                      // Pa, strain-hardening modulus
  S n{1};                     // 1, strain-hardening exponent
  S C{};                      // 1, strain-rate sensitivity
  S reference_rate{1};        // 1/s, rate0 of Eq. 31
  S reference_temperature{};  // K, Tr of Eq. 31 (room temperature in the seed)
  S melt_temperature{1};      // K, Tm of Eq. 31; must exceed reference_temperature
  S m{1};                     // 1, thermal-softening exponent
};

// The seed's Table 1 (an aluminium alloy; not the same temper as the shared 7075 flow curves).
template <typename S>
JohnsonCookParams<S> SeedTable1JohnsonCook() {
  JohnsonCookParams<S> p;
  p.A = S(420.0e6);                     // Pa
  p.B = S(465.0e6);                     // Pa
  p.n = S(0.5088);                      // 1
  p.C = S(0.862);                       // 1
  p.reference_rate = S(0.1);            // 1/s
  p.reference_temperature = S(298.15);  // K (25 C)
  p.melt_temperature = S(914.15);       // K (641 C)
  p.m = S(0.081);                       // 1
  return p;
}

namespace detail {

// Strain factor A + B eps^n of Eq. 31 and its derivative in eps [Pa]. At eps <= 0 the factor is A
// and the slope is the left derivative 0 (for n < 1 the right one is infinite).
template <typename S>
void JohnsonCookStrainFactor(const JohnsonCookParams<S>& p, S eps, S& value, S& slope) {
  using std::pow;
  if (eps <= S(0)) {
    value = p.A;
    slope = S(0);
    return;
  }
  const S eps_n = pow(eps, p.n);
  value = p.A + p.B * eps_n;
  slope = p.B * p.n * eps_n / eps;
}

// Rate factor 1 + C ln(rate/rate0), floored at 1 below rate0; derivative in rate [s].
template <typename S>
void JohnsonCookRateFactor(const JohnsonCookParams<S>& p, S rate, S& value, S& slope) {
  using std::log;
  if (rate <= p.reference_rate) {
    value = S(1);
    slope = S(0);
    return;
  }
  value = S(1) + p.C * log(rate / p.reference_rate);
  slope = p.C / rate;
}

// Thermal factor 1 - T*^m, 1 at or below Tr and 0 at or above Tm. Written as
// -expm1(m log1p(T* - 1)) with T* - 1 = -(Tm - T)/(Tm - Tr): near the melt temperature the plain
// 1 - T*^m cancels catastrophically (in float, 14 K below Tm loses three digits).
template <typename S>
S JohnsonCookThermalFactor(const JohnsonCookParams<S>& p, S temperature) {
  using std::expm1;
  using std::log1p;
  if (temperature <= p.reference_temperature) return S(1);
  if (temperature >= p.melt_temperature) return S(0);
  const S below_melt = (p.melt_temperature - temperature) /
                       (p.melt_temperature - p.reference_temperature);  // 1 - T*
  return -expm1(p.m * log1p(-below_melt));
}

}  // namespace detail

namespace detail {

// Eq. 31 with its thermal factor given (JohnsonCookThermalFactor at the temperature).
template <typename S>
FlowStressSlopes<S> JohnsonCookWithThermalFactor(const JohnsonCookParams<S>& p, S plastic_strain,
                                                 S plastic_rate, S thermal) {
  S strain_factor{}, strain_slope{}, rate_factor{}, rate_slope{};
  JohnsonCookStrainFactor(p, plastic_strain, strain_factor, strain_slope);
  JohnsonCookRateFactor(p, plastic_rate, rate_factor, rate_slope);
  return {strain_factor * rate_factor * thermal, strain_slope * rate_factor * thermal,
          strain_factor * rate_slope * thermal};
}

}  // namespace detail

template <typename S>
FlowStressSlopes<S> FlowStressAndSlopes(const JohnsonCookParams<S>& p, S plastic_strain,
                                        S plastic_rate, S temperature) {
  return detail::JohnsonCookWithThermalFactor(p, plastic_strain, plastic_rate,
                                              detail::JohnsonCookThermalFactor(p, temperature));
}

template <typename S>
S FlowStress(const JohnsonCookParams<S>& p, S plastic_strain, S plastic_rate, S temperature) {
  return FlowStressAndSlopes(p, plastic_strain, plastic_rate, temperature).stress;
}

// ---------------------------------------------------------------------------------------------
// Hensel-Spittel, the 9-parameter form of FORGE and QForm:
//   sigma = A e^{m1 T} eps^{m2} rate^{m3} e^{m4/eps} (1+eps)^{m5 T} e^{m7 eps} rate^{m8 T} T^{m9}
// with T in DEGREES CELSIUS, as the industrial codes define it, so that their published constants
// can be used unchanged. The function itself takes the temperature in kelvin like every law here
// and converts (T_C = T_K - 273.15). Documented floors: eps below strain_min is raised to
// strain_min (eps^m2 and e^{m4/eps} diverge at 0), rate below rate_min to rate_min (ln 0), and
// T_C below temperature_min_C to temperature_min_C (T^m9 needs T_C > 0; the law is a hot-working
// fit and meaningless near 0 C anyway).
template <typename S>
struct HenselSpittelParams {
  S A{};                      // Pa, the law's prefactor
  S m1{};                     // 1/C, exponential temperature sensitivity
  S m2{};                     // 1, strain-hardening exponent
  S m3{};                     // 1, strain-rate sensitivity
  S m4{};                     // 1, coefficient of e^{m4/eps} (initial rise / softening)
  S m5{};                     // 1/C, temperature-dependent strain term (1+eps)^{m5 T}
  S m7{};                     // 1, strain-softening coefficient of e^{m7 eps}
  S m8{};                     // 1/C, temperature-dependent rate sensitivity rate^{m8 T}
  S m9{};                     // 1, power of the temperature T^{m9} (T in C)
  S strain_min{S(1.0e-3)};    // 1, floor on the strain
  S rate_min{S(1.0e-6)};      // 1/s, floor on the strain rate
  S temperature_min_C{S(1)};  // C, floor on the Celsius temperature
};

namespace detail {

// The temperature's terms of the Hensel-Spittel law: the floored Celsius temperature and
// ln(T_C) (with ln A, constant, kept beside them so that an evaluation at a known temperature
// calls no logarithm that does not depend on the strain or the rate).
template <typename S>
struct HenselSpittelTemperature {
  S celsius{};     // C, floored at temperature_min_C
  S ln_celsius{};  // 1, ln(T_C)
  S ln_A{};        // 1, ln(A / Pa)
};

template <typename S>
HenselSpittelTemperature<S> HenselSpittelAt(const HenselSpittelParams<S>& p, S temperature) {
  using std::log;
  const S celsius_raw = temperature - S(273.15);
  const S celsius = celsius_raw < p.temperature_min_C ? p.temperature_min_C : celsius_raw;
  return {celsius, log(celsius), log(p.A)};
}

template <typename S>
FlowStressSlopes<S> HenselSpittelWithTerms(const HenselSpittelParams<S>& p,
                                           const HenselSpittelTemperature<S>& at, S plastic_strain,
                                           S plastic_rate) {
  using std::exp;
  using std::log;
  const bool strain_floored = plastic_strain < p.strain_min;
  const bool rate_floored = plastic_rate < p.rate_min;
  const S eps = strain_floored ? p.strain_min : plastic_strain;
  const S rate = rate_floored ? p.rate_min : plastic_rate;
  const S celsius = at.celsius;
  const S ln_rate = log(rate);
  // ln(sigma) is linear in (ln A, m1, ..., m9): the same sum the calibration fits.
  const S ln_stress = at.ln_A + p.m1 * celsius + p.m2 * log(eps) + p.m3 * ln_rate + p.m4 / eps +
                      p.m5 * celsius * log(S(1) + eps) + p.m7 * eps + p.m8 * celsius * ln_rate +
                      p.m9 * at.ln_celsius;
  const S stress = exp(ln_stress);
  const S dln_deps = p.m2 / eps - p.m4 / (eps * eps) + p.m5 * celsius / (S(1) + eps) + p.m7;
  const S dln_drate = (p.m3 + p.m8 * celsius) / rate;
  return {stress, strain_floored ? S(0) : stress * dln_deps,
          rate_floored ? S(0) : stress * dln_drate};
}

}  // namespace detail

template <typename S>
FlowStressSlopes<S> FlowStressAndSlopes(const HenselSpittelParams<S>& p, S plastic_strain,
                                        S plastic_rate, S temperature) {
  return detail::HenselSpittelWithTerms(p, detail::HenselSpittelAt(p, temperature), plastic_strain,
                                        plastic_rate);
}

template <typename S>
S FlowStress(const HenselSpittelParams<S>& p, S plastic_strain, S plastic_rate, S temperature) {
  return FlowStressAndSlopes(p, plastic_strain, plastic_rate, temperature).stress;
}

// ---------------------------------------------------------------------------------------------
// Zener-Hollomon, strain-compensated Arrhenius hyperbolic-sine law:
//   Z = rate exp(Q/(R T)),   sigma = onset(eps) (1/alpha) asinh((Z/A)^{1/n}),
// where alpha [1/Pa], n [1], Q [J/mol] and ln A [A in 1/s] are each a 5th-order polynomial in the
// strain (the usual strain compensation), c0 + c1 eps + ... + c5 eps^5. The polynomials are
// evaluated at eps clamped to [0, polynomial_strain_max]: beyond the calibrated range a 5th-order
// polynomial runs away, so the constants are frozen there instead.
// onset(eps) = 1 - exp(-eps/onset_strain) lets the curve start from a small stress at eps = 0 (the
// rise to the first plateau); onset_strain = 0, the default, keeps the plain law (onset = 1).
// Rate below rate_min is raised to rate_min (ln 0).
// Precision: fitted 5th-order coefficients are large and alternate in sign (on the committed 7075
// fit, sum |c_k eps^k| is about 300 times Q), so in float the stress carries a rounding error of
// about 2e-4 relative, against 1e-5 for Hensel-Spittel and 3e-7 for Johnson-Cook.
template <typename S>
using StrainPolynomial = std::array<S, 6>;  // c0..c5, value = sum c_k eps^k

template <typename S>
struct ZenerHollomonParams {
  StrainPolynomial<S> alpha_per_Pa{};                 // 1/Pa, stress multiplier alpha(eps)
  StrainPolynomial<S> n{};                            // 1, stress exponent n(eps)
  StrainPolynomial<S> activation_energy_J_per_mol{};  // J/mol, Q(eps)
  StrainPolynomial<S> ln_A{};                         // 1, ln(A / (1/s)), A(eps) in 1/s
  S polynomial_strain_max{S(1)};                      // 1, polynomials frozen beyond this strain
  S onset_strain{};                                   // 1, eps_c of the onset factor; 0 = off
  S rate_min{S(1.0e-6)};                              // 1/s, floor on the strain rate
};

namespace detail {

// Polynomial value and derivative at x (Horner), c0 + c1 x + ... + c5 x^5.
template <typename S>
void PolynomialAndSlope(const StrainPolynomial<S>& c, S x, S& value, S& slope) {
  value = c[5];
  slope = S(0);
  for (std::size_t k = 5; k-- > 0;) {
    slope = slope * x + value;
    value = value * x + c[k];
  }
}

// asinh(e^y) and its derivative d/dy = 1/sqrt(1 + e^{-2y}), without overflowing e^y: for
// y > 20, asinh(e^y) = y + ln 2 + O(e^{-2y}) (below the double rounding at that size).
template <typename S>
void AsinhOfExp(S y, S& value, S& slope) {
  using std::asinh;
  using std::exp;
  using std::log;
  using std::sqrt;
  if (y > S(20)) {
    value = y + log(S(2));
    slope = S(1);
    return;
  }
  value = asinh(exp(y));
  slope = S(1) / sqrt(S(1) + exp(S(-2) * y));
}

// The Arrhenius hyperbolic-sine stress sigma = (1/alpha) asinh((Z/A)^{1/n}), Z = rate e^{Q/(R T)},
// with alpha, n, Q and ln A the strain polynomials of `c` evaluated at `eps_poly`, and its slopes.
// `poly_on` is 1 where the polynomials follow the strain and 0 where they are frozen (the strain
// clamped); `rate` is already floored, `rate_floored` says whether it was.
template <typename S>
struct SinhPolynomials {
  const StrainPolynomial<S>& alpha_per_Pa;
  const StrainPolynomial<S>& n;
  const StrainPolynomial<S>& activation_energy_J_per_mol;
  const StrainPolynomial<S>& ln_A;
};

template <typename S>
FlowStressSlopes<S> SinhLawAndSlopes(const SinhPolynomials<S>& c, S eps_poly, S poly_on, S rate,
                                     bool rate_floored, S temperature) {
  using std::log;
  S alpha{}, dalpha{}, n{}, dn{}, q{}, dq{}, ln_a{}, dln_a{};
  PolynomialAndSlope(c.alpha_per_Pa, eps_poly, alpha, dalpha);
  PolynomialAndSlope(c.n, eps_poly, n, dn);
  PolynomialAndSlope(c.activation_energy_J_per_mol, eps_poly, q, dq);
  PolynomialAndSlope(c.ln_A, eps_poly, ln_a, dln_a);
  const S rt = GasConstant<S>() * temperature;
  const S ln_z_over_a = log(rate) + q / rt - ln_a;  // ln(Z/A)
  const S y = ln_z_over_a / n;                      // ln((Z/A)^{1/n})
  S asinh_value{}, asinh_slope{};
  AsinhOfExp(y, asinh_value, asinh_slope);
  const S base = asinh_value / alpha;  // Pa, the plain Arrhenius stress
  const S dy_deps = poly_on * ((dq / rt - dln_a) / n - ln_z_over_a * dn / (n * n));
  const S dbase_deps = poly_on * (-dalpha / alpha) * base + asinh_slope * dy_deps / alpha;
  const S dbase_drate = rate_floored ? S(0) : asinh_slope / (alpha * n * rate);
  return {base, dbase_deps, dbase_drate};
}

}  // namespace detail

template <typename S>
FlowStressSlopes<S> FlowStressAndSlopes(const ZenerHollomonParams<S>& p, S plastic_strain,
                                        S plastic_rate, S temperature) {
  using std::exp;
  const bool rate_floored = plastic_rate < p.rate_min;
  const S rate = rate_floored ? p.rate_min : plastic_rate;
  const bool below = plastic_strain < S(0);
  const bool above = plastic_strain > p.polynomial_strain_max;
  const S eps_poly = below ? S(0) : (above ? p.polynomial_strain_max : plastic_strain);
  // Frozen polynomials (strain clamped) contribute no strain slope.
  const S poly_on = (below || above) ? S(0) : S(1);
  const FlowStressSlopes<S> base =
      detail::SinhLawAndSlopes<S>({p.alpha_per_Pa, p.n, p.activation_energy_J_per_mol, p.ln_A},
                                  eps_poly, poly_on, rate, rate_floored, temperature);
  S onset = S(1), donset = S(0);
  if (p.onset_strain > S(0)) {
    const S e = exp(-(plastic_strain < S(0) ? S(0) : plastic_strain) / p.onset_strain);
    onset = S(1) - e;
    donset = plastic_strain < S(0) ? S(0) : e / p.onset_strain;
  }
  return {onset * base.stress, donset * base.stress + onset * base.d_stress_d_strain,
          onset * base.d_stress_d_rate};
}

template <typename S>
S FlowStress(const ZenerHollomonParams<S>& p, S plastic_strain, S plastic_rate, S temperature) {
  return FlowStressAndSlopes(p, plastic_strain, plastic_rate, temperature).stress;
}

// ---------------------------------------------------------------------------------------------
// Sellars-Tegart (Garofalo), the standard law of hot working of aluminium alloys: the
// hyperbolic sine in the Zener-Hollomon parameter,
//   Z = rate exp(Q/(R T)) = A [sinh(alpha sigma)]^n,   i.e.  sigma = (1/alpha) asinh((Z/A)^{1/n}),
// strain-compensated: alpha [1/Pa], n [1], Q [J/mol] and ln A [A in 1/s] are polynomials in the
// strain of degree 5 or less (c0 + c1 eps + ... + c5 eps^5; a lower degree has zeros on top).
// The same equation as ZenerHollomonParams without its onset factor; what differs is the range
// of the polynomials: they are evaluated at the strain clamped to [strain_min, strain_max], the
// range they were fitted on, and frozen outside it. Below strain_min the measured curves climb
// the elastic line, which no flow law describes (the solver's elastic predictor covers it), and a
// polynomial evaluated outside its data runs away; so at a plastic strain below strain_min the
// law gives the stress of strain_min, with no strain slope. Rate below rate_min is raised to
// rate_min (ln 0).
template <typename S>
struct SellarsTegartParams {
  StrainPolynomial<S> alpha_per_Pa{};                 // 1/Pa, stress multiplier alpha(eps)
  StrainPolynomial<S> n{};                            // 1, stress exponent n(eps)
  StrainPolynomial<S> activation_energy_J_per_mol{};  // J/mol, Q(eps)
  StrainPolynomial<S> ln_A{};                         // 1, ln(A / (1/s)), A(eps) in 1/s
  S strain_min{};                                     // 1, polynomials frozen below this strain
  S strain_max{S(1)};                                 // 1, and above this one; > strain_min
  S rate_min{S(1.0e-6)};                              // 1/s, floor on the strain rate
};

namespace detail {

// The strain at which a Sellars-Tegart law evaluates its polynomials, and 1 where it follows the
// strain (0 where clamped). NaN passes through (it fails both comparisons).
template <typename S>
S SellarsTegartPolynomialStrain(const SellarsTegartParams<S>& p, S plastic_strain, S& poly_on) {
  const bool below = plastic_strain < p.strain_min;
  const bool above = plastic_strain > p.strain_max;
  poly_on = (below || above) ? S(0) : S(1);
  return below ? p.strain_min : (above ? p.strain_max : plastic_strain);
}

}  // namespace detail

template <typename S>
FlowStressSlopes<S> FlowStressAndSlopes(const SellarsTegartParams<S>& p, S plastic_strain,
                                        S plastic_rate, S temperature) {
  const bool rate_floored = plastic_rate < p.rate_min;
  const S rate = rate_floored ? p.rate_min : plastic_rate;
  S poly_on{};
  const S eps_poly = detail::SellarsTegartPolynomialStrain(p, plastic_strain, poly_on);
  return detail::SinhLawAndSlopes<S>({p.alpha_per_Pa, p.n, p.activation_energy_J_per_mol, p.ln_A},
                                     eps_poly, poly_on, rate, rate_floored, temperature);
}

template <typename S>
S FlowStress(const SellarsTegartParams<S>& p, S plastic_strain, S plastic_rate, S temperature) {
  return FlowStressAndSlopes(p, plastic_strain, plastic_rate, temperature).stress;
}

// The activation energy Q(eps) of a Sellars-Tegart law and its strain slope dQ/d(eps), J/mol:
// what a table interpolated in ln Z (TabulatedLnZFlowParams) shifts its rates by.
template <typename S>
void ActivationEnergyAndSlope(const SellarsTegartParams<S>& p, S plastic_strain, S& q, S& dq) {
  S poly_on{};
  const S eps_poly = detail::SellarsTegartPolynomialStrain(p, plastic_strain, poly_on);
  detail::PolynomialAndSlope(p.activation_energy_J_per_mol, eps_poly, q, dq);
  dq = dq * poly_on;
}

// ---------------------------------------------------------------------------------------------
// Tabulated flow stress, the way DEFORM, FORGE and QForm take measured flow-stress data: a table
// of sigma at the nodes of a rectangular (temperature x strain rate x strain) grid, interpolated
//   - piecewise-linearly in the strain,
//   - linearly in ln(rate) between the tabulated rates (power-law-like rate sensitivity, and the
//     rule by which the shared press logs were made from the flow curves),
//   - linearly in the temperature between the tabulated temperatures,
// i.e. trilinearly in (strain, ln rate, T). Documented clamps: outside the table on any axis the
// value at the nearest end node is held (no extrapolation; a strain beyond the last node keeps
// the last stress, a rate at or below 0 the slowest rate's), and the slope with respect to a
// clamped argument is 0. Inside a cell the slopes are those of the interpolant; exactly on an
// interior node the cell above the node gives them (the strain and the rate only grow in a
// plastic step). NaN in any argument gives a NaN stress.
//
// Axes: each strictly increasing, at least one node each (an axis of one node is constant);
// rates > 0. The grid is complete: every (temperature, rate) pair has a curve (a calibration tool
// fills combinations that were not measured before it writes the table; replay/calibrate).
// The axes are searched by bisection (std::upper_bound): no allocation, about log2(n) compares.
// The vectors are sized once, at set-up; evaluation only reads them.
template <typename S>
struct TabulatedFlowParams {
  std::vector<S> temperatures;  // K, strictly increasing, >= 1 node
  std::vector<S> strain_rates;  // 1/s, > 0, strictly increasing, >= 1 node
  std::vector<S> strains;       // 1, strictly increasing, >= 1 node
  // Pa, >= 0: the flow stress at node (temperature i, rate j, strain k) is
  // stress[(i * strain_rates.size() + j) * strains.size() + k], i.e. one curve of
  // strains.size() values per (temperature, rate), temperature-major.
  std::vector<S> stress;
};

namespace detail {

// Where x falls on a tabulated axis: nodes lo <= hi and the position between them. Clamped below
// the first node or at/above the last one: lo == hi and weight 0. NaN: weight NaN.
template <typename S>
struct AxisBracket {
  std::size_t lo{};  // node at or below x
  std::size_t hi{};  // node above x (== lo when clamped)
  S weight{};        // 1, (x - x_lo)/(x_hi - x_lo) in the interpolation variable
  S per_unit{};      // 1/(x_hi - x_lo) in the interpolation variable [1/unit]; 0 when clamped
};

// Bracket of x on an increasing `axis`, interpolated linearly in x.
template <typename S>
AxisBracket<S> LinearBracket(const std::vector<S>& axis, S x) {
  const std::size_t last = axis.size() - 1;
  if (x >= axis[last]) return {last, last, S(0), S(0)};
  if (x < axis[0]) return {0, 0, S(0), S(0)};
  if (!(x >= axis[0])) return {0, 0, x, S(0)};  // NaN
  const auto hi = static_cast<std::size_t>(std::upper_bound(axis.begin(), axis.end(), x) -
                                           axis.begin());  // axis[hi-1] <= x < axis[hi]
  const S per_unit = S(1) / (axis[hi] - axis[hi - 1]);
  return {hi - 1, hi, (x - axis[hi - 1]) * per_unit, per_unit};
}

// The same, interpolated linearly in ln(x) (x > 0 on the axis); per_unit is 1/ln(x_hi/x_lo).
template <typename S>
AxisBracket<S> LogBracket(const std::vector<S>& axis, S x) {
  using std::log;
  AxisBracket<S> b = LinearBracket(axis, x);
  if (b.hi == b.lo) return b;
  b.per_unit = S(1) / log(axis[b.hi] / axis[b.lo]);
  b.weight = log(x / axis[b.lo]) * b.per_unit;
  return b;
}

}  // namespace detail

template <typename S>
FlowStressSlopes<S> FlowStressAndSlopes(const TabulatedFlowParams<S>& p, S plastic_strain,
                                        S plastic_rate, S temperature) {
  const detail::AxisBracket<S> t = detail::LinearBracket(p.temperatures, temperature);
  const detail::AxisBracket<S> r = detail::LogBracket(p.strain_rates, plastic_rate);
  const detail::AxisBracket<S> e = detail::LinearBracket(p.strains, plastic_strain);
  const std::size_t rates = p.strain_rates.size(), strains = p.strains.size();
  // One tabulated curve (temperature node i, rate node j) at the strain: value and strain slope.
  const auto curve = [&](std::size_t i, std::size_t j, S& value, S& slope) {
    const S* c = p.stress.data() + (i * rates + j) * strains;
    const S rise = c[e.hi] - c[e.lo];
    value = c[e.lo] + e.weight * rise;
    slope = rise * e.per_unit;
  };
  // Linear in temperature between the curves of temperature nodes t.lo and t.hi at rate node j.
  const auto at_rate = [&](std::size_t j, S& value, S& slope) {
    S v_lo{}, s_lo{}, v_hi{}, s_hi{};
    curve(t.lo, j, v_lo, s_lo);
    curve(t.hi, j, v_hi, s_hi);
    value = v_lo + t.weight * (v_hi - v_lo);
    slope = s_lo + t.weight * (s_hi - s_lo);
  };
  S v_slow{}, s_slow{}, v_fast{}, s_fast{};
  at_rate(r.lo, v_slow, s_slow);
  at_rate(r.hi, v_fast, s_fast);
  const S stress = v_slow + r.weight * (v_fast - v_slow);
  const S d_strain = s_slow + r.weight * (s_fast - s_slow);
  // d/d(rate) = d/d(ln rate) / rate; 0 on a clamped rate (where the rate may be 0).
  const S d_rate = r.hi == r.lo ? S(0) : (v_fast - v_slow) * r.per_unit / plastic_rate;
  return {stress, d_strain, d_rate};
}

template <typename S>
S FlowStress(const TabulatedFlowParams<S>& p, S plastic_strain, S plastic_rate, S temperature) {
  return FlowStressAndSlopes(p, plastic_strain, plastic_rate, temperature).stress;
}

// ---------------------------------------------------------------------------------------------
// A table interpolated in ln Z: the measured curves on a (temperature x rate x strain) grid as in
// TabulatedFlowParams, but between and beyond the tabulated temperatures the stress follows the
// Zener-Hollomon parameter Z = rate exp(Q/(R T)) of a fitted Sellars-Tegart law instead of a
// straight line in T at fixed rate. Hot flow stress is, to first order, a function of Z alone, so
// a state between two tabulated temperatures is interpolated between the two curves at the SAME
// Z, not at the same rate:
//   - at each bracketing temperature node T_i the rate of equal Z is
//       r_i = rate exp((Q(eps)/R) (1/T - 1/T_i))
//     (a hotter node needs a faster rate), and the node's row is read at r_i: piecewise-linearly
//     in the strain and linearly in ln(rate) between the tabulated rates, exactly as the plain
//     table reads it;
//   - the two rows are weighted linearly in 1/T (along a line of constant Z, 1/T and ln(rate)
//     change in proportion, so this is also linear in ln rate along it):
//       w = (1/T_lo - 1/T) / (1/T_lo - 1/T_hi);
//   - below the coolest or above the hottest node only that node's row is read, at its r_i: the
//     temperature is extrapolated along constant Z;
//   - a row read at r_i beyond its fastest (or slowest) tabulated rate keeps that node's stress
//     times the law's own rate dependence there: sigma_row(r_end) L(r_i, T_i) / L(r_end, T_i),
//     with L the Sellars-Tegart stress (continuous at r_end, physically based beyond);
//   - strain beyond the table's strains: each row holds its end value, as in the plain table
//     (the shift still follows Q(eps) up to law.strain_max, where the law freezes it);
//     rate below law.rate_min (0 included) is raised to it (ln 0), with slope 0.
// At a tabulated (T_i, r_j) the shift is exactly 0 and w is 0 or 1, so the measured nodes come
// back exactly. `law` is the fit whose Q(eps) the shift uses (and which filled the grid's
// unmeasured (T, rate) combinations when the table was built; replay/calibrate). Evaluation only
// reads the vectors: no allocation.
template <typename S>
struct TabulatedLnZFlowParams {
  TabulatedFlowParams<S> table;  // the grid; see TabulatedFlowParams
  SellarsTegartParams<S> law;    // Q(eps) for the shift and the rate dependence beyond the rates
  // The floor of the caller's rate when above law.rate_min, 1/s (0: law.rate_min alone). The
  // fixed-point conversion raises it (solver/scalar/model_units.cpp): the rows of cooler nodes
  // are read at the rate times e^{shift}, which at law.rate_min rounds to 0 in Q31.32.
  S rate_min{};
};

namespace detail {

// One temperature node's row of a ln-Z table read at rate `r` (> 0) and the strain bracket `e`:
// value [Pa], strain slope at fixed r [Pa] and slope in ln(r) [Pa].
template <typename S>
struct RowReading {
  S value{};
  S d_strain{};
  S d_ln_rate{};
};

template <typename S>
RowReading<S> ReadLnZRow(const TabulatedLnZFlowParams<S>& p, std::size_t i, S r,
                         const AxisBracket<S>& e, S eps) {
  const TabulatedFlowParams<S>& t = p.table;
  const std::size_t rates = t.strain_rates.size(), strains = t.strains.size();
  const auto curve = [&](std::size_t j, S& value, S& slope) {
    const S* c = t.stress.data() + (i * rates + j) * strains;
    const S rise = c[e.hi] - c[e.lo];
    value = c[e.lo] + e.weight * rise;
    slope = rise * e.per_unit;
  };
  const bool faster = r > t.strain_rates[rates - 1];
  const bool slower = r < t.strain_rates[0];
  if (!faster && !slower) {
    const AxisBracket<S> b = LogBracket(t.strain_rates, r);
    S v_lo{}, s_lo{}, v_hi{}, s_hi{};
    curve(b.lo, v_lo, s_lo);
    curve(b.hi, v_hi, s_hi);
    return {v_lo + b.weight * (v_hi - v_lo), s_lo + b.weight * (s_hi - s_lo),
            (v_hi - v_lo) * b.per_unit};
  }
  // Beyond the tabulated rates: the end node's stress times the law's rate dependence.
  const std::size_t end = faster ? rates - 1 : 0;
  S c{}, dc{};
  curve(end, c, dc);
  const S temperature = t.temperatures[i];
  const FlowStressSlopes<S> at_r = FlowStressAndSlopes(p.law, eps, r, temperature);
  const FlowStressSlopes<S> at_end =
      FlowStressAndSlopes(p.law, eps, t.strain_rates[end], temperature);
  const S ratio = at_r.stress / at_end.stress;
  const S d_ratio_d_strain =
      (at_r.d_stress_d_strain - ratio * at_end.d_stress_d_strain) / at_end.stress;
  return {c * ratio, dc * ratio + c * d_ratio_d_strain,
          c * at_r.d_stress_d_rate * r / at_end.stress};
}

}  // namespace detail

template <typename S>
FlowStressSlopes<S> FlowStressAndSlopes(const TabulatedLnZFlowParams<S>& p, S plastic_strain,
                                        S plastic_rate, S temperature) {
  using std::exp;
  const TabulatedFlowParams<S>& t = p.table;
  const S floor = p.rate_min > p.law.rate_min ? p.rate_min : p.law.rate_min;
  const bool rate_floored = plastic_rate < floor;
  const S rate = rate_floored ? floor : plastic_rate;
  const detail::AxisBracket<S> e = detail::LinearBracket(t.strains, plastic_strain);
  const detail::AxisBracket<S> b = detail::LinearBracket(t.temperatures, temperature);
  S q{}, dq{};
  ActivationEnergyAndSlope(p.law, plastic_strain, q, dq);
  const S inverse_t = S(1) / temperature;
  // Row of temperature node i at the rate of equal Z; slopes with respect to the caller's strain
  // and rate (the shifted rate moves with Q(eps)).
  const auto row = [&](std::size_t i) {
    const S distance = inverse_t - S(1) / t.temperatures[i];  // 1/K, 1/T - 1/T_i
    S shift = q * distance / GasConstant<S>();                // 1, ln(r_i / rate)
    if constexpr (ScalarTraits<S>::kFixedPoint) {
      // Far below the table's temperatures (the solver's set-up evaluates the law at 293 K,
      // before the press model sets the billet's temperature) e^shift reaches 1e13: held at
      // e^20 = 5e8 so that the row's rate stays inside the Q31.32 range. No forging
      // temperature comes near: with Q = 150 kJ/mol a shift of 20 from the 7075 table's coolest
      // node (573 K) is 350 K.
      if (shift > S(20)) shift = S(20);
    }
    const detail::RowReading<S> r = detail::ReadLnZRow(p, i, rate * exp(shift), e, plastic_strain);
    return detail::RowReading<S>{
        r.value, r.d_strain + r.d_ln_rate * dq * distance / GasConstant<S>(), r.d_ln_rate};
  };
  const detail::RowReading<S> lo = row(b.lo);
  const detail::RowReading<S> hi = b.hi == b.lo ? lo : row(b.hi);
  const S inverse_lo = S(1) / t.temperatures[b.lo], inverse_hi = S(1) / t.temperatures[b.hi];
  const S w = b.hi == b.lo ? b.weight : (inverse_lo - inverse_t) / (inverse_lo - inverse_hi);
  const S stress = lo.value + w * (hi.value - lo.value);
  const S d_strain = lo.d_strain + w * (hi.d_strain - lo.d_strain);
  const S d_ln_rate = lo.d_ln_rate + w * (hi.d_ln_rate - lo.d_ln_rate);
  return {stress, d_strain, rate_floored ? S(0) : d_ln_rate / rate};
}

template <typename S>
S FlowStress(const TabulatedLnZFlowParams<S>& p, S plastic_strain, S plastic_rate, S temperature) {
  return FlowStressAndSlopes(p, plastic_strain, plastic_rate, temperature).stress;
}

// ---------------------------------------------------------------------------------------------
// One flow law of the six, chosen in the case file; dispatched by std::visit (no virtual call).
// The tabulated laws hold vectors: copying a FlowLaw may allocate (set-up only), evaluating it
// never does.
template <typename S>
using FlowLaw =
    std::variant<JohnsonCookParams<S>, HenselSpittelParams<S>, ZenerHollomonParams<S>,
                 TabulatedFlowParams<S>, SellarsTegartParams<S>, TabulatedLnZFlowParams<S>>;

// ---------------------------------------------------------------------------------------------
// A flow law at one temperature, with the terms that depend on the temperature alone evaluated
// once: the return mapping's Newton iteration evaluates the law several times at one
// temperature (issue 18: the constitutive update). The same expressions in the same order as the
// law's own FlowStressAndSlopes, so the same bits: Johnson-Cook's thermal factor (an expm1 and a
// log1p) and Hensel-Spittel's ln(T_C) and ln A are kept; the other laws keep the temperature.
// Holds a pointer to the law: it lives no longer than the FlowLaw it was made from.
template <typename S>
struct JohnsonCookAtTemperature {
  const JohnsonCookParams<S>* law;
  S thermal;  // 1 - T*^m [-]
};

template <typename S>
struct HenselSpittelAtTemperature {
  const HenselSpittelParams<S>* law;
  detail::HenselSpittelTemperature<S> terms;
};

template <typename Params, typename S>
struct LawAtTemperature {
  const Params* law;
  S temperature;  // K
};

template <typename S>
using FlowLawAtTemperature = std::variant<
    JohnsonCookAtTemperature<S>, HenselSpittelAtTemperature<S>,
    LawAtTemperature<ZenerHollomonParams<S>, S>, LawAtTemperature<TabulatedFlowParams<S>, S>,
    LawAtTemperature<SellarsTegartParams<S>, S>, LawAtTemperature<TabulatedLnZFlowParams<S>, S>>;

namespace detail {

template <typename S>
FlowLawAtTemperature<S> AtTemperature(const JohnsonCookParams<S>& p, S temperature) {
  return JohnsonCookAtTemperature<S>{&p, JohnsonCookThermalFactor(p, temperature)};
}

template <typename S>
FlowLawAtTemperature<S> AtTemperature(const HenselSpittelParams<S>& p, S temperature) {
  return HenselSpittelAtTemperature<S>{&p, HenselSpittelAt(p, temperature)};
}

template <typename Params, typename S>
FlowLawAtTemperature<S> AtTemperature(const Params& p, S temperature) {
  return LawAtTemperature<Params, S>{&p, temperature};
}

template <typename S>
FlowStressSlopes<S> SlopesAt(const JohnsonCookAtTemperature<S>& at, S plastic_strain,
                             S plastic_rate) {
  return JohnsonCookWithThermalFactor(*at.law, plastic_strain, plastic_rate, at.thermal);
}

template <typename S>
FlowStressSlopes<S> SlopesAt(const HenselSpittelAtTemperature<S>& at, S plastic_strain,
                             S plastic_rate) {
  return HenselSpittelWithTerms(*at.law, at.terms, plastic_strain, plastic_rate);
}

template <typename Params, typename S>
FlowStressSlopes<S> SlopesAt(const LawAtTemperature<Params, S>& at, S plastic_strain,
                             S plastic_rate) {
  return FlowStressAndSlopes(*at.law, plastic_strain, plastic_rate, at.temperature);
}

}  // namespace detail

template <typename S>
FlowLawAtTemperature<S> AtTemperature(const FlowLaw<S>& law, S temperature) {
  return std::visit(
      [&](const auto& p) -> FlowLawAtTemperature<S> {
        return detail::AtTemperature(p, temperature);
      },
      law);
}

template <typename S>
FlowStressSlopes<S> EvaluateWithSlopes(const FlowLawAtTemperature<S>& law, S plastic_strain,
                                       S plastic_rate) {
  return std::visit(
      [&](const auto& at) { return detail::SlopesAt(at, plastic_strain, plastic_rate); }, law);
}

template <typename S>
S Evaluate(const FlowLawAtTemperature<S>& law, S plastic_strain, S plastic_rate) {
  return EvaluateWithSlopes(law, plastic_strain, plastic_rate).stress;
}

template <typename S>
S Evaluate(const FlowLaw<S>& law, S plastic_strain, S plastic_rate, S temperature) {
  return std::visit(
      [&](const auto& p) { return FlowStress(p, plastic_strain, plastic_rate, temperature); }, law);
}

template <typename S>
FlowStressSlopes<S> EvaluateWithSlopes(const FlowLaw<S>& law, S plastic_strain, S plastic_rate,
                                       S temperature) {
  return std::visit(
      [&](const auto& p) {
        return FlowStressAndSlopes(p, plastic_strain, plastic_rate, temperature);
      },
      law);
}

}  // namespace forgetwin::solver
