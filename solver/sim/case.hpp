// Case files (issue 5): one TOML file describes one press run, the billet, dies, material, solver
// settings and the ram drive. Every key has its unit in its name or in its comment below; the
// Case struct holds SI values. Keys and what they mean (all tables required unless "optional"):
//
//   [billet]
//   model = "axisymmetric" | "full-3d" | "quarter-3d" | "lateral-3d"
//   radius_mm = 12.7                 # R0 > 0 [mm]
//   height_mm = 25.4                 # H0 > 0 [mm], a whole number of spacings R0 / n
//   particles_across_radius = 8      # n, integer in [2, 200] (cubic lattice)
//   lattice = "cubic"                # optional; or "hexagonal" (full-3d and lateral-3d), then
//   hexagonal_spacing_mm = 1.49      #   instead of n: in-plane spacing (0, R0) [mm]
//   layers = 21                      #   and layers along the axis, integer in [2, 400]
//   initial_temperature_C = 400.0    # uniform billet temperature [C]
//
//   [dies]                           # optional
//   contact = "symmetry-plane"       # or "penalty" (solver/press/press_model.hpp, DieContact)
//   friction_coefficient = 0.0       # Coulomb mu in [0, 2] [-]
//   penalty_factor = 0.5             # contact = "penalty" only: kappa of kappa E A_c / dx > 0
//
//   [material]
//   density_kg_per_m3 = 2810.0
//   youngs_modulus_GPa = 70.0
//   poisson_ratio = 0.33             # in (-1, 0.5) [-]
//   material_file = "materials/x.toml"  # the [material.flow_law] of another file, relative to
//                                       # this one; or an inline [material.flow_law] table
//                                       # (solver/sim/material_toml.hpp); or neither for an
//                                       # elastic billet, then optionally
//   elastic_law = "neo-hookean" | "st-venant-kirchhoff"
//   [material.flow_stress_band]      # optional, with a flow law: its 1-sigma band, inline or in
//                                    # the material file (solver/sim/material_toml.hpp)
//
//   [solver]                         # optional; defaults of solver/explicit/tlsph.hpp
//   formulation = "total-lagrangian" # or "updated-lagrangian": classical SPH
//   (solver/explicit/ulsph.hpp),
//                                    #   3-D billets (not quarter-3d), contact = "penalty" and no
//                                    #   [thermal] table only
//   scalar = "double"                # or "float" (single precision, SI) or "fixed" (Q31.32 in
//                                    #   mm-ms-g, solver/scalar/fixed_point.hpp: the same bits
//                                    #   on every compiler and CPU; explicit, total-Lagrangian,
//                                    #   no [thermal] table); "float": explicit only
//   integration = "explicit"        # or "implicit-quasi-static" (solver/implicit/): static
//                                    #   equilibrium per increment of die travel, no mass
//                                    #   scaling; total-lagrangian, symmetry-plane dies only
//   max_increment_percent = 1.0      # implicit only: largest die travel of one increment, % of
//                                    #   the die gap, in (0.001, 10] [%]
//   extrapolate_below_percent = 0.5  # implicit only: a die travel past the last increment below
//                                    #   which the loads are extrapolated, not solved (a twin fed
//                                    #   every 10 ms then solves every few samples); 0 solves
//                                    #   every interval, in [0, 5] [%]
//   kernel = "wendland-c2" | "cubic-b-spline"
//   h_over_dx = 1.2                  # smoothing length over lattice spacing [-]
//   cfl = 0.3                        # dt = cfl h / c [-]
//   hourglass_coefficient = 0.1      # [-], total-lagrangian only
//   viscosity_linear = 0.0           # Monaghan alpha [-]
//   viscosity_quadratic = 0.0        # Monaghan beta [-]
//   min_jacobian = 0.05              # det F below this stops the run [-]
//   max_jacobian = 20.0              # det F above this stops the run [-]
//   wave_speed_over_ram_speed = 200  # quasi-static mass scaling target, 0 = none [-]
//   threads = 1                      # threads of the explicit total-Lagrangian step, in
//                                    #   [1, 16]; the same bits for any count (issue 18)
//   artificial_stress = 0.0          # updated-lagrangian only: Monaghan's epsilon in [0, 1] [-]
//   neighbour_capacity_factor = 2.0  # updated-lagrangian only: neighbours per particle, times
//                                    #   the largest initial count, in [1, 100] [-]
//   cell_capacity_factor = 8.0       # updated-lagrangian only: cells, times the initial
//                                    #   bounding box's, in [1, 1e4] [-]
//
//   [run]
//   ram_speed_mm_per_s = 2.54        # constant top-die speed [mm/s]
//   end_reduction_percent = 50.0     # stop at this height reduction [%], or instead:
//   end_stroke_mm = 12.7             # stop at this top-die travel [mm]
//   output_interval_s = 0.05         # a history.csv row every this much press time [s]
//   snapshot_interval_s = 0.5        # optional, a .vtu snapshot every this much [s];
//                                    # default 10 output intervals
//
// An unknown key, a wrong type or a value out of range is a CaseError naming the file, the line
// and column, the dotted key, the value and what was expected.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "solver/press/press_model.hpp"
#include "solver/sim/material_toml.hpp"

namespace forgetwin::sim {

class CaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The ram drive and the outputs of a run; SI.
struct RunSettings {
  double ram_speed = 0;          // top-die speed, downwards positive [m/s]
  double end_stroke = 0;         // top-die travel at which the run stops [m]
  double output_interval = 0;    // press time between history rows [s]
  double snapshot_interval = 0;  // press time between particle snapshots [s]

  double end_time() const { return end_stroke / ram_speed; }  // [s]
};

struct Case {
  std::string name;                       // the file's stem: names the default output folder
  std::filesystem::path source;           // the case file
  std::filesystem::path material_source;  // the file that gave the flow law (empty if elastic)
  solver::PressConfig<double> press;      // max_ram_speed is set to run.ram_speed
  // The scalar the press model computes in ([solver] scalar); `press` stays in SI doubles, the
  // model converts it (solver/scalar/model_units.hpp).
  solver::ScalarType scalar = solver::ScalarType::kDouble;
  RunSettings run;
  // The flow law's 1-sigma band, when its material block has one (the replay report draws it;
  // the solver does not use it).
  std::optional<FlowStressBand> flow_stress_band;
};

// Reads a case file. Throws CaseError (bad content) or sim::MaterialTomlError (bad flow-law
// block), both std::runtime_error, naming the file, line:column, key, value and expectation.
Case ReadCase(const std::filesystem::path& path);

// The same on TOML text; `source_name` names the file in errors and `base_dir` resolves a
// relative material_file.
Case ParseCase(std::string_view text, const std::string& source_name,
               const std::filesystem::path& base_dir);

// Name of a billet model as written in a case file.
std::string_view BilletModelName(solver::BilletModel model);

// Name of a formulation as written in a case file.
std::string_view FormulationName(solver::Formulation formulation);

}  // namespace forgetwin::sim
