// The implicit quasi-static integrator of the total-Lagrangian press model (issue 12).
//
// Each increment of die travel solves static equilibrium of the discrete total-Lagrangian energy
// (the seed's Eqs. 12 and 20-21) with the constitutive update over the increment:
//
//   find x such that  r(x) = f_int(x) + f_hg(x) + f_fric(x) = 0,
//
// f_int = -d/dx sum_p V0_p psi_p(F_p(x)) with F_p = sum_q x_pq (x) g_q (Eq. 12), the stress from
// J2ReturnMapping(F_n, F_p, T, dt) (backward Euler from the increment's start, rates = increment /
// dt, so the viscoplastic laws stay rate dependent); f_hg the same hourglass pair forces as the
// explicit solver (Ganzenmueller 2015); f_fric regularised Coulomb friction on the die faces. Two
// die contacts:
//  - symmetry planes, as the explicit model (mirror images: the normal contact is in f_int), the
//    top plane an extra unknown when the die lets go (unilateral). Exact without friction; with
//    friction the images make the first layer's F blind to the shear at the die (its
//    neighbourhood is mirrored), so the friction force reaches the billet through the hourglass
//    forces and the load does not converge with resolution;
//  - die faces (penalty): no images; the contact points are the centres and corners of each
//    particle's cell's top and bottom faces, phi = x_i + F_i o (o the point's offset from the
//    particle in the reference, dx/2 from it in each direction), mapped by the particle's own
//    deformation gradient (linear in x). A point that crosses a die plane is pushed back by a
//    penalty spring, and friction acts on its tangential slip. Mapped faces keep homogeneous
//    upsetting exact (the top layer's faces are at the die, not half a spacing below it), put
//    the friction where the shear is, at the die face, and the corners catch the free surface as
//    it folds onto the die.
//
// Newton's method with a line search on the incremental potential: the search direction d solves
// K d = r with K the tangent, and the step length makes the potential's directional derivative
// -d . r(x + a d) small (Crisfield's line search). Because F is LINEAR in x, the stress part of
// the tangent is exact and cheap: K = sum_p B_p^T (V0 dP/dF)_p B_p, with B_p = dF_p/dx constant
// (built once from the reference model) and dP/dF the algorithmic tangent of the return mapping
// (forward differences of the return mapping, five per particle in axisymmetry, each linearised
// about the trial return's root: J2ReturnMappingNear, no flow-law evaluation).
// The hourglass forces are differentiated exactly; the friction with its normal force held. K is
// symmetrised (the hourglass forces and friction are not exactly potential) and factorised by a
// sparse LDL^T whose pattern (second neighbours: the total-Lagrangian neighbour graph never
// changes) and fill-reducing order are analysed once at start-up; every increment is numeric work
// only, allocation-free and deterministic (fixed loop orders, no threads).
//
// The tangent is kept across iterations and increments while the residual falls fast enough
// (modified Newton) and rebuilt when it does not; a failed increment is reported with its reason
// and never accepted: the caller cuts it back and retries.
#pragma once

#include <cstdint>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "solver/contact/die_contact.hpp"
#include "solver/explicit/tlsph.hpp"
#include "solver/implicit/supernodal_ldlt.hpp"

namespace forgetwin::solver {

template <typename S>
struct QuasiStaticConfig {
  // Converged when the largest residual force is below this fraction of the mean die force per
  // particle across the die face (load / particles across the radius) [-].
  S residual_tolerance = S(1e-4);
  int max_iterations = 30;  // Newton iterations per increment
  // The tangent is kept (modified Newton: a back-substitution costs about as much as a residual,
  // a new tangent and factorisation some fifty times more) and rebuilt when an iteration
  // reduced the residual by less than this factor, or after this many iterations on it.
  S tangent_refresh_ratio = S(0.9);
  int tangent_max_age = 30;
  // Coulomb friction as an elastic-plastic law (stick: a tangential spring; slip: the force at
  // mu N): the spring's stiffness is this times E A / dx, A the particle's face on the die [-].
  // The elastic slip of a sticking point is then mu N dx / (k E A), about mu sigma / E of a
  // spacing: well below a micrometre, and independent of the increment size.
  S friction_stiffness_factor = S(1);
  // Forward-difference step of the material tangent dP/dF [-].
  S tangent_perturbation = S(1e-7);
  // The first guess of an increment: 2 extrapolates the last three committed states
  // quadratically in the die travel, 1 the last increment's displacement linearly (Predict).
  int predictor_order = 2;
};

// Why an increment failed.
enum class IncrementStatus : std::uint8_t {
  kConverged = 0,
  kNotConverged,         // max_iterations reached
  kJacobianOutOfRange,   // det F left the solver's range at every trial step
  kConstitutiveFailure,  // the return mapping did not converge
  kNonFinite,            // NaN or Inf in the residual
  kSingularTangent,      // zero pivot in the factorisation
  kLineSearchFailed,     // no step reduced the residual along the Newton direction
};

const char* ToString(IncrementStatus status);

struct IncrementReport {
  IncrementStatus status = IncrementStatus::kConverged;
  int iterations = 0;          // Newton iterations
  int tangents = 0;            // tangents built and factorised
  int residuals = 0;           // residual evaluations (line search included)
  double first_residual = 0;   // largest residual force of the first guess [N]
  double residual = 0;         // final largest residual force [N]
  double tolerance = 0;        // the tolerance it was held to [N]
  std::int32_t particle = -1;  // first particle that failed, -1 if none
  bool top_released = false;   // the top plane is free (the die let go)
};

// Where the time of the increments went, summed over calls [s]; filled only when a clock is
// given (the solver itself reads none: see SetClock).
struct QuasiStaticTimers {
  double residual = 0, tangent = 0, factorise = 0, solve = 0;
  std::int64_t residuals = 0, tangents = 0, solves = 0;
};

template <typename S, int Dim>
class QuasiStaticSolver {
 public:
  static_assert(std::is_same_v<S, double>, "the implicit integrator runs in double");

