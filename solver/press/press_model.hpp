// The press model: a billet between two rigid flat dies (issue 5). The bottom die is fixed at
// z = 0; the top die follows the ram-position history the caller supplies step by step (the twin
// feeds measured positions). Contact and friction are solver/contact/die_contact.hpp's:
// symmetry-plane dies (the default) or a penalty against every particle. The load is read from the
// contact forces. The dies are unilateral: when the ram retracts, the top die face lets go of the
// billet (see AdvanceTo).
//
// The billet axis is z (the last coordinate): axisymmetric (r, z), or 3-D (x, y, z).
//
// Two formulations (issue 8), chosen by the solver type: PressModel<S, Dim> runs the
// total-Lagrangian solver (tlsph.hpp), PressModel<S, 3, UlsphSolver<S, 3>> the classical
// updated-Lagrangian one (ulsph.hpp) on the same billet, dies, material and mass scaling. The
// updated-Lagrangian model supports 3-D billets with penalty dies and no heat (the constructor
// rejects the rest, naming the case key).
#pragma once

#include <cstdint>
#include <memory>
#include <type_traits>
#include <vector>

#include "solver/contact/die_contact.hpp"
#include "solver/core/neighbour_metrics.hpp"
#include "solver/explicit/tlsph.hpp"
#include "solver/explicit/ulsph.hpp"
#include "solver/heat/thermal.hpp"
#include "solver/implicit/quasi_static.hpp"

