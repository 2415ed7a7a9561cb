#include "solver/explicit/ulsph.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/core/diagnostics.hpp"

namespace forgetwin::solver {
namespace {

std::string Number(double value) {
  return std::to_string(value);
}

// Inverse of the symmetric positive semi-definite correction matrix M_i of the Randles-Libersky
// gradient. Well-conditioned neighbourhoods (every particle of an intact body) take the plain
// inverse; a particle with a nearly flat or empty neighbourhood (torn off by a numerical
// fracture) gets its eigenvalues floored at 1e-3 of the largest, so that its gradient stays
// bounded, and an empty one gets the identity (its L is zero anyway).
template <typename S, int Dim>
Mat<S, Dim> CorrectionInverse(const Mat<S, Dim>& m) {
  const S scale = m.trace() / S(Dim);
  if (!(scale > S(0))) return Mat<S, Dim>::Identity();
  S scale_power = scale;
  for (int a = 1; a < Dim; ++a)
    scale_power *= scale;
  if (m.determinant() > S(1e-2) * scale_power) return m.inverse();
  Eigen::SelfAdjointEigenSolver<Mat<S, Dim>> eig;
  eig.computeDirect(m);
  Vec<S, Dim> lambda = eig.eigenvalues();
  const S floor = S(1e-3) * lambda.maxCoeff();
  for (int a = 0; a < Dim; ++a)
    lambda[a] = std::max(lambda[a], floor);
  return eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
}

// f^n for a small integer n >= 1, without pow().
template <typename S>
S IntegerPower(S f, int n) {
  S r = f;
  for (int k = 1; k < n; ++k)
    r *= f;
  return r;
}

}  // namespace

template <typename S, int Dim>
UlsphSolver<S, Dim>::UlsphSolver(const ReferenceParticles<S, Dim>& particles,
                                 const Material<S>& material, const UlsphConfig<S>& config)
    : reference_(particles),
      material_(material),
      config_(config),
      lame_(LameFromYoung(material.youngs_modulus, material.poisson_ratio)) {
  const std::string who = "updated-Lagrangian solver: ";
  if (particles.size() < 2) throw std::invalid_argument(who + "fewer than 2 particles");
  if (particles.geometry == Geometry::kAxisymmetric) {
    throw std::invalid_argument(who +
                                "the axisymmetric geometry is not supported (3-D or plane "
                                "strain only)");
  }
  bool mirrored = particles.top_mirror;
  for (bool m : particles.mirror)
    mirrored = mirrored || m;
  if (mirrored) {
    throw std::invalid_argument(who + "symmetry planes (mirror images) are not supported");
  }
  if (!material.flow_law && material.elastic_law != ElasticLaw::kNeoHookean) {
    throw std::invalid_argument(who +
                                "elastic_law St Venant-Kirchhoff is not supported (the "
                                "elastic response is hypoelastic, that of the Neo-Hookean "
                                "law at small strain)");
  }
  if (!(particles.spacing > S(0))) {
    throw std::invalid_argument(who + "lattice spacing must be > 0 m, got " +
                                Number(double(particles.spacing)));
  }
  if (!(material.density > S(0))) {
    throw std::invalid_argument("material: density must be > 0 kg/m^3, got " +
                                Number(double(material.density)));
  }
  if (!(config.kernel.h_over_dx >= S(0.8) && config.kernel.h_over_dx <= S(3))) {
    throw std::invalid_argument("kernel: h_over_dx = " + Number(double(config.kernel.h_over_dx)) +
                                " is outside the expected range [0.8, 3]");
  }
  if (!(config.mass_scaling >= S(1))) {
    throw std::invalid_argument(who + "mass_scaling must be >= 1, got " +
                                Number(double(config.mass_scaling)));
  }
  if (!(config.cfl > S(0) && config.cfl <= S(1))) {
    throw std::invalid_argument(who + "cfl must be in (0, 1], got " + Number(double(config.cfl)));
  }
  if (!(config.artificial_stress >= S(0) && config.artificial_stress <= S(1))) {
    throw std::invalid_argument(who + "artificial_stress must be in [0, 1], got " +
                                Number(double(config.artificial_stress)));
  }
  if (config.artificial_stress_exponent < 1 || config.artificial_stress_exponent > 8) {
    throw std::invalid_argument(who + "artificial_stress_exponent must be in [1, 8], got " +
                                std::to_string(config.artificial_stress_exponent));
  }
  if (!(config.neighbour_capacity_factor >= S(1) && config.neighbour_capacity_factor <= S(100))) {
    throw std::invalid_argument(who + "neighbour_capacity_factor must be in [1, 100], got " +
                                Number(double(config.neighbour_capacity_factor)));
  }
  if (!(config.cell_capacity_factor >= S(1) && config.cell_capacity_factor <= S(1e4))) {
    throw std::invalid_argument(who + "cell_capacity_factor must be in [1, 1e4], got " +
                                Number(double(config.cell_capacity_factor)));
  }
  const std::size_t n = particles.size();
  h_ = config.kernel.h_over_dx * particles.spacing;
  support_ = KernelSupportFactor<S>() * h_;
  kernel_at_spacing_ = KernelW<S, Dim>(config.kernel.type, particles.spacing, h_);
  density_scaled_ = material.density * config.mass_scaling;
  wave_speed_ = std::sqrt(lame_.p_wave() / density_scaled_);
  mass_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    mass_[i] = density_scaled_ * particles.volume[i];

  state_.x = particles.position;
  state_.v.assign(n, Vec<S, Dim>::Zero());
  state_.f.assign(n, Vec<S, Dim>::Zero());
  state_.F.assign(n, Mat3<S>::Identity());
  state_.P.assign(n, Mat3<S>::Zero());
  state_.work_density.assign(n, S(0));
  state_.plastic.assign(n, PlasticPoint<S>{});
  state_.temperature.assign(n, S(293.15));
  state_.heat_source.assign(n, S(0));
  state_.plastic_work.assign(n, S(0));
  density_.assign(n, density_scaled_);
  particle_volume_.assign(n, S(0));
  stress_.assign(n, Mat3<S>::Zero());
  L_.assign(n, Mat<S, Dim>::Zero());
  stress_over_rho2_.assign(n, Mat<S, Dim>::Zero());
  artificial_.assign(n, Mat<S, Dim>::Zero());

  // Capacities from the reference configuration.
  Vec<S, Dim> lo, hi;
  const S cells = CellList<S, Dim>::CellsNeeded(particles.position, CellSize(), lo, hi);
  if (!(cells * config.cell_capacity_factor < S(1e8))) {
    throw std::invalid_argument(who + "the body needs " + Number(double(cells)) +
                                " cells of the support radius; more than 1e8 with the capacity "
                                "factor");
  }
  cells_.Reserve(n, static_cast<std::size_t>(std::ceil(config.cell_capacity_factor * cells)),
                 kCellReach);
  cells_.Bin(particles.position, CellSize());
  const S support2 = support_ * support_;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t count = 0;
    cells_.ForEachCandidate(particles.position[i], [&](std::uint32_t j) {
      if (j != i && (particles.position[j] - particles.position[i]).squaredNorm() < support2) {
        ++count;
      }
    });
    if (count < static_cast<std::size_t>(Dim)) {
      throw std::invalid_argument(who + "particle " + std::to_string(i) + " has only " +
                                  std::to_string(count) + " neighbours; increase h_over_dx");
    }
    initial_max_neighbours_ = std::max(initial_max_neighbours_, count);
  }
  capacity_ = static_cast<std::size_t>(
      std::ceil(config.neighbour_capacity_factor * S(initial_max_neighbours_)));
  pair_begin_.assign(n + 1, 0);
  pair_j_.assign(n * capacity_, 0);
  pair_grad_.assign(n * capacity_, Vec<S, Dim>::Zero());
  if (config.artificial_stress > S(0)) pair_w_.assign(n * capacity_, S(0));
  ResetToReference(S(293.15));
}