  // Analyses the pattern and sizes every buffer (allocates; once). dies: the contact (symmetry
  // planes need a model with top and bottom images, penalty dies one without), Coulomb mu [-]
  // and the penalty factor; die_gap: the initial distance between the die faces [m].
  QuasiStaticSolver(const ReferenceModel<S, Dim>& model, const Material<S>& material,
                    const SolverConfig<S>& solver, const DieConfig<S>& dies, S die_gap,
                    const QuasiStaticConfig<S>& config);

  // One increment from the committed state `state` (x, F, P, plastic, temperature at the start)
  // over dt [s] with the top die face at `die` [m]. On success `state` holds the converged
  // increment (x, F, P, plastic state, work, heat source, v = dx / dt, time); on failure it is
  // unchanged. `top_plane` is the billet's top plane [m]: the die face while it pushes, where the
  // billet puts it once the die lets go; updated on success. Allocation-free.
  IncrementReport Increment(State<S, Dim>& state, S dt, S die, S& top_plane);

  // Die loads of the last converged increment [N, compressive positive] and the contact radius
  // [m]: symmetry planes, the largest radius of a particle in the first layer with a positive
  // image force; penalty dies, the largest radius of a face point in contact with the top die.
  S load_top() const { return load_top_; }
  S load_bottom() const { return load_bottom_; }
  S contact_radius() const { return contact_radius_; }
  // Normal force of particle i on the top and bottom die of the last evaluation (image or penalty
  // force) [N].
  S top_normal(std::size_t i) const { return normal_top_[i]; }
  S bottom_normal(std::size_t i) const { return normal_bottom_[i]; }
  // Drops the displacement predictor and the tangent: the next increment starts afresh (a new
  // billet). Allocation-free.
  void Reset();

  std::size_t unknowns() const { return static_cast<std::size_t>(dofs_); }
  std::size_t tangent_nonzeros() const { return static_cast<std::size_t>(matrix_.nonZeros()); }
  // The last assembled tangent: upper triangle, column-major, in the factor's order (benchmarks
  // of the factorisation).
  const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& tangent() const { return matrix_; }
  // A clock for the timers (benchmarks only; seconds from any origin). nullptr: no timing. The
  // solver reads no clock of its own, and its results never depend on this one.
  void SetClock(double (*clock)()) { clock_ = clock; }
  const QuasiStaticTimers& timers() const { return timers_; }

 private:
  static constexpr int kComponents = Dim * Dim + 1;  // in-plane F, then the hoop F_tt
  using Comp = Eigen::Matrix<S, kComponents, 1>;
  using Tangent = Eigen::Matrix<S, kComponents, kComponents>;

