// The corrected total-Lagrangian SPH solver for solids (Ba 2019, Sections 2-4).
//
// One Step() reads like the seed's algorithm (Figure 2):
//   kick v by dt/2 (Eq. 28) -> velocity constraints -> drift x by dt (Eq. 29)
//   -> deformation gradient F (Eq. 12) -> constitutive update, P = J sigma F^-T (Eq. 16)
//   -> internal forces from the internal energy (Eqs. 20-21) + hourglass + viscosity
//   -> external forces (caller's functor: dies, contact) -> kick v by dt/2 -> constraints.
//
// Forces are the exact derivative of the discrete internal energy sum_i V0_i psi(F_i) with
// F_i = sum_p x_ij (x) g_p, which gives, in gather form,
//   f_i = -dPi/dx_i = Q_i s_i - sum_p sign_p .* (Q_j g_rev_p),   Q = V0 P (in-plane block),
// so that linear and angular momentum are conserved to round-off. In axisymmetry the hoop stretch
// F_tt = r / R adds f_r = -V0 P_tt / R.
//
// Model (reference) and data (state) are separate; all memory is sized in the constructor and
// Step() allocates nothing.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "solver/core/reference_model.hpp"
#include "solver/core/thread_team.hpp"
#include "solver/explicit/pair_slots.hpp"
#include "solver/materials/elastic.hpp"
#include "solver/materials/plasticity.hpp"

namespace forgetwin::solver {

template <typename S>
struct Material {
  S density = S(2810);                               // rho0 [kg/m^3]
  S youngs_modulus = S(70e9);                        // E [Pa]
  S poisson_ratio = S(0.33);                         // nu [-]
  ElasticLaw elastic_law = ElasticLaw::kNeoHookean;  // used when flow_law is empty
  // J2 thermo-viscoplasticity (solver/materials/plasticity.hpp) when set; elastic otherwise.
  std::optional<FlowLaw<S>> flow_law;
  S taylor_quinney = S(0.9);  // beta [-]: fraction of plastic work that becomes heat
};

template <typename S>
struct SolverConfig {
  KernelConfig<S> kernel;
  S cfl = S(0.3);                    // dt = cfl * h / c (Eq. 30 with L_e = h)
  S mass_scaling = S(1);             // density multiplier s >= 1: c' = c / sqrt(s)
  S hourglass_coefficient = S(0.1);  // Ganzenmueller (2015) alpha [-]; LAMMPS's hg ~ 2 alpha
  S viscosity_linear = S(0);         // Monaghan alpha [-]; 0 = off
  S viscosity_quadratic = S(0);      // Monaghan beta [-]
  S min_jacobian = S(0.05);          // J below this is reported as kJacobianOutOfRange
  S max_jacobian = S(20);            // J above this likewise
  // Threads of Step() [1, kMaxThreads], the caller's included; the results are the same bits for
  // any count (every loop is a gather over a static partition of the particles).
  int threads = 1;
};

inline constexpr int kMaxThreads = 16;

enum class StepStatus : std::uint8_t {
  kOk = 0,
  kNonFinite,                  // a NaN or Inf in F or the forces
  kJacobianOutOfRange,         // det F left [min_jacobian, max_jacobian]
  kConstitutiveFailure,        // the constitutive update did not converge
  kThermalFailure,             // the thermal step failed (press model: see its thermal report)
  kNeighbourCapacityExceeded,  // updated-Lagrangian: a particle has more neighbours than sized
  kCellCapacityExceeded,       // updated-Lagrangian: the body's bounding box needs more cells
  kIncrementFailed,  // implicit: an increment failed after every cut-back (see its report)
  kScalarOverflow,   // fixed point: a value left the range and saturated (StepReport::what)
};

const char* ToString(StepStatus status);

struct StepReport {
  StepStatus status = StepStatus::kOk;
  std::int32_t particle = -1;  // first particle that raised the status, -1 if none
  // kScalarOverflow: the operation and the quantity it hit (static strings), else null.
  const char* operation = nullptr;
  const char* quantity = nullptr;
};

// The report of a fixed-point overflow during a step, if the scalar raised one (never for float
// and double). A step that overflowed reports it before anything else: its saturated values
// are not results.
template <typename S>
StepReport ScalarOverflowReport(const StepReport& report) {
  if (!ScalarTraits<S>::Overflowed()) return report;
  const FixedPointStatus* s = ScalarTraits<S>::Status();
  return {StepStatus::kScalarOverflow, report.particle, s->operation, s->quantity};
}

template <typename S, int Dim>
struct VelocityConstraint {
  std::vector<std::uint32_t> particles;
  std::array<bool, Dim> constrained{};         // which components are prescribed
  Vec<S, Dim> velocity = Vec<S, Dim>::Zero();  // prescribed value [m/s]
};

template <typename S, int Dim>
struct State {
  S time = S(0);  // [s]
  std::int64_t steps = 0;
  std::vector<Vec<S, Dim>> x;            // current positions [m]
  std::vector<Vec<S, Dim>> v;            // velocities [m/s]
  std::vector<Vec<S, Dim>> f;            // total force [N]
  std::vector<Mat3<S>> F;                // deformation gradient [-]
  std::vector<Mat3<S>> P;                // first Piola-Kirchhoff stress [Pa]
  std::vector<S> work_density;           // stress work per unit reference volume, int P:dF [J/m^3]
  std::vector<PlasticPoint<S>> plastic;  // plastic state per particle
  std::vector<S> temperature;   // [K]; the flow stress reads it, the thermal step writes it
  std::vector<S> heat_source;   // plastic heating beta D / dt per reference volume [W/m^3]
  std::vector<S> plastic_work;  // accumulated plastic work per reference volume [J/m^3]
};

// A functor that adds nothing: the default external force.
struct NoExternalForce {
  template <typename St, typename Forces>
  void operator()(const St&, Forces&) const {}
};

template <typename S, int Dim>
class TlsphSolver {
 public:
  TlsphSolver(const ReferenceParticles<S, Dim>& particles, const Material<S>& material,
              const SolverConfig<S>& config);

