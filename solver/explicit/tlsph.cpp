#include "solver/explicit/tlsph.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "solver/core/diagnostics.hpp"

namespace forgetwin::solver {

const char* ToString(StepStatus status) {
  switch (status) {
    case StepStatus::kOk:
      return "ok";
    case StepStatus::kNonFinite:
      return "non-finite value";
    case StepStatus::kJacobianOutOfRange:
      return "det F out of range";
    case StepStatus::kConstitutiveFailure:
      return "constitutive update did not converge";
    case StepStatus::kThermalFailure:
      return "thermal step failed";
    case StepStatus::kNeighbourCapacityExceeded:
      return "neighbour capacity exceeded";
    case StepStatus::kCellCapacityExceeded:
      return "cell capacity exceeded";
    case StepStatus::kIncrementFailed:
      return "implicit increment did not converge";
    case StepStatus::kScalarOverflow:
      return "fixed-point overflow";
  }
  return "unknown";
}

template <typename S, int Dim>
TlsphSolver<S, Dim>::TlsphSolver(const ReferenceParticles<S, Dim>& particles,
                                 const Material<S>& material, const SolverConfig<S>& config)
    // The fixed-point status is cleared first, so that what ThrowOnSetUpOverflow finds at the end
    // is the set-up's own overflow (a no-op for float and double).
    : model_((ScalarTraits<S>::Clear(), BuildReferenceModel(particles, config.kernel))),
      material_(material),
      config_(config),
      lame_(LameFromYoung(material.youngs_modulus, material.poisson_ratio)) {
  if (!(material.density > S(0))) {
    throw std::invalid_argument("material: density must be > 0 kg/m^3, got " +
                                std::to_string(double(material.density)));
  }
  if (!(config.mass_scaling >= S(1))) {
    throw std::invalid_argument("solver: mass_scaling must be >= 1, got " +
                                std::to_string(double(config.mass_scaling)));
  }
  if (!(config.cfl > S(0) && config.cfl <= S(1))) {
    throw std::invalid_argument("solver: cfl must be in (0, 1], got " +
                                std::to_string(double(config.cfl)));
  }
  top_plane_ = particles.top_plane;
  density_scaled_ = material.density * config.mass_scaling;
  wave_speed_ = sqrt(lame_.p_wave() / density_scaled_);
  const std::size_t n = model_.size();
  mass_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    mass_[i] = density_scaled_ * model_.volume[i];
  state_.x = model_.position;
  state_.v.assign(n, Vec<S, Dim>::Zero());
  state_.f.assign(n, Vec<S, Dim>::Zero());
  state_.F.assign(n, Mat3<S>::Identity());
  state_.P.assign(n, Mat3<S>::Zero());
  state_.work_density.assign(n, S(0));
  state_.plastic.assign(n, PlasticPoint<S>{});
  state_.temperature.assign(n, S(293.15));
  state_.heat_source.assign(n, S(0));
  state_.plastic_work.assign(n, S(0));
  q_.assign(n, Mat<S, Dim>::Zero());
  hoop_.assign(n, S(0));
  slots_ = BuildPairSlots(model_);
  pair_error_.assign(slots_.slot_count(), S(0));
  F_old_.assign(n, Mat3<S>::Identity());
  P_old_.assign(n, Mat3<S>::Zero());
  SetUpThreads();
  SetInitialState([](const Vec<S, Dim>&) { return Vec<S, Dim>::Zero(); },
                  [](const Vec<S, Dim>&) { return Vec<S, Dim>::Zero(); });
  ThrowOnSetUpOverflow();
}

// Fixed point: a reference model, mass or initial stress that left the range is a case the
// format cannot hold; say so at start-up instead of running on saturated values.
template <typename S, int Dim>
void TlsphSolver<S, Dim>::ThrowOnSetUpOverflow() const {
  if (!ScalarTraits<S>::Overflowed()) return;
  const FixedPointStatus* s = ScalarTraits<S>::Status();
  throw std::invalid_argument(std::string("solver: fixed-point overflow in ") + s->operation +
                              " while setting up the solver (mass, reference model or initial "
                              "stress): the case leaves the range of the mm-ms-g Q31.32 format");
}

// The static partition: contiguous particle ranges of about equal work, a particle's work
// counted as its pairs plus a fixed share for its own (constitutive) update. Fixed here once,
// so which thread computes a particle never changes.
template <typename S, int Dim>
void TlsphSolver<S, Dim>::SetUpThreads() {
  const int threads = config_.threads;
  if (threads < 1 || threads > kMaxThreads) {
    throw std::invalid_argument("solver: threads must be in [1, " + std::to_string(kMaxThreads) +
                                "], got " + std::to_string(threads));
  }
  const auto members = static_cast<std::size_t>(threads);
  member_report_.assign(members, StepReport{});
  member_status_.assign(members, FixedPointStatus{});
  partition_.assign(members + 1, size());
  partition_[0] = 0;
  constexpr std::uint64_t kParticleWork = 8;  // pairs' worth
  const std::uint64_t total = std::uint64_t(model_.pair_count()) + kParticleWork * size();
  std::uint64_t work = 0;
  std::size_t m = 1;
  for (std::size_t i = 0; i < size() && m < members; ++i) {
    work += (model_.pair_begin[i + 1] - model_.pair_begin[i]) + kParticleWork;
    if (work * members >= total * m) partition_[m++] = i + 1;
  }
  if (threads > 1) team_ = std::make_unique<ThreadTeam>(threads);
}

template <typename S, int Dim>
int TlsphSolver<S, Dim>::AddVelocityConstraint(VelocityConstraint<S, Dim> constraint) {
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
void TlsphSolver<S, Dim>::SetConstraintVelocity(int index, const Vec<S, Dim>& velocity) {
  constraints_[static_cast<std::size_t>(index)].velocity = velocity;
}

// Eq. (12): F_i = I + sum_p (u_j - u_i) (x) g_p = sum_p x_ij (x) g_p, because the corrected
// gradients satisfy sum_p X_ij (x) g_p = I (Eq. 13). With hourglass control on, the pair errors
// of the same particle follow while its pairs are still in cache.
template <typename S, int Dim>
void TlsphSolver<S, Dim>::ComputeDeformationGradient() {
  ForEachParticleRange([this](int, std::size_t begin, std::size_t end) {
    if (model_.has_images) {
      ComputeDeformationGradient<true>(begin, end);
    } else {
      ComputeDeformationGradient<false>(begin, end);
    }
  });
}

template <typename S, int Dim>
template <bool kImages>
std::array<Lane<S>, Dim> TlsphSolver<S, Dim>::PairVectors(std::uint32_t slot,
                                                          const Vec<S, Dim>& xi) const {
  const Vec<S, Dim>* const x = state_.x.data();
  const std::int32_t* const J = &slots_.j[slot];
  std::array<Lane<S>, Dim> xij;
  for (int a = 0; a < Dim; ++a) {
    const Lane<S> xj = GatherLane<S>(J, [x, a](std::int32_t j) { return x[j][a]; });
    if constexpr (kImages) {
      xij[a] = (LoadLane(&slots_.sign[a][slot]) * xj +
                top_plane_ * LoadLane(&slots_.offset_unit[a][slot])) -
               xi[a];
    } else {
      xij[a] = xj - xi[a];
    }
  }
  return xij;
}

template <typename S, int Dim>
template <bool kImages>
void TlsphSolver<S, Dim>::ComputeDeformationGradient(std::size_t begin, std::size_t end) {
  constexpr int kWidth = kLaneWidth<S>;
  const bool hourglass = config_.hourglass_coefficient != S(0);
  for (std::size_t i = begin; i < end; ++i) {
    const Vec<S, Dim> xi = state_.x[i];
    std::array<std::array<Lane<S>, Dim>, Dim> sum;  // lanes of f(a, b) = sum x_ij,a g_b
    for (auto& row : sum)
      row.fill(ZeroLane<S>());
    for (std::uint32_t s = slots_.begin[i]; s < slots_.begin[i + 1]; s += kWidth) {
      const std::array<Lane<S>, Dim> xij = PairVectors<kImages>(s, xi);
      for (int b = 0; b < Dim; ++b) {
        const Lane<S> g = LoadLane(&slots_.g[b][s]);
        for (int a = 0; a < Dim; ++a)
          sum[a][b] += xij[a] * g;
      }
    }
    Mat<S, Dim> f;
    for (int a = 0; a < Dim; ++a) {
      for (int b = 0; b < Dim; ++b)
        f(a, b) = LaneSum<S>(sum[a][b]);
    }
    F_old_[i] = state_.F[i];
    Mat3<S>& F = state_.F[i];
    F.setIdentity();
    F.template topLeftCorner<Dim, Dim>() = f;
    if (model_.geometry == Geometry::kAxisymmetric) F(2, 2) = xi[0] / model_.position[i][0];
    if (hourglass) ComputeHourglassErrors<kImages>(i, f);
  }
}

// Constitutive update and the per-particle force factors Q_i = V0_i P_i. dt = 0 evaluates the
// stress of the current F without advancing the plastic state (set-up).
template <typename S, int Dim>
StepReport TlsphSolver<S, Dim>::UpdateStress(S dt) {
  ForEachParticleRange([this, dt](int member, std::size_t begin, std::size_t end) {
    member_report_[static_cast<std::size_t>(member)] = UpdateStress(dt, begin, end);
  });
  // The first member's (lowest particles') failure: the one a single thread would report.
  for (const StepReport& r : member_report_) {
    if (r.status != StepStatus::kOk) return r;
  }
  return StepReport{};
}

template <typename S, int Dim>
StepReport TlsphSolver<S, Dim>::UpdateStress(S dt, std::size_t begin, std::size_t end) {
  StepReport report;
  auto raise = [&report](StepStatus status, std::size_t i) {
    if (report.status == StepStatus::kOk) report = {status, static_cast<std::int32_t>(i)};
  };
  for (std::size_t i = begin; i < end; ++i) {
    const Mat3<S>& F = state_.F[i];
    const S J = F.determinant();
    if (!(J > config_.min_jacobian && J < config_.max_jacobian)) {
      raise(isfinite(J) ? StepStatus::kJacobianOutOfRange : StepStatus::kNonFinite, i);
      continue;  // keep the last good stress; the caller stops on the status
    }
    P_old_[i] = state_.P[i];
    if (material_.flow_law && dt > S(0)) {
      const auto r = J2ReturnMapping(lame_, *material_.flow_law, F_old_[i], F,
                                     state_.temperature[i], dt, state_.plastic[i]);
      if (!r.converged) raise(StepStatus::kConstitutiveFailure, i);
      state_.P[i] = r.P;
      state_.plastic_work[i] += r.dissipation;
      state_.heat_source[i] = material_.taylor_quinney * r.dissipation / dt;
    } else if (material_.flow_law) {
      PlasticPoint<S> frozen = state_.plastic[i];  // dt = 0: stress only
      state_.P[i] =
          J2ReturnMapping(lame_, *material_.flow_law, F, F, state_.temperature[i], S(1), frozen).P;
    } else {
      state_.P[i] = ElasticFirstPiola(material_.elastic_law, lame_, F);
    }
    // Stress work, trapezoidal in F: int P : dF.
    state_.work_density[i] += S(0.5) * (P_old_[i] + state_.P[i]).cwiseProduct(F - F_old_[i]).sum();
    q_[i] = model_.volume[i] * state_.P[i].template topLeftCorner<Dim, Dim>();
    if (model_.geometry == Geometry::kAxisymmetric) {
      hoop_[i] = model_.volume[i] * state_.P[i](2, 2) / model_.position[i][0];
    }
  }
  return report;
}

template <typename S, int Dim>
void TlsphSolver<S, Dim>::ResetToReference(S kelvin) {
  state_.time = S(0);
  state_.steps = 0;
  std::fill(state_.plastic.begin(), state_.plastic.end(), PlasticPoint<S>{});
  std::fill(state_.heat_source.begin(), state_.heat_source.end(), S(0));
  std::fill(state_.plastic_work.begin(), state_.plastic_work.end(), S(0));
  std::fill(state_.F.begin(), state_.F.end(), Mat3<S>::Identity());
  std::fill(state_.P.begin(), state_.P.end(), Mat3<S>::Zero());
  SetUniformTemperature(kelvin);
  SetInitialState([](const Vec<S, Dim>&) { return Vec<S, Dim>::Zero(); },
                  [](const Vec<S, Dim>&) { return Vec<S, Dim>::Zero(); });
}

// Hourglass control (Ganzenmueller, CMAME 286, 2015): the error of the pair vector against the
// smooth field, F_i X_ij - x_ij, projected on the current pair direction and divided by |x_ij|,
// d_ij = (F_i X_ij - x_ij) . x_ij / |x_ij|^2 [-]. Computed once per pair here so that the force
// loop needs only d of the reverse pair, not the neighbour's F.
template <typename S, int Dim>
template <bool kImages>
void TlsphSolver<S, Dim>::ComputeHourglassErrors(std::size_t i, const Mat<S, Dim>& Fi) {
  constexpr int kWidth = kLaneWidth<S>;
  const Vec<S, Dim> xi = state_.x[i];
  for (std::uint32_t s = slots_.begin[i]; s < slots_.begin[i + 1]; s += kWidth) {
    const std::array<Lane<S>, Dim> xij = PairVectors<kImages>(s, xi);
    std::array<Lane<S>, Dim> dX;
    for (int b = 0; b < Dim; ++b)
      dX[b] = LoadLane(&slots_.dX[b][s]);
    Lane<S> dot = ZeroLane<S>(), r2 = LoadLane(&slots_.empty[s]);  // 1 in an empty slot
    for (int a = 0; a < Dim; ++a) {
      Lane<S> e = Fi(a, 0) * dX[0];
      for (int b = 1; b < Dim; ++b)
        e += Fi(a, b) * dX[b];
      e -= xij[a];
      dot += e * xij[a];
      r2 += xij[a] * xij[a];
    }
    StoreLane(&pair_error_[s], dot / r2);
  }
}

// Eqs. (20)-(21) in gather form, plus the pair forces of hourglass control and Monaghan
// artificial viscosity, each antisymmetric and central so that momentum is conserved.
// kImages = false drops the mirror signs for models without symmetry planes.
template <typename S, int Dim>
template <bool kHourglass, bool kViscosity, bool kImages>
void TlsphSolver<S, Dim>::ComputeInternalForces(std::size_t begin, std::size_t end) {
  constexpr int kWidth = kLaneWidth<S>;
  const PairSlots<S, Dim>& ps = slots_;
  const Mat<S, Dim>* const q = q_.data();
  const Vec<S, Dim>* const v = state_.v.data();
  const S* const error = pair_error_.data();
  // The pair force -alpha E w_hg (d_ij + d_ji) / 2 x_ij: d_ij + d_ji is the error of the
  // averaged gradient (F_i + F_j) X_ij / 2 - x_ij along the pair.
  const S hourglass_stiffness = S(0.5) * config_.hourglass_coefficient * material_.youngs_modulus;
  const S h = model_.smoothing_length;
  const S rho_c = density_scaled_ * wave_speed_;
  const S h2_eps = S(0.01) * h * h;
  const S alpha = -config_.viscosity_linear;
  const S rho_beta = density_scaled_ * config_.viscosity_quadratic;
  for (std::size_t i = begin; i < end; ++i) {
    const Vec<S, Dim> xi = state_.x[i];
    const Vec<S, Dim> vi = v[i];
    std::array<Lane<S>, Dim> sum;  // lanes of sum_p sign .* (Q_j g_rev) + pair force x_ij
    sum.fill(ZeroLane<S>());
    for (std::uint32_t s = ps.begin[i]; s < ps.begin[i + 1]; s += kWidth) {
      const std::int32_t* const J = &ps.j[s];
      std::array<Lane<S>, Dim> g_rev;
      for (int b = 0; b < Dim; ++b)
        g_rev[b] = LoadLane(&ps.g_rev[b][s]);
      for (int a = 0; a < Dim; ++a) {
        auto qj = [q, a](int b) { return [q, a, b](std::int32_t j) { return q[j](a, b); }; };
        Lane<S> qg = GatherLane<S>(J, qj(0)) * g_rev[0];
        for (int b = 1; b < Dim; ++b)
          qg += GatherLane<S>(J, qj(b)) * g_rev[b];
        if constexpr (kImages) {
          sum[a] += LoadLane(&ps.sign[a][s]) * qg;
        } else {
          sum[a] += qg;
        }
      }
      if constexpr (kHourglass || kViscosity) {
        const std::array<Lane<S>, Dim> xij = PairVectors<kImages>(s, xi);
        Lane<S> pair_force = ZeroLane<S>();  // along x_ij, divided by |x_ij| [N/m]
        if constexpr (kHourglass) {
          const Lane<S> reverse_error =
              GatherLane<S>(&ps.reverse[s], [error](std::uint32_t r) { return error[r]; });
          pair_force += (hourglass_stiffness * LoadLane(&ps.hourglass_weight[s])) *
                        (LoadLane(&error[s]) + reverse_error);
        }
        if constexpr (kViscosity) {
          Lane<S> vdotx = ZeroLane<S>(), r2 = LoadLane(&ps.empty[s]);  // 1 in an empty slot
          for (int a = 0; a < Dim; ++a) {
            Lane<S> vj = GatherLane<S>(J, [v, a](std::int32_t j) { return v[j][a]; });
            if constexpr (kImages) {
              vj = LoadLane(&ps.sign[a][s]) * vj +
                   top_plane_velocity_ * LoadLane(&ps.offset_unit[a][s]);
            }
            vdotx += (vj - vi[a]) * xij[a];
            r2 += xij[a] * xij[a];
          }
          auto monaghan = [&]() -> Lane<S> {                               // approaching pairs only
            const Lane<S> mu = h * vdotx / (r2 + h2_eps);                  // [m/s]
            const Lane<S> pi = rho_c * (alpha * mu) + rho_beta * mu * mu;  // [Pa]
            return pi * LoadLane(&ps.viscosity_weight[s]) / LaneSqrt<S>(r2);
          };
          if constexpr (kWidth == 1) {
            if (vdotx < S(0)) pair_force += monaghan();  // fixed point: no range risked
          } else {
            pair_force += WhereLess<S>(vdotx, ZeroLane<S>(), monaghan());
          }
        }
        for (int a = 0; a < Dim; ++a)
          sum[a] += pair_force * xij[a];
      }
    }
    Vec<S, Dim> f = q[i] * model_.gradient_sum[i];
    for (int a = 0; a < Dim; ++a)
      f[a] -= LaneSum<S>(sum[a]);
    if (model_.geometry == Geometry::kAxisymmetric) f[0] -= hoop_[i];
    state_.f[i] = f + mass_[i] * body_acceleration_;
  }
}

template <typename S, int Dim>
void TlsphSolver<S, Dim>::ComputeForces() {
  const bool hourglass = config_.hourglass_coefficient != S(0);
  const bool viscosity = config_.viscosity_linear != S(0) || config_.viscosity_quadratic != S(0);
  // Dispatch once per step to the loop specialised for this configuration.
  const int key = (hourglass ? 4 : 0) + (viscosity ? 2 : 0) + (model_.has_images ? 1 : 0);
  ForEachParticleRange([this, key](int, std::size_t begin, std::size_t end) {
    switch (key) {
      case 0:
        ComputeInternalForces<false, false, false>(begin, end);
        break;
      case 1:
        ComputeInternalForces<false, false, true>(begin, end);
        break;
      case 2:
        ComputeInternalForces<false, true, false>(begin, end);
        break;
      case 3:
        ComputeInternalForces<false, true, true>(begin, end);
        break;
      case 4:
        ComputeInternalForces<true, false, false>(begin, end);
        break;
      case 5:
        ComputeInternalForces<true, false, true>(begin, end);
        break;
      case 6:
        ComputeInternalForces<true, true, false>(begin, end);
        break;
      default:
        ComputeInternalForces<true, true, true>(begin, end);
        break;
    }
  });
}

// Eq. (28), split in two half kicks (velocity Verlet, equivalent to the leapfrog). In fixed
// point dt/2 / m is a tiny number (0.2 ms / 6e6 g = 4e-8, a hundred-odd resolution steps), so
// the impulse f dt/2 is formed first and divided by the mass, each rounded once.
template <typename S, int Dim>
void TlsphSolver<S, Dim>::Kick(S half_dt) {
  ForEachParticleRange([this, half_dt](int, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if constexpr (ScalarTraits<S>::kFixedPoint) {
        state_.v[i] += (half_dt * state_.f[i]) / mass_[i];
      } else {
        state_.v[i] += (half_dt / mass_[i]) * state_.f[i];
      }
    }
  });
}

// Eq. (29).
template <typename S, int Dim>
void TlsphSolver<S, Dim>::Drift(S dt) {
  ForEachParticleRange([this, dt](int, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      state_.x[i] += dt * state_.v[i];
  });
}

template <typename S, int Dim>
void TlsphSolver<S, Dim>::ApplyConstraints() {
  for (const auto& c : constraints_) {
    for (auto i : c.particles) {
      for (int a = 0; a < Dim; ++a) {
        if (c.constrained[static_cast<std::size_t>(a)]) state_.v[i][a] = c.velocity[a];
      }
    }
  }
}

template <typename S, int Dim>
S TlsphSolver<S, Dim>::KineticEnergy() const {
  return KineticEnergyOf<S, Dim>(mass_, state_.v);
}

template <typename S, int Dim>
S TlsphSolver<S, Dim>::StrainEnergy() const {
  S e = S(0);
  for (std::size_t i = 0; i < size(); ++i) {
    e += model_.volume[i] * ElasticEnergyDensity(material_.elastic_law, lame_, state_.F[i]);
  }
  return e;
}

template <typename S, int Dim>
S TlsphSolver<S, Dim>::WorkEnergy() const {
  return VolumeIntegral(model_.volume, state_.work_density);
}

template <typename S, int Dim>
S TlsphSolver<S, Dim>::PlasticWork() const {
  return VolumeIntegral(model_.volume, state_.plastic_work);
}

template <typename S, int Dim>
Vec<S, Dim> TlsphSolver<S, Dim>::LinearMomentum() const {
  return LinearMomentumOf<S, Dim>(mass_, state_.v);
}

template <typename S, int Dim>
Vec<S, 3> TlsphSolver<S, Dim>::AngularMomentum() const {
  return AngularMomentumOf<S, Dim>(mass_, state_.x, state_.v);
}

template class TlsphSolver<float, 2>;
template class TlsphSolver<float, 3>;
template class TlsphSolver<double, 2>;
template class TlsphSolver<double, 3>;
template class TlsphSolver<Fixed, 2>;
template class TlsphSolver<Fixed, 3>;

}  // namespace forgetwin::solver