template <typename S, int Dim>
int UlsphSolver<S, Dim>::AddVelocityConstraint(VelocityConstraint<S, Dim> constraint) {
  for (auto i : constraint.particles) {
    if (i >= size()) {
      throw std::invalid_argument("velocity constraint: particle index " + std::to_string(i) +
                                  " >= particle count " + std::to_string(size()));
    }
  }
  constraints_.push_back(std::move(constraint));
  return static_cast<int>(constraints_.size()) - 1;
}

template <typename S, int Dim>
void UlsphSolver<S, Dim>::SetConstraintVelocity(int index, const Vec<S, Dim>& velocity) {
  constraints_[static_cast<std::size_t>(index)].velocity = velocity;
}

template <typename S, int Dim>
void UlsphSolver<S, Dim>::ResetToReference(S kelvin) {
  state_.time = S(0);
  state_.steps = 0;
  std::fill(state_.plastic.begin(), state_.plastic.end(), PlasticPoint<S>{});
  std::fill(state_.heat_source.begin(), state_.heat_source.end(), S(0));
  std::fill(state_.plastic_work.begin(), state_.plastic_work.end(), S(0));
  SetUniformTemperature(kelvin);
  SetInitialState([](const Vec<S, Dim>&) { return Vec<S, Dim>::Zero(); },
                  [](const Vec<S, Dim>&) { return Vec<S, Dim>::Zero(); });
}