  const ReferenceModel<S, Dim>& model() const { return model_; }
  const State<S, Dim>& state() const { return state_; }
  // The state for an integrator of its own (the implicit quasi-static one, solver/implicit/),
  // which writes x, F, P, the plastic state, work and heat source as Step() would.
  State<S, Dim>& mutable_state() { return state_; }
  const Material<S>& material() const { return material_; }
  const SolverConfig<S>& config() const { return config_; }
  std::size_t size() const { return model_.size(); }

  // Mass of particle i [kg], mass scaling included.
  S mass(std::size_t i) const { return mass_[i]; }
  // Dilatational wave speed of the (mass-scaled) material [m/s].
  S WaveSpeed() const { return wave_speed_; }
  // Stable time step cfl * h / c [s] (Eq. 30).
  S StableTimeStep() const { return config_.cfl * model_.smoothing_length / wave_speed_; }

  // Set-up (allocates): constraints and initial conditions.
  int AddVelocityConstraint(VelocityConstraint<S, Dim> constraint);
  void SetConstraintVelocity(int index, const Vec<S, Dim>& velocity);
  void SetBodyAcceleration(const Vec<S, Dim>& g) { body_acceleration_ = g; }
  // Position [m] and velocity [m/s] of the top symmetry plane (ReferenceParticles::top_mirror):
  // the images across it follow it, so it acts as a frictionless rigid die.
  void SetTopPlane(S z, S velocity) {
    top_plane_ = z;
    top_plane_velocity_ = velocity;
  }
  // Normal force that the images across the bottom plane z = 0 and the top plane exert on
  // particle i [N, compressive positive]: the derivative of the internal energy with respect to
  // each plane's position, particle by particle. Their sums are the die loads.
  S BottomPlaneForce(std::size_t i) const {
    return S(2) * (q_[i] * model_.bottom_image_gradient_sum[i])[Dim - 1];
  }
  S TopPlaneForce(std::size_t i) const {
    return S(-2) * (q_[i] * model_.top_image_gradient_sum[i])[Dim - 1];
  }
  // Temperatures [K] read by the flow stress; the thermal step (solver/heat/thermal.hpp) writes
  // them.
  std::vector<S>& temperature() { return state_.temperature; }
  void SetUniformTemperature(S kelvin) {
    std::fill(state_.temperature.begin(), state_.temperature.end(), kelvin);
  }
  // Back to the reference configuration at rest, with a uniform temperature [K]: the next billet
  // of a press. Allocates nothing.
  void ResetToReference(S kelvin);
  // Sets positions x = X + u and velocities; recomputes F, P and f. Allocates nothing.
  template <typename Displacement, typename Velocity>
  void SetInitialState(Displacement&& u_of_X, Velocity&& v_of_X);

