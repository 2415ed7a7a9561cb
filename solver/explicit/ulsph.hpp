// Classical updated-Lagrangian SPH for solids (the seed's "Eulerian" SPH, Section 6.2 and
// Table 2), beside the total-Lagrangian solver (tlsph.hpp) so that the seed's two claims for its
// formulation, speed and no tensile instability, are measured here (issue 8).
//
// Everything lives in the CURRENT configuration, as in Libersky et al. (1993) and Gray, Monaghan
// & Swift (2001, CMAME 190, "GMS" below):
//  - kernel W and gradient grad_i W_ij = W'(r) x_ij / r at the current positions, the same kernels
//    and h = h_over_dx dx as the total-Lagrangian solver (kernel.hpp), h constant;
//  - neighbours found every step by a cell list (cell_list.hpp; cells of half the support radius,
//    two cells searched on each side), in arrays sized at construction:
//    at most neighbour_capacity_factor x the largest initial neighbour count per particle, at most
//    cell_capacity_factor x the initial number of cells; Step() returns
//    kNeighbourCapacityExceeded or kCellCapacityExceeded instead of growing them;
//  - velocity gradient L_i = sum_j V_j (v_j - v_i) (x) grad_i W_ij, with the Randles-Libersky
//    (1996) correction L_i <- L_i M_i^-1, M_i = sum_j V_j (x_j - x_i) (x) grad_i W_ij, by default
//    (exact for a linear velocity field at every particle, free surfaces included);
//  - density by continuity, d rho / dt = -rho tr L, integrated as rho = rho0 / J with J = det F and
//    F advanced by the midpoint rule of dF/dt = L F, F <- (I - dt L / 2)^-1 (I + dt L / 2) F;
//  - hypoelastic stress with the Jaumann rate, s' = 2 mu dev D + W s - s W, integrated
//    objectively by the Hughes-Winget rotation Q = (I - dt W / 2)^-1 (I + dt W / 2):
//    s_trial = Q s Q^T + 2 mu dt dev D; the pressure is the volumetric law of the
//    total-Lagrangian J2 model, sigma_m = K/2 (J - 1/J) (its Kirchhoff K/2 (J^2 - 1) over J);
//  - J2 plasticity: radial return of s_trial on the SAME flow laws (J2RadialReturn in
//    plasticity.hpp, the same safeguarded Newton as the finite-strain return);
//  - momentum in the symmetric pair form (GMS Eq. 2.5),
//      dv_i/dt = sum_j m_j (sigma_i / rho_i^2 + sigma_j / rho_j^2 - Pi_ij I
//                           + (R_i + R_j) f_ij^n) grad_i W_ij,
//    whose pair forces are equal and opposite (linear momentum conserved to round-off), with
//    Monaghan's artificial viscosity Pi_ij (the config's viscosity_linear / _quadratic, as in the
//    total-Lagrangian solver) and, as an option off by default, Monaghan's (2000) artificial
//    stress in the form of GMS: R_i = -eps sum_a max(sigma'_a, 0) / rho_i^2 e_a (x) e_a over the
//    principal stresses sigma'_a, f_ij = W(r_ij) / W(dx), n = 4, eps = 0.3 typically.
// The time integration, constraints, external-force functor and State are those of the
// total-Lagrangian solver: Step(dt, external) kicks, drifts, searches, updates the stress, computes
// forces, calls external(state, forces) and kicks, and a functor written for TlsphSolver works
// unchanged. State::F is the incrementally updated deformation gradient and State::P = J sigma
// F^-T, so outputs read alike; State::plastic holds the plastic strain and rate (be_bar unused).
//
// Not supported (the constructor throws): the axisymmetric geometry, symmetry planes (mirror
// flags, top_mirror) and the St Venant-Kirchhoff elastic law. An elastic material (no flow law)
// is the hypoelastic law above with E and nu, which is the small-strain response of the default
// Neo-Hookean law of the total-Lagrangian solver.
//
// Determinism: every sum runs in a fixed order (particles by index; neighbours by cell, cells
// lexicographically, then by index), no threads, no unordered containers. Step() allocates
// nothing.
#pragma once

#include <cstdint>
#include <vector>

#include "solver/core/cell_list.hpp"
#include "solver/explicit/tlsph.hpp"

