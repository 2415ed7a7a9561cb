#include "solver/scalar/fixed_units.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>

namespace forgetwin::solver::fixed_units {

namespace {

// The Q31.32 range, a little inside so that a value can still be doubled.
constexpr double kLargest = 1.0e9;

// ln(1000): one second in ms, the shift of a rate's logarithm.
const double kLnMsPerS = std::log(kTime);

template <std::size_t N>
std::array<Fixed, N> ToFixedAll(const std::array<double, N>& si, double factor, const char* what) {
  std::array<Fixed, N> out{};
  for (std::size_t k = 0; k < N; ++k)
    out[k] = ToFixed(si[k], factor, what);
  return out;
}

std::vector<Fixed> ToFixedAll(const std::vector<double>& si, double factor, const char* what) {
  std::vector<Fixed> out;
  out.reserve(si.size());
  for (double v : si)
    out.push_back(ToFixed(v, factor, what));
  return out;
}

JohnsonCookParams<Fixed> Convert(const JohnsonCookParams<double>& p) {
  JohnsonCookParams<Fixed> f;
  f.A = ToFixed(p.A, kStress, "flow_law.A_MPa (Johnson-Cook)");
  f.B = ToFixed(p.B, kStress, "flow_law.B_MPa (Johnson-Cook)");
  f.n = ToFixed(p.n, 1, "flow_law.n (Johnson-Cook)");
  f.C = ToFixed(p.C, 1, "flow_law.C (Johnson-Cook)");
  f.reference_rate = ToFixed(p.reference_rate, kRate, "flow_law.reference_rate (Johnson-Cook)");
  f.reference_temperature =
      ToFixed(p.reference_temperature, 1, "flow_law.reference_temperature (Johnson-Cook)");
  f.melt_temperature = ToFixed(p.melt_temperature, 1, "flow_law.melt_temperature (Johnson-Cook)");
  f.m = ToFixed(p.m, 1, "flow_law.m (Johnson-Cook)");
  return f;
}

// sigma = A e^{m1 T} ... rate^{m3} ... rate^{m8 T} with the rate in 1/s; with r_s = 1000 r_ms,
// rate^{m3} = 1000^{m3} r_ms^{m3} and rate^{m8 T} = e^{m8 ln(1000) T} r_ms^{m8 T}: A takes the
// factor 1000^{m3} (and Pa -> MPa), m1 the term m8 ln 1000.
HenselSpittelParams<Fixed> Convert(const HenselSpittelParams<double>& p) {
  HenselSpittelParams<Fixed> f;
  f.A = ToFixed(p.A * std::pow(kTime, p.m3), kStress, "flow_law.A (Hensel-Spittel)");
  f.m1 = ToFixed(p.m1 + p.m8 * kLnMsPerS, 1, "flow_law.m1 (Hensel-Spittel)");
  f.m2 = ToFixed(p.m2, 1, "flow_law.m2 (Hensel-Spittel)");
  f.m3 = ToFixed(p.m3, 1, "flow_law.m3 (Hensel-Spittel)");
  f.m4 = ToFixed(p.m4, 1, "flow_law.m4 (Hensel-Spittel)");
  f.m5 = ToFixed(p.m5, 1, "flow_law.m5 (Hensel-Spittel)");
  f.m7 = ToFixed(p.m7, 1, "flow_law.m7 (Hensel-Spittel)");
  f.m8 = ToFixed(p.m8, 1, "flow_law.m8 (Hensel-Spittel)");
  f.m9 = ToFixed(p.m9, 1, "flow_law.m9 (Hensel-Spittel)");
  f.strain_min = ToFixed(p.strain_min, 1, "flow_law.strain_min (Hensel-Spittel)");
  f.rate_min = ToFixed(p.rate_min, kRate, "flow_law.rate_min (Hensel-Spittel)");
  f.temperature_min_C = ToFixed(p.temperature_min_C, 1, "flow_law.temperature_min_C");
  return f;
}

// alpha [1/Pa] -> [1/MPa]; A [1/s] -> [1/ms]: ln A - ln 1000 (the constant coefficient).
template <typename Params, typename FixedParams>
void ConvertSinhPolynomials(const Params& p, FixedParams& f, const char* law) {
  const std::string name = std::string("flow_law (") + law + ")";
  f.alpha_per_Pa = ToFixedAll(p.alpha_per_Pa, 1 / kStress, (name + ".alpha").c_str());
  f.n = ToFixedAll(p.n, 1, (name + ".n").c_str());
  f.activation_energy_J_per_mol =
      ToFixedAll(p.activation_energy_J_per_mol, 1, (name + ".Q").c_str());
  StrainPolynomial<double> ln_a = p.ln_A;
  ln_a[0] -= kLnMsPerS;
  f.ln_A = ToFixedAll(ln_a, 1, (name + ".ln_A").c_str());
  f.rate_min = ToFixed(p.rate_min, kRate, (name + ".rate_min").c_str());
}

ZenerHollomonParams<Fixed> Convert(const ZenerHollomonParams<double>& p) {
  ZenerHollomonParams<Fixed> f;
  ConvertSinhPolynomials(p, f, "Zener-Hollomon");
  f.polynomial_strain_max = ToFixed(p.polynomial_strain_max, 1, "flow_law.polynomial_strain_max");
  f.onset_strain = ToFixed(p.onset_strain, 1, "flow_law.onset_strain");
  return f;
}

SellarsTegartParams<Fixed> Convert(const SellarsTegartParams<double>& p) {
  SellarsTegartParams<Fixed> f;
  ConvertSinhPolynomials(p, f, "Sellars-Tegart");
  f.strain_min = ToFixed(p.strain_min, 1, "flow_law.strain_min (Sellars-Tegart)");
  f.strain_max = ToFixed(p.strain_max, 1, "flow_law.strain_max (Sellars-Tegart)");
  return f;
}

TabulatedFlowParams<Fixed> Convert(const TabulatedFlowParams<double>& p) {
  TabulatedFlowParams<Fixed> f;
  f.temperatures = ToFixedAll(p.temperatures, 1, "flow_law.temperatures_K (tabulated)");
  f.strain_rates = ToFixedAll(p.strain_rates, kRate, "flow_law.strain_rates (tabulated)");
  f.strains = ToFixedAll(p.strains, 1, "flow_law.strains (tabulated)");
  f.stress = ToFixedAll(p.stress, kStress, "flow_law.stress (tabulated)");
  return f;
}

TabulatedLnZFlowParams<Fixed> Convert(const TabulatedLnZFlowParams<double>& p) {
  return {Convert(p.table), Convert(p.law)};
}

}  // namespace

Fixed ToFixed(double value_si, double factor, const char* what) {
  const double v = value_si * factor;
  if (!(std::abs(v) <= kLargest)) {
    throw std::invalid_argument(std::string(what) + " = " + std::to_string(value_si) + " (SI) is " +
                                std::to_string(v) +
                                " in the fixed-point units (mm, ms, g), outside the range +-" +
                                std::to_string(kLargest) + " of solver.scalar = \"fixed\"");
  }
  return Fixed(v);
}

FlowLaw<Fixed> ToFixedUnits(const FlowLaw<double>& law) {
  return std::visit([](const auto& p) -> FlowLaw<Fixed> { return Convert(p); }, law);
}

Material<Fixed> ToFixedUnits(const Material<double>& m) {
  Material<Fixed> f;
  f.density = ToFixed(m.density, kDensity, "material.density_kg_per_m3");
  f.youngs_modulus = ToFixed(m.youngs_modulus, kStress, "material.youngs_modulus_GPa");
  f.poisson_ratio = ToFixed(m.poisson_ratio, 1, "material.poisson_ratio");
  f.elastic_law = m.elastic_law;
  if (m.flow_law) f.flow_law = ToFixedUnits(*m.flow_law);
  f.taylor_quinney = ToFixed(m.taylor_quinney, 1, "material.taylor_quinney");
  ClearFixedStatus();  // the default E = 70e9 (Pa) saturated before it was overwritten
  return f;
}

SolverConfig<Fixed> ToFixedUnits(const SolverConfig<double>& c) {
  SolverConfig<Fixed> f;
  f.kernel.type = c.kernel.type;
  f.kernel.h_over_dx = ToFixed(c.kernel.h_over_dx, 1, "solver.h_over_dx");
  f.cfl = ToFixed(c.cfl, 1, "solver.cfl");
  f.mass_scaling = ToFixed(c.mass_scaling, 1, "solver mass scaling");
  f.hourglass_coefficient = ToFixed(c.hourglass_coefficient, 1, "solver.hourglass_coefficient");
  f.viscosity_linear = ToFixed(c.viscosity_linear, 1, "solver.viscosity_linear");
  f.viscosity_quadratic = ToFixed(c.viscosity_quadratic, 1, "solver.viscosity_quadratic");
  f.min_jacobian = ToFixed(c.min_jacobian, 1, "solver.min_jacobian");
  f.max_jacobian = ToFixed(c.max_jacobian, 1, "solver.max_jacobian");
  return f;
}

PressConfig<Fixed> ToFixedUnits(const PressConfig<double>& c) {
  const std::string with = " is not supported with solver.scalar = \"fixed\"";
  if (c.thermal.enabled) {
    throw std::invalid_argument("press: heat (the [thermal] table)" + with +
                                " (the conduction solver runs CVODE in double)");
  }
  if (c.integration != Integration::kExplicit) {
    throw std::invalid_argument("press: solver.integration = \"implicit-quasi-static\"" + with);
  }
  if (c.formulation != Formulation::kTotalLagrangian) {
    throw std::invalid_argument("press: solver.formulation = \"updated-lagrangian\"" + with);
  }
  PressConfig<Fixed> f;
  f.billet.model = c.billet.model;
  f.billet.radius = ToFixed(c.billet.radius, kLength, "billet.radius_mm");
  f.billet.height = ToFixed(c.billet.height, kLength, "billet.height_mm");
  f.billet.particles_across_radius = c.billet.particles_across_radius;
  f.billet.hexagonal_spacing =
      ToFixed(c.billet.hexagonal_spacing, kLength, "billet.hexagonal_spacing_mm");
  f.billet.layers = c.billet.layers;
  f.dies.contact = c.dies.contact;
  f.dies.friction_coefficient =
      ToFixed(c.dies.friction_coefficient, 1, "dies.friction_coefficient");
  f.dies.penalty_factor = ToFixed(c.dies.penalty_factor, 1, "dies.penalty_factor");
  f.material = ToFixedUnits(c.material);
  f.formulation = c.formulation;
  f.integration = c.integration;
  f.solver = ToFixedUnits(c.solver);
  f.thermal.enabled = false;
  f.initial_temperature = ToFixed(c.initial_temperature, 1, "billet.initial_temperature_C");
  f.wave_speed_over_ram_speed =
      ToFixed(c.wave_speed_over_ram_speed, 1, "solver.wave_speed_over_ram_speed");
  f.max_ram_speed = ToFixed(c.max_ram_speed, kVelocity, "run.ram_speed_mm_per_s");
  // The defaults of the members not converted (E = 70e9 in Material's) saturated on the way;
  // every one of them has been overwritten above.
  ClearFixedStatus();
  return f;
}

PressOutputs<double> ToSiUnits(const PressOutputs<Fixed>& o) {
  PressOutputs<double> s;
  s.time = ToSi(o.time, kTime);
  s.stroke = ToSi(o.stroke, kLength);
  s.load_top = ToSi(o.load_top, kForce);
  s.load_bottom = ToSi(o.load_bottom, kForce);
  s.kinetic_energy = ToSi(o.kinetic_energy, kEnergy);
  s.internal_energy = ToSi(o.internal_energy, kEnergy);
  s.plastic_work = ToSi(o.plastic_work, kEnergy);
  s.mean_plastic_strain = ToSi(o.mean_plastic_strain, 1);
  s.max_plastic_strain = ToSi(o.max_plastic_strain, 1);
  s.mean_temperature = ToSi(o.mean_temperature, 1);
  s.contact_radius = ToSi(o.contact_radius, kLength);
  s.true_strain = ToSi(o.true_strain, 1);
  s.true_stress = ToSi(o.true_stress, kStress);
  return s;
}

}  // namespace forgetwin::solver::fixed_units