  // Advances by dt [s]. External(state, forces) may add forces [N] at the new positions.
  template <typename External = NoExternalForce>
  StepReport Step(S dt, External&& external = {});

  // Diagnostics (no allocation).
  S KineticEnergy() const;
  S StrainEnergy() const;  // sum V0 psi(F) of the elastic law [J]
  S WorkEnergy() const;    // sum V0 int P:dF [J]: internal energy for any material
  S PlasticWork() const;   // sum V0 int D [J]: the dissipated part of WorkEnergy()
  Vec<S, Dim> LinearMomentum() const;
  Vec<S, 3> AngularMomentum() const;

 private:
  void ThrowOnSetUpOverflow() const;
  void SetUpThreads();
  // Runs body(member, begin, end) over [0, size()) split among the team's members (the whole
  // range at once without a team); a fixed-point overflow on a worker reaches the caller's status.
  template <typename Body>
  void ForEachParticleRange(Body&& body);
  void ComputeDeformationGradient();
  template <bool kImages>
  void ComputeDeformationGradient(std::size_t begin, std::size_t end);
  StepReport UpdateStress(S dt);
  StepReport UpdateStress(S dt, std::size_t begin, std::size_t end);
  template <bool kImages>
  void ComputeHourglassErrors(std::size_t i, const Mat<S, Dim>& Fi);
  // x_ij = image(x_j) - x_i [m] of the lane group of slots starting at `slot`, per component.
  template <bool kImages>
  FORGETWIN_LANE_INLINE std::array<Lane<S>, Dim> PairVectors(std::uint32_t slot,
                                                             const Vec<S, Dim>& xi) const;
  template <bool kHourglass, bool kViscosity, bool kImages>
  void ComputeInternalForces(std::size_t begin, std::size_t end);
  void ComputeForces();
  void Kick(S half_dt);
  void Drift(S dt);
  void ApplyConstraints();