namespace forgetwin::solver {

// kLateral3D: the seed's lateral test (Section 6.2), the cylinder lying on its side (axis along
// y) between the dies, so the die gap is its diameter; needs penalty contact.
enum class BilletModel : std::uint8_t { kAxisymmetric, kFull3D, kQuarter3D, kLateral3D };

template <typename S>
struct BilletConfig {
  BilletModel model = BilletModel::kAxisymmetric;
  S radius = S(12.7e-3);  // R0 [m]
  S height = S(25.4e-3);  // H0 [m]; the cylinder's length for kLateral3D
  // The initial die gap [m]: the height, or the diameter for the lateral test.
  S DieGap() const { return model == BilletModel::kLateral3D ? S(2) * radius : height; }
  int particles_across_radius = 8;  // dx = R0 / n (cubic lattice)
  // The hexagonal-prism lattice (MakeHexagonalCylinder3D; 3-D full or lateral) instead when > 0:
  // in-plane spacing [m] and the number of layers along the axis.
  S hexagonal_spacing = S(0);
  int layers = 0;
};

// Heat in the press (issue 4): conduction in the billet (solver/heat/thermal.hpp) with plastic
// heating, contact conductance to the die faces and convection from the free surface.
template <typename S>
struct PressThermal {
  bool enabled = false;
  ThermalMaterial<S> material;
  ThermalConfig<S> config;               // h_air, T_air and h_die are here
  S top_die_temperature = S(673.15);     // [K]
  S bottom_die_temperature = S(673.15);  // [K]
};

// How the press model advances (issue 12): explicit dynamics with quasi-static mass scaling
// (tlsph.hpp's Step), or implicit quasi-static increments (solver/implicit/quasi_static.hpp:
// static equilibrium per increment of die travel, no inertia, no mass scaling).
enum class Integration : std::uint8_t { kExplicit, kImplicitQuasiStatic };

// The implicit integrator's increment control.
template <typename S>
struct ImplicitOptions {
  QuasiStaticConfig<S> newton;
  // Largest die travel of one increment as a fraction of the initial die gap [-]; an interval
  // longer than that is split. The increment shrinks below it when Newton needs many
  // iterations or the plastic strain jumps, and grows back when it converges fast.
  S max_increment_over_gap = S(0.01);
  S min_increment_over_gap = S(1e-6);  // cut-backs stop here: the increment has failed
  // Increments needing more Newton iterations than this are halved for the next one [-].
  int target_iterations = 20;
  S max_plastic_strain_increment =
      S(0.05);  // growth of the largest plastic strain per increment [-]
  // Die travel past the last increment below which an interval is not solved but extrapolated
  // (PressModel::AdvanceImplicitly), as a fraction of the die gap [-]; 0 solves every interval.
  S solve_travel_over_gap = S(0.005);
};

enum class Formulation : std::uint8_t {
  kTotalLagrangian,    // tlsph.hpp (default)
  kUpdatedLagrangian,  // ulsph.hpp: classical SPH in the current configuration
};

// The updated-Lagrangian solver's own settings (UlsphConfig, ulsph.hpp); the settings the two
// formulations share come from PressConfig::solver (its hourglass control is total-Lagrangian
// only).
template <typename S>
struct UpdatedLagrangianOptions {
  S artificial_stress = S(0);          // GMS epsilon [-], 0 = off
  S neighbour_capacity_factor = S(2);  // [-] >= 1
  S cell_capacity_factor = S(8);       // [-] >= 1
};

template <typename S>
struct PressConfig {
  BilletConfig<S> billet;
  DieConfig<S> dies;
  Material<S> material;
  Formulation formulation = Formulation::kTotalLagrangian;
  Integration integration = Integration::kExplicit;
  ImplicitOptions<S> implicit;  // read with kImplicitQuasiStatic only
  SolverConfig<S> solver;
  UpdatedLagrangianOptions<S> updated_lagrangian;  // read with kUpdatedLagrangian only
  PressThermal<S> thermal;
  S initial_temperature = S(673.15);  // billet [K]
  // Quasi-static mass scaling: the density is scaled so that the dilatational wave speed is this
  // many times the largest ram speed (0 = no scaling). See notes in README.
  S wave_speed_over_ram_speed = S(1000);
  S max_ram_speed = S(2.54e-3);  // [m/s], sizes the mass scaling
};

// Outputs of one step (issue 5): all SI.
template <typename S>
struct PressOutputs {
  S time = S(0);                 // [s]
  S stroke = S(0);               // top-die travel since the start [m]
  S load_top = S(0);             // contact normal force on the top die, compressive positive [N]
  S load_bottom = S(0);          // the same on the bottom die [N]
  S kinetic_energy = S(0);       // [J]
  S internal_energy = S(0);      // stress work [J]
  S plastic_work = S(0);         // [J]
  S mean_plastic_strain = S(0);  // volume-weighted [-]
  S max_plastic_strain = S(0);   // [-]
  S mean_temperature = S(0);     // volume-weighted [K]
  S contact_radius = S(0);       // largest radius in contact with the top die [m]
  S true_strain = S(0);          // ln(H0 / H) [-]
  S true_stress = S(0);          // load / (A0 H0 / H) [Pa], uniform-deformation convention
};

// True for the total-Lagrangian press model. At namespace scope so that the constrained members'
// out-of-line definitions can name it: clang 14 does not find the class's own constant there.
template <typename S, int Dim, typename Solver>
inline constexpr bool kIsTotalLagrangian = std::is_same_v<Solver, TlsphSolver<S, Dim>>;

template <typename S, int Dim, typename Solver = TlsphSolver<S, Dim>>
class PressModel {
 public:
  static constexpr bool kTotalLagrangian = std::is_same_v<Solver, TlsphSolver<S, Dim>>;
  static_assert(kTotalLagrangian || std::is_same_v<Solver, UlsphSolver<S, Dim>>,
                "PressModel runs TlsphSolver or UlsphSolver");
  static constexpr int kDim = Dim;
  static constexpr Formulation kFormulation =
      kTotalLagrangian ? Formulation::kTotalLagrangian : Formulation::kUpdatedLagrangian;

  explicit PressModel(const PressConfig<S>& config);