  void BuildStencils();
  void BuildPattern();
  void Predict(const State<S, Dim>& state, S die, S top_plane);
  IncrementStatus Equilibrate(const State<S, Dim>& state, S dt, IncrementReport& report);
  void Commit(State<S, Dim>& state, S dt, S& top_plane);
  // r(x) into residual_ (stress, hourglass, friction) at trial_x_, trial_plane_; the trial stress
  // and plastic state into trial_*; false (status in the report) when it cannot be evaluated.
  bool EvaluateResidual(const State<S, Dim>& state, S dt, IncrementReport& report);
  void ComputeDeformationGradients();
  // The yield check's flow stress of every particle's committed point (yield0_): an increment
  // returns the same points at the same temperatures many times. Also forgets the last
  // increment's roots (trial_linearisation_), so that an increment depends on its committed
  // state only, not on how the one before it converged.
  void ComputeYieldStresses(const State<S, Dim>& state);
  bool StressAt(const State<S, Dim>& state, std::size_t p, const Mat3<S>& F, S dt, Mat3<S>& P,
                PlasticPoint<S>& point, S& dissipation,
                ReturnLinearisation<S>& linearisation) const;
  // The same at F near the trial F of particle p, linearised about its return (the tangent's
  // forward differences): no flow-law evaluation.
  void StressNearTrial(const State<S, Dim>& state, std::size_t p, const Mat3<S>& F, S dt,
                       Mat3<S>& P) const;
  void AddStressForces();
  void AddHourglassForces();
  void AddFriction(const State<S, Dim>& state);
  // Penalty dies: a contact point of a particle's cell face, offset from the particle by
  // `offset` in the reference [m]; +1 on the top face, -1 on the bottom one; its share of the
  // penalty and friction stiffness [N/m].
  struct ContactPoint {
    std::uint32_t particle = 0;
    S sign = S(1);
    Vec<S, Dim> offset = Vec<S, Dim>::Zero();
    S stiffness = S(0), friction_stiffness = S(0);
  };
  void BuildContactPoints();
  // Particle p's face on a die in the reference [m^2]: the ring 2 pi R dx in axisymmetry, dx^2 in
  // 3-D (dx per unit depth in plane strain).
  S FaceArea(std::size_t p) const {
    const S dx = model_.spacing;
    if (axisymmetric_) return S(2) * Pi<S>() * model_.position[p][0] * dx;
    return Dim == 3 ? dx * dx : dx;
  }
  // phi = x_p + F_p o of contact point c at positions x [m].
  Vec<S, Dim> PointAt(std::size_t c, const std::vector<Vec<S, Dim>>& x) const;
  // dphi(a)/dx_s(a) of contact point c for stencil slot s of its particle [-].
  S PointWeight(std::size_t c, std::uint32_t s, int a) const;
  void AddPenaltyContact();
  void AddPointFriction(const State<S, Dim>& state);
  void AddPenaltyTangent(const State<S, Dim>& state);
  // w(a, b) c_r(a) c_c(b) over the stencil of contact point c's particle.
  template <typename Weight>
  void AddPointTangent(std::size_t c, Weight&& w);
  void AssembleTangent(const State<S, Dim>& state, S dt);
  void AddStressTangent();
  void AddHourglassTangent();
  void AddFrictionTangent(const State<S, Dim>& state);
  void ApplyPlaneConstraint();
  bool Factorise(IncrementReport& report);
  void SolveDirection();
  void SetTrial(S step);
  S ResidualNorm() const;
  S Tolerance() const;
  // -d . r at the trial point: the potential's slope along d.
  S Slope() const;
  int EntryOf(int row, int col) const;
  double Now() const { return clock_ ? clock_() : 0.0; }

  // y_q = sign_q .* x_j + offset_q z_top - x_i of pair q = (i, j) [m].
  Vec<S, Dim> PairVector(std::uint32_t q, const std::vector<Vec<S, Dim>>& x, S plane) const {
    const auto j = static_cast<std::size_t>(model_.pair_j[q]);
    return model_.pair_sign[q].cwiseProduct(x[j]) + plane * model_.pair_offset_unit[q] -
           x[model_owner_[q]];
  }

  const ReferenceModel<S, Dim>& model_;
  Material<S> material_;
  LameConstants<S> lame_;
  S hourglass_stiffness_ = S(0);  // alpha E / 2 [Pa]
  S friction_ = S(0);             // mu [-]
  bool penalty_ = false;          // penalty dies on the mapped faces (else symmetry planes)
  S penalty_factor_ = S(0);       // contact stiffness kappa E A / dx [-]
  S die_gap_ = S(0);              // [m]
  QuasiStaticConfig<S> config_;
  bool axisymmetric_ = false;
  S min_jacobian_ = S(0), max_jacobian_ = S(0);
  int face_particles_ = 1;  // particles in the top layer
  S load_floor_ = S(0);     // [N]: the tolerance's load scale never falls below it

  // Stencils: particle p's F depends on the positions of its slots (p first, then its distinct
  // neighbours) and on the top plane: dF_p(a, b)/dx_slot(a) = W(a, b), dF_p(z, b)/dz_top = T(b).
  std::vector<std::uint32_t> slot_begin_;     // CSR over particles
  std::vector<std::int32_t> slot_particle_;   // the particle of each slot
  std::vector<Mat<S, Dim>> slot_weight_;      // W per slot [1/m]
  std::vector<Vec<S, Dim>> plane_weight_;     // T per particle [1/m]
  std::vector<std::uint32_t> model_owner_;    // particle i of each pair (i, j)
  std::vector<std::int32_t> pair_slot_of_j_;  // per pair: the slot of j in i's stencil