  ReferenceModel<S, Dim> model_;
  Material<S> material_;
  SolverConfig<S> config_;
  LameConstants<S> lame_;
  S wave_speed_ = S(0);
  S density_scaled_ = S(0);
  Vec<S, Dim> body_acceleration_ = Vec<S, Dim>::Zero();
  S top_plane_ = S(0), top_plane_velocity_ = S(0);
  std::vector<S> mass_;
  std::vector<VelocityConstraint<S, Dim>> constraints_;
  State<S, Dim> state_;
  // Scratch, sized once.
  std::vector<Mat<S, Dim>> q_;  // V0_i P_i, in-plane block [N m]
  std::vector<S> hoop_;         // V0_i P_tt,i / R_i [N] (axisymmetry)
  PairSlots<S, Dim> slots_;     // the pairs in the lane loops' layout
  std::vector<S> pair_error_;   // (F_i X_ij - x_ij) . x_ij / |x_ij|^2 per pair slot [-]
  std::vector<Mat3<S>> F_old_;  // F and P at the start of the step, for the work integral
  std::vector<Mat3<S>> P_old_;
  // Threads: the team (none for one thread), member m's particles [partition_[m],
  // partition_[m + 1]), and each member's step report and fixed-point status of the last loop.
  std::unique_ptr<ThreadTeam> team_;
  std::vector<std::size_t> partition_;
  std::vector<StepReport> member_report_;
  std::vector<FixedPointStatus> member_status_;
};

// ---- templates that take the caller's functors ----

template <typename S, int Dim>
template <typename Body>
void TlsphSolver<S, Dim>::ForEachParticleRange(Body&& body) {
  if (!team_) {
    body(0, std::size_t(0), size());
    return;
  }
  using Scalar = ScalarTraits<S>;
  const char* quantity = Scalar::kFixedPoint ? FixedStatus().current : nullptr;
  auto task = [&](int member) {
    const auto m = static_cast<std::size_t>(member);
    if constexpr (Scalar::kFixedPoint) {
      if (member > 0) {
        ClearFixedStatus();
        SetFixedQuantity(quantity);
      }
    }
    body(member, partition_[m], partition_[m + 1]);
    if constexpr (Scalar::kFixedPoint) {
      if (member > 0) member_status_[m] = FixedStatus();
    }
  };
  team_->Run(task);
  if constexpr (Scalar::kFixedPoint) {
    // The first member (lowest particles) that overflowed, unless the caller already had: the
    // status a single thread would have raised.
    for (std::size_t m = 1; m < member_status_.size() && !FixedStatus().overflow; ++m) {
      if (member_status_[m].overflow) {
        FixedStatus().overflow = true;
        FixedStatus().operation = member_status_[m].operation;
        FixedStatus().quantity = member_status_[m].quantity;
      }
    }
  }
}

template <typename S, int Dim>
template <typename Displacement, typename Velocity>
void TlsphSolver<S, Dim>::SetInitialState(Displacement&& u_of_X, Velocity&& v_of_X) {
  for (std::size_t i = 0; i < size(); ++i) {
    state_.x[i] = model_.position[i] + u_of_X(model_.position[i]);
    state_.v[i] = v_of_X(model_.position[i]);
  }
  ComputeDeformationGradient();
  UpdateStress(S(0));
  std::fill(state_.work_density.begin(), state_.work_density.end(), S(0));
  ComputeForces();
}

template <typename S, int Dim>
template <typename External>
StepReport TlsphSolver<S, Dim>::Step(S dt, External&& external) {
  using Scalar = ScalarTraits<S>;  // fixed point: names each phase for its overflow status
  Scalar::Clear();
  Scalar::SetQuantity("velocity (first half kick)");
  Kick(S(0.5) * dt);
  ApplyConstraints();
  Scalar::SetQuantity("position (drift)");
  Drift(dt);
  Scalar::SetQuantity("deformation gradient");
  ComputeDeformationGradient();
  Scalar::SetQuantity("stress (constitutive update)");
  const StepReport report = UpdateStress(dt);
  Scalar::SetQuantity("internal force");
  ComputeForces();
  Scalar::SetQuantity("external force (dies)");
  external(state_, state_.f);
  Scalar::SetQuantity("velocity (second half kick)");
  Kick(S(0.5) * dt);
  ApplyConstraints();
  Scalar::SetQuantity("time");
  state_.time += dt;
  ++state_.steps;
  return ScalarOverflowReport<S>(report);
}

extern template class TlsphSolver<float, 2>;
extern template class TlsphSolver<float, 3>;
extern template class TlsphSolver<double, 2>;
extern template class TlsphSolver<double, 3>;
extern template class TlsphSolver<Fixed, 2>;
extern template class TlsphSolver<Fixed, 3>;

}  // namespace forgetwin::solver