namespace forgetwin::solver {

template <typename S>
struct UlsphConfig {
  KernelConfig<S> kernel;        // the same kernels and h / dx as the total-Lagrangian solver
  S cfl = S(0.3);                // dt = cfl * h / c [-]
  S mass_scaling = S(1);         // density multiplier s >= 1 [-]
  S viscosity_linear = S(0);     // Monaghan alpha [-]; 0 = off
  S viscosity_quadratic = S(0);  // Monaghan beta [-]
  S min_jacobian = S(0.05);      // J = rho0 / rho below this is kJacobianOutOfRange [-]
  S max_jacobian = S(20);        // and above this [-]
  // Randles-Libersky correction of the velocity gradient (off: the plain SPH gradient, exact for
  // a linear field only in the interior of a regular lattice).
  bool corrected_gradient = true;
  S artificial_stress = S(0);          // GMS epsilon [-]; 0 = off (default), 0.3 typical
  int artificial_stress_exponent = 4;  // n of f_ij^n [-]
  // Capacities fixed at construction: neighbours per particle = ceil(factor x the largest
  // initial count), cells = ceil(factor x the cells of the initial bounding box).
  S neighbour_capacity_factor = S(2);  // [-] >= 1
  S cell_capacity_factor = S(8);       // [-] >= 1
};

// The settings the two formulations share, taken from a total-Lagrangian configuration. Its
// hourglass control has no counterpart here (the current-configuration gradient has no
// zero-energy mode of the reference lattice to stabilise).
template <typename S>
UlsphConfig<S> UlsphConfigFrom(const SolverConfig<S>& tl) {
  UlsphConfig<S> c;
  c.kernel = tl.kernel;
  c.cfl = tl.cfl;
  c.mass_scaling = tl.mass_scaling;
  c.viscosity_linear = tl.viscosity_linear;
  c.viscosity_quadratic = tl.viscosity_quadratic;
  c.min_jacobian = tl.min_jacobian;
  c.max_jacobian = tl.max_jacobian;
  return c;
}

template <typename S, int Dim>
class UlsphSolver {
 public:
  UlsphSolver(const ReferenceParticles<S, Dim>& particles, const Material<S>& material,
              const UlsphConfig<S>& config);

  const ReferenceParticles<S, Dim>& reference() const { return reference_; }
  const State<S, Dim>& state() const { return state_; }
  const Material<S>& material() const { return material_; }
  const UlsphConfig<S>& config() const { return config_; }
  std::size_t size() const { return reference_.size(); }

  // Mass of particle i [kg], mass scaling included.
  S mass(std::size_t i) const { return mass_[i]; }
  S smoothing_length() const { return h_; }  // h [m]
  // Dilatational wave speed of the (mass-scaled) material [m/s].
  S WaveSpeed() const { return wave_speed_; }
  // Stable time step cfl * h / c [s], the same as the total-Lagrangian solver's (Eq. 30).
  S StableTimeStep() const { return config_.cfl * h_ / wave_speed_; }

  // Set-up (allocates): constraints and initial conditions, as in TlsphSolver.
  int AddVelocityConstraint(VelocityConstraint<S, Dim> constraint);
  void SetConstraintVelocity(int index, const Vec<S, Dim>& velocity);
  void SetBodyAcceleration(const Vec<S, Dim>& g) { body_acceleration_ = g; }
  std::vector<S>& temperature() { return state_.temperature; }
  void SetUniformTemperature(S kelvin) {
    std::fill(state_.temperature.begin(), state_.temperature.end(), kelvin);
  }
  // Back to the reference configuration at rest, stress-free, with a uniform temperature [K].
  // Allocates nothing.
  void ResetToReference(S kelvin);
  // Sets positions x = X + u(X) and velocities v(X). The stress is a history variable of the
  // hypoelastic law, so the displaced configuration is taken as stress-free (F = I, rho = rho0);
  // the plastic state and temperatures are kept. Allocates nothing; returns the neighbour
  // search's report.
  template <typename Displacement, typename Velocity>
  StepReport SetInitialState(Displacement&& u_of_X, Velocity&& v_of_X);

  // Advances by dt [s]. External(state, forces) may add forces [N] at the new positions. On a
  // capacity or non-finite position status the step stops after the drift (the caller stops).
  template <typename External = NoExternalForce>
  StepReport Step(S dt, External&& external = {});

  // Diagnostics (no allocation).
  S KineticEnergy() const;
  S WorkEnergy() const;   // sum V0 int J sigma : D dt [J]: the internal energy
  S PlasticWork() const;  // sum V0 int J sigma_y d eps_p [J]
  Vec<S, Dim> LinearMomentum() const;
  Vec<S, 3> AngularMomentum() const;