  // The tangent: unknowns Dim per particle, then the top plane, stored in a fill-reducing order
  // computed once (permuted_); upper triangle, column-major, fixed pattern.
  int dofs_ = 0;
  int plane_dof_ = 0;  // the top plane's permuted index
  std::vector<int> permuted_;
  SupernodalLdlt::Matrix matrix_;
  SupernodalLdlt ldlt_;  // (FixedPatternLdlt, Eigen's SimplicialLDLT, before: 3-5x slower)
  bool factor_valid_ = false;
  int tangent_age_ = 0;        // iterations since the tangent was built
  std::vector<int> diagonal_;  // value index of each (unpermuted) dof's diagonal
  // Per particle, row-major over its stencil's dofs: the value index of (row, column) in the
  // upper triangle, -1 in the lower.
  std::vector<std::uint32_t> stress_map_begin_;
  std::vector<std::int32_t> stress_map_;
  std::vector<std::int32_t> plane_entry_;  // value index of (dof, plane), -1 if none
  // Hourglass rows: particle i's ring (the union of its neighbours' stencils) and the value index
  // of each (row of i, ring column); per slot of i and per pair's slot of j, the ring position.
  std::vector<std::uint32_t> ring_begin_;
  std::vector<std::int32_t> ring_particle_;
  std::vector<std::uint32_t> ring_map_begin_;
  std::vector<std::int32_t> ring_map_;
  std::vector<std::int32_t> self_ring_;
  std::vector<std::uint32_t> pair_ring_begin_;
  std::vector<std::int32_t> pair_ring_;
  Eigen::Matrix<S, Dim, Eigen::Dynamic> local_;  // one particle's hourglass rows

  // The current iterate and the start of its line search.
  std::vector<Vec<S, Dim>> trial_x_, start_x_;
  S trial_plane_ = S(0), start_plane_ = S(0);
  bool plane_free_ = false;  // the die has let go: the top plane is an unknown
  std::vector<Mat3<S>> trial_F_, trial_P_;
  std::vector<PlasticPoint<S>> trial_plastic_;
  std::vector<S> trial_dissipation_;  // [J/m^3]
  std::vector<S> yield0_;             // flow stress at the committed point, zero rate [Pa]
  std::vector<ReturnLinearisation<S>> trial_linearisation_;  // each trial return's root
  std::vector<Tangent> tangent_;               // V0 dP/dF per particle, symmetrised [m^3 Pa]
  std::vector<Mat<S, Dim>> q_;                 // V0 P in-plane [N m]
  std::vector<S> hoop_;                        // V0 P_tt / R [N]
  std::vector<S> pair_error_;                  // hourglass d_q [-]
  std::vector<Vec<S, Dim>> pair_gy_;           // dd_q / dy_q [1/m]
  std::vector<S> normal_top_, normal_bottom_;  // image normal forces [N]
  std::vector<S> friction_normal_;             // the normal force friction acts with [N]
  // Penalty dies: the contact points, their normal force [N], committed and trial friction force
  // [N] and whether they slip.
  std::vector<ContactPoint> points_;
  std::vector<S> point_normal_;
  std::vector<Vec<S, Dim>> point_friction_, trial_point_friction_;
  std::vector<std::uint8_t> point_slipping_;
  S load_top_trial_ = S(0), load_bottom_trial_ = S(0);
  Eigen::VectorXd residual_, direction_, solve_work_;
  // The predictor: the last two increments' displacements and plane travels [m], and how many
  // increments in a row the die pushed.
  std::vector<Vec<S, Dim>> last_dx_, previous_dx_;
  S last_dplane_ = S(0), previous_dplane_ = S(0);
  int pushes_in_row_ = 0;
  bool has_last_ = false;
  // Friction: each particle's tangential spring stiffness [N/m], the committed and trial friction
  // force [N] (tangential components; the normal one is zero) and whether it slips.
  std::vector<S> friction_stiffness_;
  std::vector<Vec<S, Dim>> friction_force_, trial_friction_force_;
  std::vector<std::uint8_t> slipping_;
  S load_top_ = S(0), load_bottom_ = S(0), contact_radius_ = S(0);

  double (*clock_)() = nullptr;
  QuasiStaticTimers timers_;
};

extern template class QuasiStaticSolver<double, 2>;
extern template class QuasiStaticSolver<double, 3>;

}  // namespace forgetwin::solver