// The cell list of the current positions, then every pair within the support radius with its
// kernel gradient grad_i W_ij = W'(r) (x_i - x_j) / r (and W(r) for the artificial stress).
// A particle with more neighbours than its capacity keeps the first ones and the status names it.
template <typename S, int Dim>
StepReport UlsphSolver<S, Dim>::FindNeighbours() {
  const CellListStatus binned = cells_.Bin(state_.x, CellSize());
  if (binned == CellListStatus::kNonFinite) return {StepStatus::kNonFinite, -1};
  if (binned == CellListStatus::kCapacityExceeded) return {StepStatus::kCellCapacityExceeded, -1};
  StepReport report;
  const KernelType type = config_.kernel.type;
  const S h = h_, support2 = support_ * support_;
  const bool with_w = !pair_w_.empty();
  const Vec<S, Dim>* const x = state_.x.data();
  const auto capacity = static_cast<std::uint32_t>(capacity_);
  std::uint32_t p = 0;
  for (std::size_t i = 0; i < size(); ++i) {
    pair_begin_[i] = p;
    const std::uint32_t limit = p + capacity;
    const Vec<S, Dim> xi = x[i];
    bool full = false;
    cells_.ForEachCandidate(xi, [&](std::uint32_t j) {
      if (j == i) return;
      const Vec<S, Dim> d = xi - x[j];
      const S r2 = d.squaredNorm();
      if (!(r2 < support2)) return;
      if (p == limit) {
        full = true;
        return;
      }
      const S r = std::sqrt(r2);
      pair_j_[p] = j;
      pair_grad_[p] =
          r > S(0) ? Vec<S, Dim>((KernelDwDr<S, Dim>(type, r, h) / r) * d) : Vec<S, Dim>::Zero();
      if (with_w) pair_w_[p] = KernelW<S, Dim>(type, r, h);
      ++p;
    });
    if (full && report.status == StepStatus::kOk) {
      report = {StepStatus::kNeighbourCapacityExceeded, static_cast<std::int32_t>(i)};
    }
  }
  pair_begin_[size()] = p;
  return report;
}

// L_i = sum_j V_j (v_j - v_i) (x) grad_i W_ij, times M_i^-1 with the Randles-Libersky
// correction (V_j = m_j / rho_j of the last stress update).
template <typename S, int Dim>
void UlsphSolver<S, Dim>::ComputeVelocityGradient() {
  const bool corrected = config_.corrected_gradient;
  const Vec<S, Dim>* const x = state_.x.data();
  const Vec<S, Dim>* const v = state_.v.data();
  for (std::size_t i = 0; i < size(); ++i) {
    const Vec<S, Dim> xi = x[i], vi = v[i];
    Mat<S, Dim> G = Mat<S, Dim>::Zero(), M = Mat<S, Dim>::Zero();
    for (std::uint32_t p = pair_begin_[i]; p < pair_begin_[i + 1]; ++p) {
      const std::uint32_t j = pair_j_[p];
      const Vec<S, Dim>& g = pair_grad_[p];
      const S vj = particle_volume_[j];
      G.noalias() += (vj * (v[j] - vi)) * g.transpose();
      if (corrected) M.noalias() += (vj * (x[j] - xi)) * g.transpose();
    }
    L_[i] = corrected ? Mat<S, Dim>(G * CorrectionInverse<S, Dim>(M)) : G;
  }
}

