// The boundary of the fixed-point solver (issue 13): SI doubles in, the mm-ms-g system of
// solver/scalar/fixed_point.hpp inside, SI doubles out. The solver templates are unit-agnostic
// (every formula holds in any coherent system), so PressModel<Fixed, Dim> runs the same code as
// PressModel<double, Dim>, on a configuration converted here and with times [ms] and strokes
// [mm] given to AdvanceTo; its outputs come back to SI with ToSiUnits.
//
// Units inside (coherent: N = g mm / ms^2, so force stays the newton):
//   length mm, time ms, mass g, velocity mm/ms = m/s, strain rate 1/ms, force N, stress MPa,
//   energy mJ, energy density MPa = mJ/mm^3, density g/mm^3, temperature K, and molar energies
//   stay J/mol (the flow laws only use Q / (R T), R in J/(mol K)).
// A flow law whose form fixes the unit of the rate (Hensel-Spittel's rate^m3 and rate^(m8 T),
// Zener-Hollomon's and Sellars-Tegart's A in 1/s) has its constants rewritten so that it gives
// the same stress for the rate in 1/ms; the stress-valued constants are rescaled to MPa.
#pragma once

#include "solver/press/press_model.hpp"
#include "solver/scalar/fixed_point.hpp"

namespace forgetwin::solver::fixed_units {

// value in the fixed-point units = value in SI * factor.
inline constexpr double kLength = 1e3;                                     // m -> mm
inline constexpr double kTime = 1e3;                                       // s -> ms
inline constexpr double kMass = 1e3;                                       // kg -> g
inline constexpr double kVelocity = kLength / kTime;                       // m/s -> mm/ms (1)
inline constexpr double kRate = 1 / kTime;                                 // 1/s -> 1/ms
inline constexpr double kForce = kMass * kLength / (kTime * kTime);        // N -> N (1)
inline constexpr double kStress = kForce / (kLength * kLength);            // Pa -> MPa
inline constexpr double kEnergy = kForce * kLength;                        // J -> mJ
inline constexpr double kDensity = kMass / (kLength * kLength * kLength);  // kg/m^3 -> g/mm^3

// One SI value to the fixed-point units. Throws std::invalid_argument naming `what` (the case
// key or field) when it does not fit the Q31.32 range.
Fixed ToFixed(double value_si, double factor, const char* what);
// Back to SI.
inline double ToSi(Fixed value, double factor) {
  return static_cast<double>(value) / factor;
}

FlowLaw<Fixed> ToFixedUnits(const FlowLaw<double>& law);
Material<Fixed> ToFixedUnits(const Material<double>& material);
SolverConfig<Fixed> ToFixedUnits(const SolverConfig<double>& config);
// The whole press configuration. Throws std::invalid_argument for what the fixed-point model
// does not run (heat, implicit integration, the updated-Lagrangian formulation), naming the
// case key, and for a value out of range.
PressConfig<Fixed> ToFixedUnits(const PressConfig<double>& config);

PressOutputs<double> ToSiUnits(const PressOutputs<Fixed>& outputs);

}  // namespace forgetwin::solver::fixed_units