  const Solver& solver() const { return solver_; }
  Solver& solver() { return solver_; }
  const PressConfig<S>& config() const { return config_; }
  const ReferenceParticles<S, Dim>& particles() const { return particles_; }
  // The explicit time step [s]; with implicit integration the largest increment's time at the
  // largest ram speed.
  S time_step() const { return dt_; }
  // Symmetry multiplier of the model's loads and volumes (4 for a quarter model, else 1).
  S symmetry_factor() const { return symmetry_factor_; }

  // Advances the model to press time t_end [s] with the top die moving linearly from its
  // current stroke to `stroke_end` [m, downwards positive] over the interval. With heat on, the
  // temperatures then advance over the whole interval in one thermal step (operator split), with
  // the plastic heat of the interval as the source. Allocation-free.
  StepReport AdvanceTo(S t_end, S stroke_end);
  // A dwell of `duration` [s]: the mechanics hold (positions, velocities, stresses, plastic
  // state and the die stay as they are; nothing is stepped) while the clock moves on by
  // `duration` and, with heat on, the temperatures advance over it in `heat_steps` equal thermal
  // steps with no plastic heat (CVODE's implicit BDF on any step longer than the explicit
  // limit). So the cost is a few thermal steps whatever the duration; a mechanical advance over
  // the same time would take duration / time_step() steps. With implicit integration the next
  // increment's rates exclude the dwell. Allocation-free.
  StepReport Dwell(S duration, int heat_steps) requires(kIsTotalLagrangian<S, Dim, Solver>);
  // Die temperatures [K] for the contact conductance (the twin feeds measured ones).
  void SetDieTemperatures(S top, S bottom);
  // Implicit integration: the last increment's report and the run's totals (increments,
  // Newton iterations, cut-backs). Empty with explicit integration.
  const IncrementReport& increment_report() const { return increment_report_; }
  struct ImplicitTotals {
    std::int64_t increments = 0, iterations = 0, tangents = 0, residuals = 0, cutbacks = 0;
  };
  const ImplicitTotals& implicit_totals() const { return implicit_totals_; }
  bool is_implicit() const { return implicit_ != nullptr; }
  const QuasiStaticSolver<double, Dim>* implicit_solver() const { return implicit_.get(); }
  QuasiStaticSolver<double, Dim>* implicit_solver() { return implicit_.get(); }
  // The report of the last thermal step (path taken, steps, status); empty without heat.
  const ThermalReport& thermal_report() const { return thermal_report_; }
  bool has_heat() const { return heat_ != nullptr; }
  // Starts the next billet from the reference state at a temperature [K]. Allocation-free.
  void Reset(S billet_temperature);

  PressOutputs<S> Outputs() const;
  // Numerical fracture and clustering (seed 6.2; solver/core/neighbour_metrics.hpp) against the
  // neighbours within the support radius 2h at the start. Allocation-free.
  NeighbourhoodMetrics<S> Neighbourhood() const;
  // Its largest ratio over particles of the current to the initial nearest-neighbour distance
  // [-] (1 for a rigid motion; large where particles part).
  S MaxNearestNeighbourRatio() const { return Neighbourhood().max_nearest_ratio; }

 private:
  void AddContactForces(const State<S, Dim>& state, std::vector<Vec<S, Dim>>& forces);
  // Members that need the total-Lagrangian reference model (symmetry-plane images, heat on the
  // reference configuration): constrained, so the updated-Lagrangian instantiation omits them.
  void AddFrictionOnSymmetryPlanes(
      const State<S, Dim>& state,
      std::vector<Vec<S, Dim>>& forces) requires(kIsTotalLagrangian<S, Dim, Solver>);
  S ReleasedTopPlane(S die) const;
  StepReport AdvanceImplicitly(S t_end, S stroke_end) requires(kIsTotalLagrangian<S, Dim, Solver>);
  // One increment to (t, stroke) with cut-backs: on failure the rest is done in halves.
  StepReport IncrementTo(S t, S stroke);
  void AccumulateHeat(S dt);
  StepReport FinishThermalInterval(S interval, StepReport report);