// F by the midpoint rule of dF/dt = L F, rho = rho0 / det F, the deviator by the Hughes-Winget
// integration of the Jaumann rate and the radial return, the pressure of the volumetric law,
// then the force factors sigma / rho^2 and the artificial stress. dt = 0 evaluates the derived
// fields of the current stress without advancing anything (set-up).
template <typename S, int Dim>
StepReport UlsphSolver<S, Dim>::UpdateStress(S dt) {
  StepReport report;
  auto raise = [&report](StepStatus status, std::size_t i) {
    if (report.status == StepStatus::kOk) report = {status, static_cast<std::int32_t>(i)};
  };
  const Mat3<S> I = Mat3<S>::Identity();
  const S mu = lame_.mu, bulk = lame_.bulk(), half = S(0.5) * dt;
  const S eps = config_.artificial_stress;
  for (std::size_t i = 0; i < size(); ++i) {
    Mat3<S> L = Mat3<S>::Zero();
    L.template topLeftCorner<Dim, Dim>() = L_[i];
    const Mat3<S> F = (I - half * L).inverse() * ((I + half * L) * state_.F[i]);
    const S J = F.determinant();
    if (!(J > config_.min_jacobian && J < config_.max_jacobian)) {
      raise(std::isfinite(J) ? StepStatus::kJacobianOutOfRange : StepStatus::kNonFinite, i);
      continue;  // keep the last good stress; the caller stops on the status
    }
    const Mat3<S> D = S(0.5) * (L + L.transpose());
    const Mat3<S> W = S(0.5) * (L - L.transpose());
    const Mat3<S> sigma_old = stress_[i];
    const Mat3<S> s_old = sigma_old - (sigma_old.trace() / S(3)) * I;
    const Mat3<S> Q = (I - half * W).inverse() * (I + half * W);
    Mat3<S> s = Q * s_old * Q.transpose() + (S(2) * mu * dt) * (D - (D.trace() / S(3)) * I);
    if (material_.flow_law && dt > S(0)) {
      const auto r =
          J2RadialReturn(mu, *material_.flow_law, s, state_.temperature[i], dt, state_.plastic[i]);
      if (!r.converged) raise(StepStatus::kConstitutiveFailure, i);
      s = r.deviator;
      state_.plastic_work[i] += J * r.dissipation;  // per reference volume
      state_.heat_source[i] = material_.taylor_quinney * J * r.dissipation / dt;
    }
    const Mat3<S> sigma = s + (S(0.5) * bulk * (J - S(1) / J)) * I;
    // Stress power per reference volume, trapezoidal: int J sigma : D dt.
    state_.work_density[i] += J * S(0.5) * (sigma_old + sigma).cwiseProduct(D).sum() * dt;
    stress_[i] = sigma;
    state_.F[i] = F;
    state_.P[i] = J * sigma * F.inverse().transpose();
    const S rho = density_scaled_ / J;
    density_[i] = rho;
    particle_volume_[i] = mass_[i] / rho;
    const Mat<S, Dim> plane = sigma.template topLeftCorner<Dim, Dim>();
    stress_over_rho2_[i] = plane / (rho * rho);
    if (eps > S(0)) {
      // GMS Eq. 2.9: R = -eps sigma'_a / rho^2 on the tensile principal stresses.
      Eigen::SelfAdjointEigenSolver<Mat<S, Dim>> eig;
      eig.computeDirect(plane);
      Mat<S, Dim> R = Mat<S, Dim>::Zero();
      for (int a = 0; a < Dim; ++a) {
        const S principal = eig.eigenvalues()[a];
        if (principal > S(0)) {
          const Vec<S, Dim> e = eig.eigenvectors().col(a);
          R.noalias() -= (eps * principal / (rho * rho)) * (e * e.transpose());
        }
      }
      artificial_[i] = R;
    }
  }
  return report;
}

