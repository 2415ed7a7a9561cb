#include "solver/scalar/model_units.hpp"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>

namespace forgetwin::solver::model_units {

namespace {

// The Q31.32 range, a little inside so that a value can still be doubled.
constexpr double kLargest = 1.0e9;

const char* ScalarName(const float*) {
  return "float";
}
const char* ScalarName(const Fixed*) {
  return "fixed";
}
template <typename S>
const char* ScalarName() {
  return ScalarName(static_cast<const S*>(nullptr));
}

// One SI value in S's units: `what` names the case key when it does not fit S's range.
template <typename S>
S To(double value_si, double factor, const char* what) {
  if constexpr (std::is_same_v<S, Fixed>) {
    return ToFixed(value_si, factor, what);
  } else {
    const double v = value_si * factor;
    if (std::isfinite(value_si) && !(std::abs(v) <= static_cast<double>(FLT_MAX))) {
      throw std::invalid_argument(std::string(what) + " = " + std::to_string(value_si) +
                                  " is outside the range of solver.scalar = \"float\"");
    }
    return static_cast<S>(v);
  }
}

// ln(1 s in S's time unit): the shift of a rate's logarithm (0 in SI, ln 1000 in ms).
template <typename S>
double LnTimeUnit() {
  return std::log(UnitsOf<S>::kTime);
}

// The floor of the rate a law is evaluated at, in S. Fixed point raises it to 1e-3 1/s (1e-6
// 1/ms, 4300 steps of the Q31.32 resolution): at a floor of 1e-6 1/s Hensel-Spittel's rate
// sensitivity d sigma / d rate = m sigma / rate is 1e10 MPa ms, beyond the range (the return
// mapping's Newton slope divides it by the time step again: the retraction, where the plastic
// rate falls to the floor, overflowed), and the ln-Z table reads its cooler rows at 0. Below
// 1e-3 1/s the billet is elastic in every press case. (Not the Sellars-Tegart fit inside the
// ln-Z table: its floor stays, the table reads it at the shifted rates.)
constexpr double kFixedRateFloor_per_s = 1e-3;

template <typename S>
double RateFloor(double rate_min_per_s) {
  if constexpr (std::is_same_v<S, Fixed>) {
    return std::max(rate_min_per_s, kFixedRateFloor_per_s);
  } else {
    return rate_min_per_s;
  }
}

template <typename S, std::size_t N>
std::array<S, N> ToAll(const std::array<double, N>& si, double factor, const char* what) {
  std::array<S, N> out{};
  for (std::size_t k = 0; k < N; ++k)
    out[k] = To<S>(si[k], factor, what);
  return out;
}

template <typename S>
std::vector<S> ToAll(const std::vector<double>& si, double factor, const char* what) {
  std::vector<S> out;
  out.reserve(si.size());
  for (double v : si)
    out.push_back(To<S>(v, factor, what));
  return out;
}
template <typename S>
JohnsonCookParams<S> Convert(const JohnsonCookParams<double>& p) {
  JohnsonCookParams<S> f;
  f.A = To<S>(p.A, UnitsOf<S>::kStress, "flow_law.A_MPa (Johnson-Cook)");
  f.B = To<S>(p.B, UnitsOf<S>::kStress, "flow_law.B_MPa (Johnson-Cook)");
  f.n = To<S>(p.n, 1, "flow_law.n (Johnson-Cook)");
  f.C = To<S>(p.C, 1, "flow_law.C (Johnson-Cook)");
  f.reference_rate =
      To<S>(p.reference_rate, UnitsOf<S>::kRate, "flow_law.reference_rate (Johnson-Cook)");
  f.reference_temperature =
      To<S>(p.reference_temperature, 1, "flow_law.reference_temperature (Johnson-Cook)");
  f.melt_temperature = To<S>(p.melt_temperature, 1, "flow_law.melt_temperature (Johnson-Cook)");
  f.m = To<S>(p.m, 1, "flow_law.m (Johnson-Cook)");
  return f;
}

// sigma = A e^{m1 T} ... rate^{m3} ... rate^{m8 T} with the rate in 1/s; with r_s = 1000 r_ms,
// rate^{m3} = 1000^{m3} r_ms^{m3} and rate^{m8 T} = e^{m8 ln(1000) T} r_ms^{m8 T}: A takes the
// factor 1000^{m3} (and Pa -> MPa), m1 the term m8 ln 1000.
template <typename S>
HenselSpittelParams<S> Convert(const HenselSpittelParams<double>& p) {
  HenselSpittelParams<S> f;
  f.A = To<S>(p.A * std::pow(UnitsOf<S>::kTime, p.m3), UnitsOf<S>::kStress,
              "flow_law.A (Hensel-Spittel)");
  f.m1 = To<S>(p.m1 + p.m8 * LnTimeUnit<S>(), 1, "flow_law.m1 (Hensel-Spittel)");
  f.m2 = To<S>(p.m2, 1, "flow_law.m2 (Hensel-Spittel)");
  f.m3 = To<S>(p.m3, 1, "flow_law.m3 (Hensel-Spittel)");
  f.m4 = To<S>(p.m4, 1, "flow_law.m4 (Hensel-Spittel)");
  f.m5 = To<S>(p.m5, 1, "flow_law.m5 (Hensel-Spittel)");
  f.m7 = To<S>(p.m7, 1, "flow_law.m7 (Hensel-Spittel)");
  f.m8 = To<S>(p.m8, 1, "flow_law.m8 (Hensel-Spittel)");
  f.m9 = To<S>(p.m9, 1, "flow_law.m9 (Hensel-Spittel)");
  f.strain_min = To<S>(p.strain_min, 1, "flow_law.strain_min (Hensel-Spittel)");
  f.rate_min =
      To<S>(RateFloor<S>(p.rate_min), UnitsOf<S>::kRate, "flow_law.rate_min (Hensel-Spittel)");
  f.temperature_min_C = To<S>(p.temperature_min_C, 1, "flow_law.temperature_min_C");
  return f;
}

// alpha [1/Pa] -> [1/MPa]; A [1/s] -> [1/ms]: ln A - ln 1000 (the constant coefficient).
template <typename S, typename Params, typename ScalarParams>
void ConvertSinhPolynomials(const Params& p, ScalarParams& f, const char* law) {
  const std::string name = std::string("flow_law (") + law + ")";
  f.alpha_per_Pa = ToAll<S>(p.alpha_per_Pa, 1 / UnitsOf<S>::kStress, (name + ".alpha").c_str());
  f.n = ToAll<S>(p.n, 1, (name + ".n").c_str());
  f.activation_energy_J_per_mol = ToAll<S>(p.activation_energy_J_per_mol, 1, (name + ".Q").c_str());
  StrainPolynomial<double> ln_a = p.ln_A;
  ln_a[0] -= LnTimeUnit<S>();
  f.ln_A = ToAll<S>(ln_a, 1, (name + ".ln_A").c_str());
  f.rate_min = To<S>(p.rate_min, UnitsOf<S>::kRate, (name + ".rate_min").c_str());
}

template <typename S>
ZenerHollomonParams<S> Convert(const ZenerHollomonParams<double>& p) {
  ZenerHollomonParams<S> f;
  ConvertSinhPolynomials<S>(p, f, "Zener-Hollomon");
  f.polynomial_strain_max = To<S>(p.polynomial_strain_max, 1, "flow_law.polynomial_strain_max");
  f.onset_strain = To<S>(p.onset_strain, 1, "flow_law.onset_strain");
  return f;
}

template <typename S>
SellarsTegartParams<S> Convert(const SellarsTegartParams<double>& p) {
  SellarsTegartParams<S> f;
  ConvertSinhPolynomials<S>(p, f, "Sellars-Tegart");
  f.strain_min = To<S>(p.strain_min, 1, "flow_law.strain_min (Sellars-Tegart)");
  f.strain_max = To<S>(p.strain_max, 1, "flow_law.strain_max (Sellars-Tegart)");
  return f;
}

template <typename S>
TabulatedFlowParams<S> Convert(const TabulatedFlowParams<double>& p) {
  TabulatedFlowParams<S> f;
  f.temperatures = ToAll<S>(p.temperatures, 1, "flow_law.temperatures_K (tabulated)");
  f.strain_rates = ToAll<S>(p.strain_rates, UnitsOf<S>::kRate, "flow_law.strain_rates (tabulated)");
  f.strains = ToAll<S>(p.strains, 1, "flow_law.strains (tabulated)");
  f.stress = ToAll<S>(p.stress, UnitsOf<S>::kStress, "flow_law.stress (tabulated)");
  return f;
}

template <typename S>
TabulatedLnZFlowParams<S> Convert(const TabulatedLnZFlowParams<double>& p) {
  return {Convert<S>(p.table), Convert<S>(p.law),
          To<S>(std::max(p.rate_min, RateFloor<S>(p.law.rate_min)), UnitsOf<S>::kRate,
                "flow_law.rate_min (tabulated ln Z)")};
}

template <typename S>
ThermalMaterial<S> Convert(const ThermalMaterial<double>& m) {
  ThermalMaterial<S> f;
  f.conductivity = To<S>(m.conductivity, 1, "thermal.conductivity_W_per_m_K");
  f.conductivity_slope = To<S>(m.conductivity_slope, 1, "thermal conductivity slope");
  f.specific_heat = To<S>(m.specific_heat, 1, "thermal.specific_heat_J_per_kg_K");
  f.specific_heat_slope = To<S>(m.specific_heat_slope, 1, "thermal specific heat slope");
  f.density = To<S>(m.density, 1, "material.density_kg_per_m3");
  f.density_slope = To<S>(m.density_slope, 1, "thermal density slope");
  f.reference_temperature = To<S>(m.reference_temperature, 1, "thermal reference temperature");
  f.min_temperature = To<S>(m.min_temperature, 1, "thermal min temperature");
  f.max_temperature = To<S>(m.max_temperature, 1, "thermal max temperature");
  return f;
}

template <typename S>
ThermalConfig<S> Convert(const ThermalConfig<double>& c) {
  ThermalConfig<S> f;
  f.path = c.path;
  f.safety = To<S>(c.safety, 1, "thermal safety");
  f.max_explicit_substeps = c.max_explicit_substeps;
  f.relative_tolerance = To<S>(c.relative_tolerance, 1, "thermal relative tolerance");
  f.absolute_tolerance = To<S>(c.absolute_tolerance, 1, "thermal absolute tolerance");
  f.linear_tolerance = To<S>(c.linear_tolerance, 1, "thermal linear tolerance");
  f.max_cvode_steps = c.max_cvode_steps;
  f.reinit = c.reinit;
  f.convection_coefficient =
      To<S>(c.convection_coefficient, 1, "thermal.air_heat_transfer_W_per_m2_K");
  f.ambient_temperature = To<S>(c.ambient_temperature, 1, "thermal.ambient_temperature_C");
  f.contact_conductance = To<S>(c.contact_conductance, 1, "thermal.die_heat_transfer_W_per_m2_K");
  f.surface_depth_over_dx = To<S>(c.surface_depth_over_dx, 1, "thermal surface depth");
  f.refresh_strain = To<S>(c.refresh_strain, 1, "thermal refresh strain");
  return f;
}

// Heat in S (float only: the fixed-point model is isothermal, ToModelUnits refuses [thermal]).
template <typename S>
PressThermal<S> Convert(const PressThermal<double>& t) {
  PressThermal<S> f;
  f.enabled = t.enabled;
  f.material = Convert<S>(t.material);
  f.config = Convert<S>(t.config);
  f.top_die_temperature = To<S>(t.top_die_temperature, 1, "thermal.top_die_temperature_C");
  f.bottom_die_temperature = To<S>(t.bottom_die_temperature, 1, "thermal.bottom_die_temperature_C");
  return f;
}

template <typename S>
UpdatedLagrangianOptions<S> Convert(const UpdatedLagrangianOptions<double>& o) {
  UpdatedLagrangianOptions<S> f;
  f.artificial_stress = To<S>(o.artificial_stress, 1, "solver.artificial_stress");
  f.neighbour_capacity_factor =
      To<S>(o.neighbour_capacity_factor, 1, "solver.neighbour_capacity_factor");
  f.cell_capacity_factor = To<S>(o.cell_capacity_factor, 1, "solver.cell_capacity_factor");
  return f;
}

// What S's press model does not run, named by its case key.
template <typename S>
void RequireSupported(const PressConfig<double>& c) {
  const std::string with =
      std::string(" is not supported with solver.scalar = \"") + ScalarName<S>() + "\"";
  if (c.integration != Integration::kExplicit) {
    throw std::invalid_argument("press: solver.integration = \"implicit-quasi-static\"" + with +
                                " (the quasi-static solver and its sparse factorisation are "
                                "double); expected integration = \"explicit\"");
  }
  if constexpr (std::is_same_v<S, Fixed>) {
    if (c.thermal.enabled) {
      throw std::invalid_argument("press: heat (the [thermal] table)" + with +
                                  " (the conduction solver runs CVODE in double)");
    }
    if (c.formulation != Formulation::kTotalLagrangian) {
      throw std::invalid_argument("press: solver.formulation = \"updated-lagrangian\"" + with);
    }
  }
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

template <typename S>
FlowLaw<S> ToModelUnits(const FlowLaw<double>& law) {
  return std::visit([](const auto& p) -> FlowLaw<S> { return Convert<S>(p); }, law);
}

template <typename S>
Material<S> ToModelUnits(const Material<double>& m) {
  using U = UnitsOf<S>;
  Material<S> f;
  f.density = To<S>(m.density, U::kDensity, "material.density_kg_per_m3");
  f.youngs_modulus = To<S>(m.youngs_modulus, U::kStress, "material.youngs_modulus_GPa");
  f.poisson_ratio = To<S>(m.poisson_ratio, 1, "material.poisson_ratio");
  f.elastic_law = m.elastic_law;
  if (m.flow_law) f.flow_law = ToModelUnits<S>(*m.flow_law);
  f.taylor_quinney = To<S>(m.taylor_quinney, 1, "material.taylor_quinney");
  ScalarTraits<S>::Clear();  // the default E = 70e9 (Pa) saturated before it was overwritten
  return f;
}

template <typename S>
SolverConfig<S> ToModelUnits(const SolverConfig<double>& c) {
  SolverConfig<S> f;
  f.kernel.type = c.kernel.type;
  f.kernel.h_over_dx = To<S>(c.kernel.h_over_dx, 1, "solver.h_over_dx");
  f.cfl = To<S>(c.cfl, 1, "solver.cfl");
  f.mass_scaling = To<S>(c.mass_scaling, 1, "solver mass scaling");
  f.hourglass_coefficient = To<S>(c.hourglass_coefficient, 1, "solver.hourglass_coefficient");
  f.viscosity_linear = To<S>(c.viscosity_linear, 1, "solver.viscosity_linear");
  f.viscosity_quadratic = To<S>(c.viscosity_quadratic, 1, "solver.viscosity_quadratic");
  f.min_jacobian = To<S>(c.min_jacobian, 1, "solver.min_jacobian");
  f.max_jacobian = To<S>(c.max_jacobian, 1, "solver.max_jacobian");
  f.threads = c.threads;
  return f;
}

template <typename S>
PressConfig<S> ToModelUnits(const PressConfig<double>& c) {
  using U = UnitsOf<S>;
  RequireSupported<S>(c);
  PressConfig<S> f;
  f.billet.model = c.billet.model;
  f.billet.radius = To<S>(c.billet.radius, U::kLength, "billet.radius_mm");
  f.billet.height = To<S>(c.billet.height, U::kLength, "billet.height_mm");
  f.billet.particles_across_radius = c.billet.particles_across_radius;
  f.billet.hexagonal_spacing =
      To<S>(c.billet.hexagonal_spacing, U::kLength, "billet.hexagonal_spacing_mm");
  f.billet.layers = c.billet.layers;
  f.dies.contact = c.dies.contact;
  f.dies.friction_coefficient = To<S>(c.dies.friction_coefficient, 1, "dies.friction_coefficient");
  f.dies.penalty_factor = To<S>(c.dies.penalty_factor, 1, "dies.penalty_factor");
  f.material = ToModelUnits<S>(c.material);
  f.formulation = c.formulation;
  f.integration = c.integration;
  f.solver = ToModelUnits<S>(c.solver);
  if constexpr (!std::is_same_v<S, Fixed>) {
    f.updated_lagrangian = Convert<S>(c.updated_lagrangian);
    f.thermal = Convert<S>(c.thermal);
  }
  f.initial_temperature = To<S>(c.initial_temperature, 1, "billet.initial_temperature_C");
  f.wave_speed_over_ram_speed =
      To<S>(c.wave_speed_over_ram_speed, 1, "solver.wave_speed_over_ram_speed");
  f.max_ram_speed = To<S>(c.max_ram_speed, U::kVelocity, "run.ram_speed_mm_per_s");
  // The defaults of the members not converted (E = 70e9 in Material's) saturated on the way;
  // every one of them has been overwritten above.
  ScalarTraits<S>::Clear();
  return f;
}

template <typename S>
PressOutputs<double> ToSiUnits(const PressOutputs<S>& o) {
  using U = UnitsOf<S>;
  const auto si = [](S value, double factor) { return static_cast<double>(value) / factor; };
  PressOutputs<double> s;
  s.time = si(o.time, U::kTime);
  s.stroke = si(o.stroke, U::kLength);
  s.load_top = si(o.load_top, U::kForce);
  s.load_bottom = si(o.load_bottom, U::kForce);
  s.kinetic_energy = si(o.kinetic_energy, U::kEnergy);
  s.internal_energy = si(o.internal_energy, U::kEnergy);
  s.plastic_work = si(o.plastic_work, U::kEnergy);
  s.mean_plastic_strain = si(o.mean_plastic_strain, 1);
  s.max_plastic_strain = si(o.max_plastic_strain, 1);
  s.mean_temperature = si(o.mean_temperature, 1);
  s.contact_radius = si(o.contact_radius, U::kLength);
  s.true_strain = si(o.true_strain, 1);
  s.true_stress = si(o.true_stress, U::kStress);
  return s;
}

template FlowLaw<float> ToModelUnits<float>(const FlowLaw<double>&);
template FlowLaw<Fixed> ToModelUnits<Fixed>(const FlowLaw<double>&);
template Material<float> ToModelUnits<float>(const Material<double>&);
template Material<Fixed> ToModelUnits<Fixed>(const Material<double>&);
template SolverConfig<float> ToModelUnits<float>(const SolverConfig<double>&);
template SolverConfig<Fixed> ToModelUnits<Fixed>(const SolverConfig<double>&);
template PressConfig<float> ToModelUnits<float>(const PressConfig<double>&);
template PressConfig<Fixed> ToModelUnits<Fixed>(const PressConfig<double>&);
template PressOutputs<double> ToSiUnits<float>(const PressOutputs<float>&);
template PressOutputs<double> ToSiUnits<Fixed>(const PressOutputs<Fixed>&);

}  // namespace forgetwin::solver::model_units