  // Current-configuration fields.
  const std::vector<S>& density() const { return density_; }                // rho [kg/m^3]
  const std::vector<Mat3<S>>& cauchy_stress() const { return stress_; }     // sigma [Pa]
  const std::vector<Mat<S, Dim>>& velocity_gradient() const { return L_; }  // L [1/s]
  // Current neighbour lists (the last search): particle i's neighbours are
  // neighbour_index()[neighbour_begin()[i] .. neighbour_begin()[i + 1]).
  const std::vector<std::uint32_t>& neighbour_begin() const { return pair_begin_; }
  const std::vector<std::uint32_t>& neighbour_index() const { return pair_j_; }
  std::size_t neighbour_capacity() const { return capacity_; }  // per particle
  std::size_t initial_max_neighbours() const { return initial_max_neighbours_; }
  std::size_t cell_capacity() const { return cells_.cell_capacity(); }

 private:
  // Cells of half the support radius, two searched on each side (cell_list.hpp).
  static constexpr int kCellReach = 2;
  S CellSize() const { return support_ / S(kCellReach); }
  StepReport FindNeighbours();
  void ComputeVelocityGradient();
  StepReport UpdateStress(S dt);
  template <bool kViscosity, bool kArtificialStress>
  void ComputeInternalForces();
  void ComputeForces();
  void Kick(S half_dt);
  void Drift(S dt);
  void ApplyConstraints();

  ReferenceParticles<S, Dim> reference_;
  Material<S> material_;
  UlsphConfig<S> config_;
  LameConstants<S> lame_;
  S h_ = S(0), support_ = S(0);
  S kernel_at_spacing_ = S(0);  // W(dx) [1/m^Dim], the artificial stress's reference
  S wave_speed_ = S(0);
  S density_scaled_ = S(0);
  Vec<S, Dim> body_acceleration_ = Vec<S, Dim>::Zero();
  std::vector<S> mass_;
  std::vector<VelocityConstraint<S, Dim>> constraints_;
  State<S, Dim> state_;
  std::vector<S> density_;          // rho [kg/m^3]
  std::vector<S> particle_volume_;  // m / rho [m^3] at the last stress update
  std::vector<Mat3<S>> stress_;     // Cauchy sigma [Pa]
  // Neighbour search, all sized once.
  CellList<S, Dim> cells_;
  std::size_t capacity_ = 0, initial_max_neighbours_ = 0;
  std::vector<std::uint32_t> pair_begin_;  // CSR offsets, n + 1
  std::vector<std::uint32_t> pair_j_;      // n x capacity_
  std::vector<Vec<S, Dim>> pair_grad_;     // grad_i W_ij [1/m^(Dim+1)]
  std::vector<S> pair_w_;                  // W(r_ij) [1/m^Dim], with artificial stress only
  // Scratch per particle.
  std::vector<Mat<S, Dim>> L_;                 // velocity gradient [1/s]
  std::vector<Mat<S, Dim>> stress_over_rho2_;  // sigma / rho^2, in-plane [Pa m^6/kg^2]
  std::vector<Mat<S, Dim>> artificial_;        // R_i [Pa m^6/kg^2]
};

// ---- templates that take the caller's functors ----

template <typename S, int Dim>
template <typename Displacement, typename Velocity>
StepReport UlsphSolver<S, Dim>::SetInitialState(Displacement&& u_of_X, Velocity&& v_of_X) {
  for (std::size_t i = 0; i < size(); ++i) {
    state_.x[i] = reference_.position[i] + u_of_X(reference_.position[i]);
    state_.v[i] = v_of_X(reference_.position[i]);
  }
  std::fill(state_.F.begin(), state_.F.end(), Mat3<S>::Identity());
  std::fill(stress_.begin(), stress_.end(), Mat3<S>::Zero());
  std::fill(density_.begin(), density_.end(), density_scaled_);
  std::fill(state_.work_density.begin(), state_.work_density.end(), S(0));
  for (std::size_t i = 0; i < size(); ++i)
    particle_volume_[i] = mass_[i] / density_[i];
  const StepReport report = FindNeighbours();
  if (report.status != StepStatus::kOk) return report;
  ComputeVelocityGradient();
  UpdateStress(S(0));
  ComputeForces();
  return report;
}

template <typename S, int Dim>
template <typename External>
StepReport UlsphSolver<S, Dim>::Step(S dt, External&& external) {
  Kick(S(0.5) * dt);
  ApplyConstraints();
  Drift(dt);
  const StepReport search = FindNeighbours();
  if (search.status != StepStatus::kOk) return search;
  ComputeVelocityGradient();
  const StepReport report = UpdateStress(dt);
  ComputeForces();
  external(state_, state_.f);
  Kick(S(0.5) * dt);
  ApplyConstraints();
  state_.time += dt;
  ++state_.steps;
  return report;
}

extern template class UlsphSolver<float, 2>;
extern template class UlsphSolver<float, 3>;
extern template class UlsphSolver<double, 2>;
extern template class UlsphSolver<double, 3>;

}  // namespace forgetwin::solver