// The symmetric pair form (GMS Eq. 2.5) in gather order: each pair's term is computed from both
// sides with the same operations, so f_ij = -f_ji exactly and momentum is conserved to the
// round-off of the sums.
template <typename S, int Dim>
template <bool kViscosity, bool kArtificialStress>
void UlsphSolver<S, Dim>::ComputeInternalForces() {
  const S h = h_, c = wave_speed_;
  const S alpha = config_.viscosity_linear, beta = config_.viscosity_quadratic;
  const S eta2 = S(0.01) * h * h;
  const int n = config_.artificial_stress_exponent;
  const S inverse_w_dx = S(1) / kernel_at_spacing_;
  const Vec<S, Dim>* const x = state_.x.data();
  const Vec<S, Dim>* const v = state_.v.data();
  const Mat<S, Dim>* const a = stress_over_rho2_.data();
  const Mat<S, Dim>* const r = artificial_.data();
  for (std::size_t i = 0; i < size(); ++i) {
    const Vec<S, Dim> xi = x[i], vi = v[i];
    const Mat<S, Dim> ai = a[i];
    Vec<S, Dim> acceleration = Vec<S, Dim>::Zero();
    for (std::uint32_t p = pair_begin_[i]; p < pair_begin_[i + 1]; ++p) {
      const std::uint32_t j = pair_j_[p];
      const Vec<S, Dim>& g = pair_grad_[p];
      Mat<S, Dim> t = ai + a[j];
      if constexpr (kArtificialStress) {
        t += IntegerPower(pair_w_[p] * inverse_w_dx, n) * (r[i] + r[j]);
      }
      Vec<S, Dim> term = t * g;
      if constexpr (kViscosity) {
        const Vec<S, Dim> xij = xi - x[j];
        const S vdotx = (vi - v[j]).dot(xij);
        if (vdotx < S(0)) {
          const S mu = h * vdotx / (xij.squaredNorm() + eta2);  // [m/s]
          const S pi = (-alpha * c * mu + beta * mu * mu) / (S(0.5) * (density_[i] + density_[j]));
          term -= pi * g;
        }
      }
      acceleration.noalias() += mass_[j] * term;
    }
    state_.f[i] = mass_[i] * (acceleration + body_acceleration_);
  }
}

template <typename S, int Dim>
void UlsphSolver<S, Dim>::ComputeForces() {
  const bool viscosity = config_.viscosity_linear != S(0) || config_.viscosity_quadratic != S(0);
  const bool stress = config_.artificial_stress > S(0);
  if (viscosity && stress) {
    ComputeInternalForces<true, true>();
  } else if (viscosity) {
    ComputeInternalForces<true, false>();
  } else if (stress) {
    ComputeInternalForces<false, true>();
  } else {
    ComputeInternalForces<false, false>();
  }
}

template <typename S, int Dim>
void UlsphSolver<S, Dim>::Kick(S half_dt) {
  for (std::size_t i = 0; i < size(); ++i)
    state_.v[i] += (half_dt / mass_[i]) * state_.f[i];
}

template <typename S, int Dim>
void UlsphSolver<S, Dim>::Drift(S dt) {
  for (std::size_t i = 0; i < size(); ++i)
    state_.x[i] += dt * state_.v[i];
}

template <typename S, int Dim>
void UlsphSolver<S, Dim>::ApplyConstraints() {
  for (const auto& c : constraints_) {
    for (auto i : c.particles) {
      for (int a = 0; a < Dim; ++a) {
        if (c.constrained[static_cast<std::size_t>(a)]) state_.v[i][a] = c.velocity[a];
      }
    }
  }
}

template <typename S, int Dim>
S UlsphSolver<S, Dim>::KineticEnergy() const {
  return KineticEnergyOf<S, Dim>(mass_, state_.v);
}

template <typename S, int Dim>
S UlsphSolver<S, Dim>::WorkEnergy() const {
  return VolumeIntegral(reference_.volume, state_.work_density);
}

template <typename S, int Dim>
S UlsphSolver<S, Dim>::PlasticWork() const {
  return VolumeIntegral(reference_.volume, state_.plastic_work);
}

template <typename S, int Dim>
Vec<S, Dim> UlsphSolver<S, Dim>::LinearMomentum() const {
  return LinearMomentumOf<S, Dim>(mass_, state_.v);
}

template <typename S, int Dim>
Vec<S, 3> UlsphSolver<S, Dim>::AngularMomentum() const {
  return AngularMomentumOf<S, Dim>(mass_, state_.x, state_.v);
}

template class UlsphSolver<float, 2>;
template class UlsphSolver<float, 3>;
template class UlsphSolver<double, 2>;
template class UlsphSolver<double, 3>;

}  // namespace forgetwin::solver
