// The boundary of a press model in another scalar than double (issue 13): SI doubles in, the
// scalar's own units inside, SI doubles out. The solver templates are unit-agnostic (every
// formula holds in any coherent system), so PressModel<Fixed, Dim> and PressModel<float, Dim>
// run the same code as PressModel<double, Dim>, on a configuration converted here
// (ToModelUnits<S>), with times and strokes given to AdvanceTo in UnitsOf<S>, and their outputs
// come back to SI with ToSiUnits.
//
// float runs in SI (single precision has the range). Fixed runs in mm-ms-g (coherent:
// N = g mm / ms^2, so force stays the newton), which keeps the press's quantities inside the
// Q31.32 range with resolution (the table in solver/scalar/fixed_point.hpp):
//   length mm, time ms, mass g, velocity mm/ms = m/s, strain rate 1/ms, force N, stress MPa,
//   energy mJ, energy density MPa = mJ/mm^3, density g/mm^3, temperature K, and molar energies
//   stay J/mol (the flow laws only use Q / (R T), R in J/(mol K)).
// A flow law whose form fixes the unit of the rate (Hensel-Spittel's rate^m3 and rate^(m8 T),
// Zener-Hollomon's and Sellars-Tegart's A in 1/s) has its constants rewritten so that it gives
// the same stress for the rate in 1/ms; the stress-valued constants are rescaled to MPa.
#pragma once

#include "solver/press/press_model.hpp"
#include "solver/scalar/fixed_point.hpp"

namespace forgetwin::solver::model_units {

// value in the scalar's units = value in SI * factor: SI for float and double.
template <typename S>
struct UnitsOf {
  static constexpr double kLength = 1, kTime = 1, kMass = 1;
  static constexpr double kVelocity = 1, kRate = 1, kForce = 1, kStress = 1, kEnergy = 1;
  static constexpr double kDensity = 1;
};

// mm-ms-g for the fixed-point scalar.
template <>
struct UnitsOf<Fixed> {
  static constexpr double kLength = 1e3;                                     // m -> mm
  static constexpr double kTime = 1e3;                                       // s -> ms
  static constexpr double kMass = 1e3;                                       // kg -> g
  static constexpr double kVelocity = kLength / kTime;                       // m/s -> mm/ms (1)
  static constexpr double kRate = 1 / kTime;                                 // 1/s -> 1/ms
  static constexpr double kForce = kMass * kLength / (kTime * kTime);        // N -> N (1)
  static constexpr double kStress = kForce / (kLength * kLength);            // Pa -> MPa
  static constexpr double kEnergy = kForce * kLength;                        // J -> mJ
  static constexpr double kDensity = kMass / (kLength * kLength * kLength);  // kg/m^3 -> g/mm^3
};

// One SI value to the fixed-point units. Throws std::invalid_argument naming `what` (the case
// key or field) when it does not fit the Q31.32 range.
Fixed ToFixed(double value_si, double factor, const char* what);
// Back to SI.
inline double ToSi(Fixed value, double factor) {
  return static_cast<double>(value) / factor;
}

// S = float or Fixed. Each throws std::invalid_argument naming the case key for a value out of
// S's range.
template <typename S>
FlowLaw<S> ToModelUnits(const FlowLaw<double>& law);
template <typename S>
Material<S> ToModelUnits(const Material<double>& material);
template <typename S>
SolverConfig<S> ToModelUnits(const SolverConfig<double>& config);
// The whole press configuration. Also throws for what S's model does not run, naming the case
// key: implicit integration (float and Fixed: the quasi-static solver is double), heat and the
// updated-Lagrangian formulation (Fixed: CVODE is double; the fixed-point build instantiates the
// total-Lagrangian solver only).
template <typename S>
PressConfig<S> ToModelUnits(const PressConfig<double>& config);

template <typename S>
PressOutputs<double> ToSiUnits(const PressOutputs<S>& outputs);

}  // namespace forgetwin::solver::model_units
