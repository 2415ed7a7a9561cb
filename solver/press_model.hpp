// The press model: a billet between two rigid flat dies (issue 5). The bottom die is fixed at
// z = 0; the top die follows the ram-position history the caller supplies step by step (the twin
// feeds measured positions). Contact and friction are solver/die_contact.hpp's: symmetry-plane dies
// (the default) or a penalty against every particle. The load is read from the contact forces.
// The dies are unilateral: when the ram retracts, the top die face lets go of the billet (see
// AdvanceTo).
//
// The billet axis is z (the last coordinate): axisymmetric (r, z), or 3-D (x, y, z).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "solver/die_contact.hpp"
#include "solver/thermal.hpp"
#include "solver/tlsph.hpp"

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

// Heat in the press (issue 4): conduction in the billet (solver/thermal.hpp) with plastic
// heating, contact conductance to the die faces and convection from the free surface.
template <typename S>
struct PressThermal {
  bool enabled = false;
  ThermalMaterial<S> material;
  ThermalConfig<S> config;               // h_air, T_air and h_die are here
  S top_die_temperature = S(673.15);     // [K]
  S bottom_die_temperature = S(673.15);  // [K]
};

template <typename S>
struct PressConfig {
  BilletConfig<S> billet;
  DieConfig<S> dies;
  Material<S> material;
  SolverConfig<S> solver;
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

template <typename S, int Dim>
class PressModel {
 public:
  explicit PressModel(const PressConfig<S>& config);

  const TlsphSolver<S, Dim>& solver() const { return solver_; }
  TlsphSolver<S, Dim>& solver() { return solver_; }
  const PressConfig<S>& config() const { return config_; }
  const ReferenceParticles<S, Dim>& particles() const { return particles_; }
  S time_step() const { return dt_; }
  // Symmetry multiplier of the model's loads and volumes (4 for a quarter model, else 1).
  S symmetry_factor() const { return symmetry_factor_; }

  // Advances the model to press time t_end [s] with the top die moving linearly from its
  // current stroke to `stroke_end` [m, downwards positive] over the interval. With heat on, the
  // temperatures then advance over the whole interval in one thermal step (operator split), with
  // the plastic heat of the interval as the source. Allocation-free.
  StepReport AdvanceTo(S t_end, S stroke_end);
  // Die temperatures [K] for the contact conductance (the twin feeds measured ones).
  void SetDieTemperatures(S top, S bottom);
  // The report of the last thermal step (path taken, steps, status); empty without heat.
  const ThermalReport& thermal_report() const { return thermal_report_; }
  bool has_heat() const { return heat_ != nullptr; }
  // Starts the next billet from the reference state at a temperature [K]. Allocation-free.
  void Reset(S billet_temperature);

  PressOutputs<S> Outputs() const;
  // Numerical fracture check (seed 6.2): the largest ratio over particles of the current to the
  // initial nearest-neighbour distance [-] (1 for a rigid motion; large where particles part).
  S MaxNearestNeighbourRatio() const;

 private:
  void AddContactForces(const State<S, Dim>& state, std::vector<Vec<S, Dim>>& forces);
  S ReleasedTopPlane(S die) const;

  PressConfig<S> config_;
  ReferenceParticles<S, Dim> particles_;
  TlsphSolver<S, Dim> solver_;
  S dt_ = S(0);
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
  // Heat: the conduction solver, which particle faces touch which die, and the plastic heat
  // accumulated over the current interval [J/m^3 of reference volume].
  std::unique_ptr<HeatConduction<S, Dim>> heat_;
  std::vector<std::int8_t> die_face_;  // +1 top die, -1 bottom die, 0 none
  std::vector<S> heat_accumulated_;
  std::vector<S> heat_source_;  // mean source over the interval [W/m^3]
  ThermalReport thermal_report_;
  void SetUpHeat();
  void StartInHomogeneousFlow();
};

// The reference particles of a billet model (the bottom face on z = 0); with symmetry-plane
// contact the die faces z = 0 and z = H0 are mirror planes.
template <typename S, int Dim>
ReferenceParticles<S, Dim> MakeBillet(const BilletConfig<S>& billet, DieContact contact);

extern template class PressModel<float, 2>;
extern template class PressModel<float, 3>;
extern template class PressModel<double, 2>;
extern template class PressModel<double, 3>;

}  // namespace forgetwin::solver