  static const PressConfig<S>& Validated(const PressConfig<S>& config);
  using SolverSettings = std::conditional_t<kTotalLagrangian, SolverConfig<S>, UlsphConfig<S>>;
  static SolverSettings SolverConfigOf(const PressConfig<S>& config);

  PressConfig<S> config_;
  ReferenceParticles<S, Dim> particles_;
  Solver solver_;
  S dt_ = S(0);
  S step_dt_ = S(0);  // the explicit step being taken [s]
  S symmetry_factor_ = S(1);
  S stroke_ = S(0);
  S die_velocity_ = S(0);  // top die, downwards positive [m/s]
  // The top symmetry plane, the billet's top face [m]: the die face while the die pushes, below
  // it once the die has let go (ReleasedTopPlane).
  S top_plane_ = S(0);
  S release_stiffness_ = S(0);  // [N/m], see ReleasedTopPlane
  S release_damping_ = S(0);    // [1/s], mass-proportional damping once released
  bool released_ = false;       // the top die has let go of the billet
  FlatDies<S, Dim> dies_;
  DieLoads<S> loads_;
  InitialNeighbours neighbours_;  // within 2h at the start, for Neighbourhood()
  // The implicit integrator (double, total-Lagrangian, symmetry-plane dies) and its increment.
  std::unique_ptr<QuasiStaticSolver<double, Dim>> implicit_;
  S increment_ = S(0);  // current die travel per increment [m]
  // The last two solved increments: stroke [m], time [s], die loads [N] (for the extrapolation
  // between increments, see AdvanceImplicitly).
  S solved_stroke_ = S(0), previous_stroke_ = S(0), solved_time_ = S(0);
  S solved_load_top_ = S(0), solved_load_bottom_ = S(0);
  S previous_load_top_ = S(0), previous_load_bottom_ = S(0);
  std::int64_t solved_increments_ = 0;
  S thermal_time_ = S(0);  // [s] the last thermal step's end (implicit)
  IncrementReport increment_report_;
  ImplicitTotals implicit_totals_;
  // Heat: the conduction solver, which particle faces touch which die, and the plastic heat
  // accumulated over the current interval [J/m^3 of reference volume].
  // Heat runs on CVODE (double): with the fixed-point scalar the model is isothermal (the
  // constructor rejects the [thermal] table) and holds no conduction solver.
  static constexpr bool kHeat = !ScalarTraits<S>::kFixedPoint;
  struct NoHeatConduction {};
  std::unique_ptr<std::conditional_t<kHeat, HeatConduction<S, Dim>, NoHeatConduction>> heat_;
  std::vector<std::int8_t> die_face_;  // +1 top die, -1 bottom die, 0 none
  std::vector<S> heat_accumulated_;
  std::vector<S> heat_source_;  // mean source over the interval [W/m^3]
  ThermalReport thermal_report_;
  void SetUpHeat();
  void SetUpHeatOnReferenceModel() requires(kIsTotalLagrangian<S, Dim, Solver> &&
                                            !ScalarTraits<S>::kFixedPoint);
  void StartInHomogeneousFlow();
};

// The reference particles of a billet model (the bottom face on z = 0); with symmetry-plane
// contact the die faces z = 0 and z = H0 are mirror planes.
template <typename S, int Dim>
ReferenceParticles<S, Dim> MakeBillet(const BilletConfig<S>& billet, DieContact contact);

// The updated-Lagrangian press model (3-D only).
template <typename S>
using UlsphPressModel = PressModel<S, 3, UlsphSolver<S, 3>>;

extern template class PressModel<float, 2>;
extern template class PressModel<float, 3>;
extern template class PressModel<double, 2>;
extern template class PressModel<double, 3>;
extern template class PressModel<Fixed, 2>;
extern template class PressModel<Fixed, 3>;
extern template class PressModel<float, 3, UlsphSolver<float, 3>>;
extern template class PressModel<double, 3, UlsphSolver<double, 3>>;

}  // namespace forgetwin::solver
