#include "solver/implicit/quasi_static.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/OrderingMethods>

namespace forgetwin::solver {

const char* ToString(IncrementStatus status) {
  switch (status) {
    case IncrementStatus::kConverged:
      return "converged";
    case IncrementStatus::kNotConverged:
      return "Newton iterations exhausted";
    case IncrementStatus::kJacobianOutOfRange:
      return "det F out of range";
    case IncrementStatus::kConstitutiveFailure:
      return "constitutive update did not converge";
    case IncrementStatus::kNonFinite:
      return "non-finite residual";
    case IncrementStatus::kSingularTangent:
      return "singular tangent";
    case IncrementStatus::kLineSearchFailed:
      return "line search found no descent";
  }
  return "unknown";
}

namespace {

// Index of the in-plane component F(a, b) in the component vector; the hoop F_tt (axisymmetric)
// is the last one.
template <int Dim>
constexpr int Component(int a, int b) {
  return a * Dim + b;
}

}  // namespace

template <typename S, int Dim>
QuasiStaticSolver<S, Dim>::QuasiStaticSolver(const ReferenceModel<S, Dim>& model,
                                             const Material<S>& material,
                                             const SolverConfig<S>& solver,
                                             const DieConfig<S>& dies, S die_gap,
                                             const QuasiStaticConfig<S>& config)
    : model_(model),
      material_(material),
      lame_(LameFromYoung(material.youngs_modulus, material.poisson_ratio)),
      hourglass_stiffness_(S(0.5) * solver.hourglass_coefficient * material.youngs_modulus),
      friction_(dies.friction_coefficient),
      penalty_(dies.contact == DieContact::kPenalty),
      penalty_factor_(dies.penalty_factor),
      die_gap_(die_gap),
      config_(config),
      axisymmetric_(model.geometry == Geometry::kAxisymmetric) {
  if (!(config.residual_tolerance > S(0)) || config.max_iterations < 1) {
    throw std::invalid_argument(
        "implicit: residual_tolerance must be > 0 and max_iterations >= 1, got " +
        std::to_string(double(config.residual_tolerance)) + " and " +
        std::to_string(config.max_iterations));
  }
  if (config.predictor_order != 1 && config.predictor_order != 2) {
    throw std::invalid_argument("implicit: predictor_order must be 1 or 2, got " +
                                std::to_string(config.predictor_order));
  }
  const std::size_t n = model.size();
  min_jacobian_ = solver.min_jacobian;
  max_jacobian_ = solver.max_jacobian;
  friction_stiffness_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    friction_stiffness_[i] =
        config.friction_stiffness_factor * material.youngs_modulus * FaceArea(i) / model.spacing;
  }
  friction_force_.assign(n, Vec<S, Dim>::Zero());
  trial_friction_force_.assign(n, Vec<S, Dim>::Zero());
  slipping_.assign(n, 0);
  trial_x_.assign(n, Vec<S, Dim>::Zero());
  start_x_.assign(n, Vec<S, Dim>::Zero());
  last_dx_.assign(n, Vec<S, Dim>::Zero());
  previous_dx_.assign(n, Vec<S, Dim>::Zero());
  trial_F_.assign(n, Mat3<S>::Identity());
  trial_P_.assign(n, Mat3<S>::Zero());
  trial_plastic_.assign(n, PlasticPoint<S>{});
  trial_dissipation_.assign(n, S(0));
  yield0_.assign(n, S(0));
  trial_linearisation_.assign(n, ReturnLinearisation<S>{});
  q_.assign(n, Mat<S, Dim>::Zero());
  hoop_.assign(n, S(0));
  tangent_.assign(n, Tangent::Zero());
  pair_error_.assign(model.pair_count(), S(0));
  pair_gy_.assign(model.pair_count(), Vec<S, Dim>::Zero());
  normal_top_.assign(n, S(0));
  normal_bottom_.assign(n, S(0));
  friction_normal_.assign(n, S(0));
  model_owner_.resize(model.pair_count());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t q = model.pair_begin[i]; q < model.pair_begin[i + 1]; ++q)
      model_owner_[q] = static_cast<std::uint32_t>(i);
  }
  // The top layer of particles: the die force per particle across the face sizes the tolerance.
  int top_layer = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (model.position[i][Dim - 1] > die_gap - model.spacing) ++top_layer;
  }
  face_particles_ = std::max(1, top_layer);
  const S face_area = axisymmetric_ ? Pi<S>() * std::pow(S(face_particles_) * model.spacing, 2)
                                    : S(face_particles_) * model.spacing * model.spacing;
  load_floor_ = S(1e-6) * material.youngs_modulus * face_area;
  BuildStencils();
  const bool die_images =
      std::any_of(plane_weight_.begin(), plane_weight_.end(),
                  [](const Vec<S, Dim>& t) { return t != Vec<S, Dim>::Zero(); }) ||
      std::any_of(model.bottom_image_gradient_sum.begin(), model.bottom_image_gradient_sum.end(),
                  [](const Vec<S, Dim>& g) { return g[Dim - 1] != S(0); });
  if (penalty_ == die_images) {
    throw std::invalid_argument(penalty_ ? "implicit: penalty dies need a model without die images"
                                         : "implicit: symmetry-plane dies need die images");
  }
  if (penalty_) BuildContactPoints();
  BuildPattern();
}

// Penalty dies: on each particle's top and bottom cell face, the centre and the corners (offsets
// -dx/2, 0, dx/2 along each tangential direction), weighted 1/4, 1/2, 1/4 per direction (the
// trapezoidal rule over the face's two halves) in the particle's penalty and friction stiffness.
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::BuildContactPoints() {
  constexpr int z = Dim - 1;
  const S h = S(0.5) * model_.spacing;
  const S offsets[3] = {-h, S(0), h};
  const S weights[3] = {S(0.25), S(0.5), S(0.25)};
  points_.clear();
  for (std::size_t p = 0; p < model_.size(); ++p) {
    const S stiffness = penalty_factor_ * material_.youngs_modulus * FaceArea(p) / model_.spacing;
    for (const S sign : {S(1), S(-1)}) {
      for (int k = 0; k < (Dim == 3 ? 9 : 3); ++k) {
        ContactPoint c;
        c.particle = static_cast<std::uint32_t>(p);
        c.sign = sign;
        c.offset[z] = sign * h;
        c.offset[0] = offsets[k % 3];
        S w = weights[k % 3];
        if constexpr (Dim == 3) {
          c.offset[1] = offsets[k / 3];
          w *= weights[k / 3];
        }
        c.stiffness = w * stiffness;
        c.friction_stiffness = w * friction_stiffness_[p];
        points_.push_back(c);
      }
    }
  }
  point_normal_.assign(points_.size(), S(0));
  point_friction_.assign(points_.size(), Vec<S, Dim>::Zero());
  trial_point_friction_.assign(points_.size(), Vec<S, Dim>::Zero());
  point_slipping_.assign(points_.size(), 0);
}

// Particle p's stencil: p, then each distinct j of its pairs. F_p = sum_q (sign_q .* x_j +
// offset_q z_top - x_p) (x) g_q (Eq. 12) gives dF_p(a, b)/dx_j(a) = sum_q sign_q(a) g_q(b),
// dF_p(a, b)/dx_p(a) = -sum_q g_q(b) and dF_p(z, b)/dz_top = sum_q offset_q(z) g_q(b).
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::BuildStencils() {
  const auto& m = model_;
  const std::size_t n = m.size();
  slot_begin_.assign(1, 0);
  slot_particle_.clear();
  slot_weight_.clear();
  plane_weight_.assign(n, Vec<S, Dim>::Zero());
  pair_slot_of_j_.assign(m.pair_count(), -1);
  for (std::size_t p = 0; p < n; ++p) {
    const std::uint32_t first = slot_begin_.back();
    slot_particle_.push_back(static_cast<std::int32_t>(p));
    slot_weight_.push_back(Mat<S, Dim>::Zero());
    for (std::uint32_t q = m.pair_begin[p]; q < m.pair_begin[p + 1]; ++q) {
      const std::int32_t j = m.pair_j[q];
      std::uint32_t s = first;
      while (s < slot_particle_.size() && slot_particle_[s] != j)
        ++s;
      if (s == slot_particle_.size()) {
        slot_particle_.push_back(j);
        slot_weight_.push_back(Mat<S, Dim>::Zero());
      }
      pair_slot_of_j_[q] = static_cast<std::int32_t>(s);
      for (int a = 0; a < Dim; ++a) {
        for (int b = 0; b < Dim; ++b) {
          slot_weight_[s](a, b) += m.pair_sign[q][a] * m.pair_g[q][b];
          slot_weight_[first](a, b) -= m.pair_g[q][b];
        }
      }
      plane_weight_[p] += m.pair_offset_unit[q][Dim - 1] * m.pair_g[q];
    }
    slot_begin_.push_back(static_cast<std::uint32_t>(slot_particle_.size()));
  }
}

// The pattern of the tangent: row particle i couples with every particle of its ring, the union
// of its neighbours' stencils (the hourglass forces reach that far; the stress terms, which
// couple two particles of one stencil, are inside it), and with the top plane. A fill-reducing
// order (AMD) of that pattern is computed once; the matrix is stored in that order.
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::BuildPattern() {
  const std::size_t n = model_.size();
  dofs_ = static_cast<int>(n) * Dim + 1;
  const int plane = dofs_ - 1;
  // Rings.
  ring_begin_.assign(1, 0);
  ring_particle_.clear();
  std::vector<std::int32_t> position_in_ring(n, -1);
  self_ring_.assign(slot_particle_.size(), -1);
  pair_ring_begin_.assign(1, 0);
  pair_ring_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t first = ring_begin_.back();
    auto add = [&](std::int32_t k) {
      if (position_in_ring[static_cast<std::size_t>(k)] < 0) {
        position_in_ring[static_cast<std::size_t>(k)] =
            static_cast<std::int32_t>(ring_particle_.size() - first);
        ring_particle_.push_back(k);
      }
      return position_in_ring[static_cast<std::size_t>(k)];
    };
    for (std::uint32_t s = slot_begin_[i]; s < slot_begin_[i + 1]; ++s)
      self_ring_[s] = add(slot_particle_[s]);
    for (std::uint32_t q = model_.pair_begin[i]; q < model_.pair_begin[i + 1]; ++q) {
      const auto j = static_cast<std::size_t>(model_.pair_j[q]);
      for (std::uint32_t s = slot_begin_[j]; s < slot_begin_[j + 1]; ++s)
        pair_ring_.push_back(add(slot_particle_[s]));
      pair_ring_begin_.push_back(static_cast<std::uint32_t>(pair_ring_.size()));
    }
    for (std::size_t k = first; k < ring_particle_.size(); ++k)
      position_in_ring[static_cast<std::size_t>(ring_particle_[k])] = -1;
    ring_begin_.push_back(static_cast<std::uint32_t>(ring_particle_.size()));
  }
  // Symmetric pattern (both triangles) for the ordering.
  std::vector<Eigen::Triplet<double, int>> entries;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = ring_begin_[i]; k < ring_begin_[i + 1]; ++k) {
      const auto other = static_cast<std::size_t>(ring_particle_[k]);
      for (int a = 0; a < Dim; ++a) {
        for (int b = 0; b < Dim; ++b) {
          const int r = static_cast<int>(i) * Dim + a, c = static_cast<int>(other) * Dim + b;
          entries.emplace_back(r, c, 1.0);
          entries.emplace_back(c, r, 1.0);
        }
      }
      if (plane_weight_[other] != Vec<S, Dim>::Zero() || plane_weight_[i] != Vec<S, Dim>::Zero()) {
        for (int a = 0; a < Dim; ++a) {
          entries.emplace_back(static_cast<int>(i) * Dim + a, plane, 1.0);
          entries.emplace_back(plane, static_cast<int>(i) * Dim + a, 1.0);
        }
      }
    }
  }
  entries.emplace_back(plane, plane, 1.0);
  SupernodalLdlt::Matrix full(dofs_, dofs_);
  full.setFromTriplets(entries.begin(), entries.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> inverse;
  Eigen::AMDOrdering<int> amd;
  amd(full, inverse);
  const Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> perm = inverse.inverse();
  permuted_.resize(static_cast<std::size_t>(dofs_));
  for (int d = 0; d < dofs_; ++d)
    permuted_[static_cast<std::size_t>(d)] = perm.indices()[d];
  plane_dof_ = permuted_[static_cast<std::size_t>(plane)];
  // Upper triangle in the permuted order.
  std::vector<Eigen::Triplet<double, int>> upper;
  upper.reserve(entries.size() / 2 + static_cast<std::size_t>(dofs_));
  for (const auto& e : entries) {
    const int r = permuted_[static_cast<std::size_t>(e.row())];
    const int c = permuted_[static_cast<std::size_t>(e.col())];
    if (r <= c) upper.emplace_back(r, c, 0.0);
  }
  for (int d = 0; d < dofs_; ++d)
    upper.emplace_back(d, d, 0.0);
  matrix_.resize(dofs_, dofs_);
  matrix_.setFromTriplets(upper.begin(), upper.end());
  matrix_.makeCompressed();
  auto slot_of = [this](int dof_a, int dof_b) -> std::int32_t {
    const int e = EntryOf(permuted_[static_cast<std::size_t>(dof_a)],
                          permuted_[static_cast<std::size_t>(dof_b)]);
    if (e < 0) throw std::logic_error("implicit: tangent pattern is missing an entry");
    return e;
  };
  diagonal_.resize(static_cast<std::size_t>(dofs_));
  for (int d = 0; d < dofs_; ++d)
    diagonal_[static_cast<std::size_t>(d)] = slot_of(d, d);
  // Value slots of each particle's ring rows: Dim rows x (Dim * ring + 1) columns.
  ring_map_begin_.assign(1, 0);
  ring_map_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t ring = ring_begin_[i + 1] - ring_begin_[i];
    for (int a = 0; a < Dim; ++a) {
      const int row = static_cast<int>(i) * Dim + a;
      for (std::uint32_t k = 0; k < ring; ++k) {
        const int other = ring_particle_[ring_begin_[i] + k];
        for (int b = 0; b < Dim; ++b)
          ring_map_.push_back(slot_of(row, other * Dim + b));
      }
      ring_map_.push_back(-1);  // the plane column: filled below
    }
    ring_map_begin_.push_back(static_cast<std::uint32_t>(ring_map_.size()));
  }
  // Plane column entries where the pattern has them.
  plane_entry_.assign(n * Dim, -1);
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < Dim; ++a) {
      plane_entry_[i * Dim + static_cast<std::size_t>(a)] =
          EntryOf(permuted_[i * Dim + static_cast<std::size_t>(a)], plane_dof_);
    }
  }
  // Fix the plane column in the ring maps.
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t ring = ring_begin_[i + 1] - ring_begin_[i];
    for (int a = 0; a < Dim; ++a) {
      const std::size_t at =
          ring_map_begin_[i] + static_cast<std::size_t>(a) * (Dim * ring + 1) + Dim * ring;
      ring_map_[at] = plane_entry_[i * Dim + static_cast<std::size_t>(a)];
    }
  }
  // Value index of each (stencil dof, stencil dof) of each particle in the upper triangle, -1 for
  // the lower one.
  stress_map_begin_.assign(1, 0);
  stress_map_.clear();
  for (std::size_t p = 0; p < n; ++p) {
    for (std::uint32_t sr = slot_begin_[p]; sr < slot_begin_[p + 1]; ++sr) {
      for (int a = 0; a < Dim; ++a) {
        const int row = slot_particle_[sr] * Dim + a;
        for (std::uint32_t sc = slot_begin_[p]; sc < slot_begin_[p + 1]; ++sc) {
          for (int c = 0; c < Dim; ++c) {
            const int col = slot_particle_[sc] * Dim + c;
            const bool in_upper = permuted_[static_cast<std::size_t>(row)] <=
                                  permuted_[static_cast<std::size_t>(col)];
            stress_map_.push_back(in_upper ? slot_of(row, col) : -1);
          }
        }
      }
    }
    stress_map_begin_.push_back(static_cast<std::uint32_t>(stress_map_.size()));
  }
  ldlt_.Analyse(matrix_);
  residual_.setZero(dofs_);
  direction_.setZero(dofs_);
  solve_work_.setZero(dofs_);
  std::size_t widest = 0;
  for (std::size_t i = 0; i < n; ++i)
    widest = std::max<std::size_t>(widest, ring_begin_[i + 1] - ring_begin_[i]);
  local_.setZero(Dim, Dim * static_cast<Eigen::Index>(widest) + 1);
}

template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::Reset() {
  has_last_ = false;
  pushes_in_row_ = 0;
  factor_valid_ = false;
  plane_free_ = false;
  load_top_ = load_bottom_ = contact_radius_ = S(0);
  std::fill(friction_force_.begin(), friction_force_.end(), Vec<S, Dim>::Zero());
  std::fill(point_friction_.begin(), point_friction_.end(), Vec<S, Dim>::Zero());
}

// ---- residual ----

template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::ComputeDeformationGradients() {
  const auto& m = model_;
  for (std::size_t i = 0; i < m.size(); ++i) {
    Mat<S, Dim> f = Mat<S, Dim>::Zero();
    for (std::uint32_t q = m.pair_begin[i]; q < m.pair_begin[i + 1]; ++q) {
      f.noalias() += PairVector(q, trial_x_, trial_plane_) * m.pair_g[q].transpose();
    }
    Mat3<S>& F = trial_F_[i];
    F.setIdentity();
    F.template topLeftCorner<Dim, Dim>() = f;
    if (axisymmetric_) F(2, 2) = trial_x_[i][0] / m.position[i][0];  // F_tt = r / R
  }
}

template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::ComputeYieldStresses(const State<S, Dim>& state) {
  std::fill(trial_linearisation_.begin(), trial_linearisation_.end(), ReturnLinearisation<S>{});
  if (!material_.flow_law) return;
  for (std::size_t p = 0; p < model_.size(); ++p)
    yield0_[p] =
        Evaluate(*material_.flow_law, state.plastic[p].plastic_strain, S(0), state.temperature[p]);
}

// The stress of particle p at F over the increment from the committed state (P [Pa], plastic
// point out, dissipation [J/m^3], the return's root); false when the return mapping did not
// converge.
template <typename S, int Dim>
bool QuasiStaticSolver<S, Dim>::StressAt(const State<S, Dim>& state, std::size_t p,
                                         const Mat3<S>& F, S dt, Mat3<S>& P, PlasticPoint<S>& point,
                                         S& dissipation,
                                         ReturnLinearisation<S>& linearisation) const {
  point = state.plastic[p];
  dissipation = S(0);
  if (!material_.flow_law) {
    P = ElasticFirstPiola(material_.elastic_law, lame_, F);
    return true;
  }
  // Warm started from the last iterate's root of this increment (0 at its start).
  const auto r =
      J2ReturnMappingFromYield(lame_, *material_.flow_law, state.F[p], F, state.temperature[p], dt,
                               yield0_[p], point, 40, linearisation.dgamma);
  P = r.P;
  dissipation = r.dissipation;
  linearisation = r.linearisation;
  return r.converged;
}

template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::StressNearTrial(const State<S, Dim>& state, std::size_t p,
                                                const Mat3<S>& F, S dt, Mat3<S>& P) const {
  if (!material_.flow_law) {
    P = ElasticFirstPiola(material_.elastic_law, lame_, F);
    return;
  }
  PlasticPoint<S> point = state.plastic[p];
  P = J2ReturnMappingNear(lame_, *material_.flow_law, state.F[p], F, state.temperature[p], dt,
                          trial_linearisation_[p], point)
          .P;
}

template <typename S, int Dim>
bool QuasiStaticSolver<S, Dim>::EvaluateResidual(const State<S, Dim>& state, S dt,
                                                 IncrementReport& report) {
  const double start = Now();
  ++report.residuals;
  ComputeDeformationGradients();
  const auto& m = model_;
  const std::size_t n = m.size();
  for (std::size_t p = 0; p < n; ++p) {
    const S J = trial_F_[p].determinant();
    if (!(J > min_jacobian_ && J < max_jacobian_)) {
      report.status =
          std::isfinite(J) ? IncrementStatus::kJacobianOutOfRange : IncrementStatus::kNonFinite;
      report.particle = static_cast<std::int32_t>(p);
      return false;
    }
    if (!StressAt(state, p, trial_F_[p], dt, trial_P_[p], trial_plastic_[p], trial_dissipation_[p],
                  trial_linearisation_[p])) {
      report.status = IncrementStatus::kConstitutiveFailure;
      report.particle = static_cast<std::int32_t>(p);
      return false;
    }
    q_[p] = m.volume[p] * trial_P_[p].template topLeftCorner<Dim, Dim>();
    hoop_[p] = axisymmetric_ ? m.volume[p] * trial_P_[p](2, 2) / m.position[p][0] : S(0);
  }
  residual_.setZero();
  AddStressForces();
  if (hourglass_stiffness_ != S(0)) AddHourglassForces();
  if (penalty_) {
    AddPenaltyContact();
    AddPointFriction(state);
  } else {
    AddFriction(state);
  }
  if (!plane_free_) residual_[dofs_ - 1] = 0;
  timers_.residual += Now() - start;
  ++timers_.residuals;
  if (!residual_.allFinite()) {
    report.status = IncrementStatus::kNonFinite;
    return false;
  }
  return true;
}

// f = -dPi/dx with Pi = sum_p V0_p psi_p: f(slot, a) -= sum_b Q_p(a, b) W(a, b); the hoop
// stretch adds -V0 P_tt / R to the particle's own radial force; the plane's generalised force is
// -dPi/dz_top = -sum_p Q_p(z, b) T_p(b), the top die load.
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::AddStressForces() {
  const auto& m = model_;
  constexpr int z = Dim - 1;
  load_top_trial_ = S(0);
  load_bottom_trial_ = S(0);
  for (std::size_t p = 0; p < m.size(); ++p) {
    const Mat<S, Dim>& Q = q_[p];
    for (std::uint32_t s = slot_begin_[p]; s < slot_begin_[p + 1]; ++s) {
      const auto k = static_cast<Eigen::Index>(slot_particle_[s]) * Dim;
      const Mat<S, Dim>& W = slot_weight_[s];
      for (int a = 0; a < Dim; ++a)
        residual_[k + a] -= Q.row(a).dot(W.row(a));
    }
    residual_[static_cast<Eigen::Index>(p) * Dim] -= hoop_[p];
    const S top = -Q.row(z).dot(plane_weight_[p].transpose());
    residual_[dofs_ - 1] += top;
    normal_top_[p] = top;
    normal_bottom_[p] = S(2) * (Q * m.bottom_image_gradient_sum[p])[z];
    load_top_trial_ += top;
    load_bottom_trial_ += normal_bottom_[p];
  }
}

// The explicit solver's hourglass pair forces (tlsph.cpp): f_i -= alpha E / 2 w_q (d_q + d_r) y_q
// with d_q = (F_i X_q - y_q) . y_q / |y_q|^2 and r the reverse pair.
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::AddHourglassForces() {
  const auto& m = model_;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const Mat<S, Dim> Fi = trial_F_[i].template topLeftCorner<Dim, Dim>();
    for (std::uint32_t q = m.pair_begin[i]; q < m.pair_begin[i + 1]; ++q) {
      const Vec<S, Dim> y = PairVector(q, trial_x_, trial_plane_);
      pair_error_[q] = (Fi * m.pair_dX[q] - y).dot(y) / y.squaredNorm();
    }
  }
  for (std::size_t i = 0; i < m.size(); ++i) {
    Vec<S, Dim> f = Vec<S, Dim>::Zero();
    for (std::uint32_t q = m.pair_begin[i]; q < m.pair_begin[i + 1]; ++q) {
      const Vec<S, Dim> y = PairVector(q, trial_x_, trial_plane_);
      f -= (hourglass_stiffness_ * m.pair_hourglass_weight[q] *
            (pair_error_[q] + pair_error_[m.pair_reverse[q]])) *
           y;
    }
    residual_.template segment<Dim>(static_cast<Eigen::Index>(i) * Dim) += f;
  }
}

// Coulomb friction on the particles the die planes press (their image forces, scaled so that the
// capacity is mu times the die load, as the explicit model does, die_contact.hpp), integrated like
// plasticity: the trial force t_n + k du_t of the tangential spring (stick) is returned to the
// Coulomb limit mu N when it exceeds it (slip); the particle feels -t.
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::AddFriction(const State<S, Dim>& state) {
  constexpr int z = Dim - 1;
  S positive_top = S(0), positive_bottom = S(0);
  for (std::size_t i = 0; i < model_.size(); ++i) {
    positive_top += std::max(normal_top_[i], S(0));
    positive_bottom += std::max(normal_bottom_[i], S(0));
  }
  const S scale_top = positive_top > S(0) ? std::max(load_top_trial_, S(0)) / positive_top : S(0);
  const S scale_bottom =
      positive_bottom > S(0) ? std::max(load_bottom_trial_, S(0)) / positive_bottom : S(0);
  for (std::size_t i = 0; i < model_.size(); ++i) {
    friction_normal_[i] = std::max(scale_top * normal_top_[i], S(0)) +
                          std::max(scale_bottom * normal_bottom_[i], S(0));
    Vec<S, Dim>& t = trial_friction_force_[i];
    t.setZero();
    slipping_[i] = 0;
    if (friction_ == S(0) || friction_normal_[i] == S(0)) continue;
    Vec<S, Dim> du = trial_x_[i] - state.x[i];
    du[z] = S(0);
    t = friction_force_[i] + friction_stiffness_[i] * du;
    const S limit = friction_ * friction_normal_[i], magnitude = t.norm();
    if (magnitude > limit) {
      t *= limit / magnitude;
      slipping_[i] = 1;
    }
    residual_.template segment<Dim>(static_cast<Eigen::Index>(i) * Dim) -= t;
  }
}

// phi(a) = x_p(a) + sum_b F_p(a, b) o(b) = x_p(a) + sum_s (sum_b W_s(a, b) o(b)) x_s(a) (no plane
// terms: penalty models have no die images).
template <typename S, int Dim>
S QuasiStaticSolver<S, Dim>::PointWeight(std::size_t c, std::uint32_t s, int a) const {
  const std::size_t p = points_[c].particle;
  return (s == slot_begin_[p] ? S(1) : S(0)) + slot_weight_[s].row(a).dot(points_[c].offset);
}

template <typename S, int Dim>
Vec<S, Dim> QuasiStaticSolver<S, Dim>::PointAt(std::size_t c,
                                               const std::vector<Vec<S, Dim>>& x) const {
  const std::size_t p = points_[c].particle;
  Vec<S, Dim> phi = x[p];
  for (std::uint32_t s = slot_begin_[p]; s < slot_begin_[p + 1]; ++s)
    phi += (slot_weight_[s] * points_[c].offset).cwiseProduct(x[slot_particle_[s]]);
  return phi;
}

// Penalty dies: a contact point above the top die (z = the trial plane) or below the bottom one
// (z = 0) feels N = k g against its penetration g, spread over its particle's stencil by
// dphi_z/dx_s(z); the die loads are the sums of N, normal_top_ and normal_bottom_ each
// particle's share.
//
// Most points belong to particles inside the billet and cannot touch a die: a point lies within
// |(F o)_z| <= sum_b |F(z, b)| |o_b| of its particle (phi = x_p + F_p o, F_p the particle's
// trial deformation gradient, the same sum over its stencil as phi's), so a point whose particle
// is farther than that from its die, plus one spacing for rounding, has no gap to compute: its
// normal force is 0, as its gap would give. The same forces bit for bit, at a fraction of the
// stencil sums.
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::AddPenaltyContact() {
  constexpr int z = Dim - 1;
  using std::abs;
  load_top_trial_ = S(0);
  load_bottom_trial_ = S(0);
  std::fill(normal_top_.begin(), normal_top_.end(), S(0));
  std::fill(normal_bottom_.begin(), normal_bottom_.end(), S(0));
  const auto out_of_reach = [&](const ContactPoint& cp) {
    const Mat3<S>& F = trial_F_[cp.particle];
    S reach = model_.spacing;  // m, the rounding margin
    for (int b = 0; b < Dim; ++b)
      reach += abs(F(z, b)) * abs(cp.offset[b]);
    const S centre = trial_x_[cp.particle][z];
    return cp.sign > S(0) ? centre + reach < trial_plane_ : centre - reach > S(0);
  };
  for (std::size_t c = 0; c < points_.size(); ++c) {
    const ContactPoint& cp = points_[c];
    if (out_of_reach(cp)) {
      point_normal_[c] = S(0);
      continue;
    }
    const S phi = PointAt(c, trial_x_)[z];
    const S gap = cp.sign > S(0) ? phi - trial_plane_ : -phi;
    point_normal_[c] = gap > S(0) ? cp.stiffness * gap : S(0);
    if (point_normal_[c] == S(0)) continue;
    const S normal = point_normal_[c];
    (cp.sign > S(0) ? normal_top_ : normal_bottom_)[cp.particle] += normal;
    (cp.sign > S(0) ? load_top_trial_ : load_bottom_trial_) += normal;
    for (std::uint32_t s = slot_begin_[cp.particle]; s < slot_begin_[cp.particle + 1]; ++s) {
      residual_[static_cast<Eigen::Index>(slot_particle_[s]) * Dim + z] -=
          cp.sign * normal * PointWeight(c, s, z);
    }
  }
}

// Coulomb friction on each contact point that touches, integrated like plasticity (AddFriction):
// the trial force t_n + k (phi_t - phi_t,n) of the tangential spring is returned to mu N when it
// exceeds it; the point feels -t, spread over the stencil by dphi(a)/dx_s(a).
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::AddPointFriction(const State<S, Dim>& state) {
  constexpr int z = Dim - 1;
  for (std::size_t c = 0; c < points_.size(); ++c) {
    Vec<S, Dim>& t = trial_point_friction_[c];
    t.setZero();
    point_slipping_[c] = 0;
    if (friction_ == S(0) || point_normal_[c] == S(0)) continue;
    const ContactPoint& cp = points_[c];
    Vec<S, Dim> slip = PointAt(c, trial_x_) - PointAt(c, state.x);
    slip[z] = S(0);
    t = point_friction_[c] + cp.friction_stiffness * slip;
    const S limit = friction_ * point_normal_[c], magnitude = t.norm();
    if (magnitude > limit) {
      t *= limit / magnitude;
      point_slipping_[c] = 1;
    }
    for (std::uint32_t s = slot_begin_[cp.particle]; s < slot_begin_[cp.particle + 1]; ++s) {
      const auto k = static_cast<Eigen::Index>(slot_particle_[s]) * Dim;
      for (int a = 0; a < z; ++a)
        residual_[k + a] -= t[a] * PointWeight(c, s, a);
    }
  }
}

template <typename S, int Dim>
S QuasiStaticSolver<S, Dim>::ResidualNorm() const {
  return residual_.template lpNorm<Eigen::Infinity>();
}

// ---- tangent ----

template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::AssembleTangent(const State<S, Dim>& state, S dt) {
  const double start = Now();
  std::fill(matrix_.valuePtr(), matrix_.valuePtr() + matrix_.nonZeros(), 0.0);
  const auto& m = model_;
  const int components = axisymmetric_ ? Dim * Dim + 1 : Dim * Dim;
  const S h = config_.tangent_perturbation;
  // Material tangent dP/dF by forward differences of the return mapping, symmetrised; each
  // perturbed return is one Newton step from the trial return's root (second order in h).
  for (std::size_t p = 0; p < m.size(); ++p) {
    Tangent& A = tangent_[p];
    A.setZero();
    for (int c = 0; c < components; ++c) {
      Mat3<S> F = trial_F_[p];
      const int a = c < Dim * Dim ? c / Dim : 2, b = c < Dim * Dim ? c % Dim : 2;
      F(a, b) += h;
      Mat3<S> P;
      StressNearTrial(state, p, F, dt, P);
      for (int r = 0; r < components; ++r) {
        const int ra = r < Dim * Dim ? r / Dim : 2, rb = r < Dim * Dim ? r % Dim : 2;
        A(r, c) = (P(ra, rb) - trial_P_[p](ra, rb)) / h;
      }
    }
    A = (S(0.5) * m.volume[p]) * (A + A.transpose()).eval();
  }
  AddStressTangent();
  if (hourglass_stiffness_ != S(0)) AddHourglassTangent();
  if (penalty_) {
    AddPenaltyTangent(state);
  } else if (friction_ != S(0)) {
    AddFrictionTangent(state);
  }
  ApplyPlaneConstraint();
  timers_.tangent += Now() - start;
  ++timers_.tangents;
}

// K = sum_p B_p^T A_p B_p, B_p = dF_p/dx: column (slot s, a) of B_p holds W_s(a, b) at F(a, b),
// plus 1/R at F_tt for the particle's own radial dof; the plane column T(b) at F(z, b). Written
// into the particle's ring block (rows of every ring particle that is in the stencil), lower
// triangle dropped by the maps.
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::AddStressTangent() {
  const auto& m = model_;
  constexpr int z = Dim - 1;
  const int hoop = Dim * Dim;
  double* values = matrix_.valuePtr();
  for (std::size_t p = 0; p < m.size(); ++p) {
    const Tangent& A = tangent_[p];
    const std::uint32_t s0 = slot_begin_[p], s1 = slot_begin_[p + 1];
    // AB(:, column) for each stencil dof, then K(row, column) = B(:, row) . AB(:, column).
    auto column_of = [&](std::uint32_t s, int a, Comp& out) {
      out = A.col(Component<Dim>(a, 0)) * slot_weight_[s](a, 0);
      for (int b = 1; b < Dim; ++b)
        out += A.col(Component<Dim>(a, b)) * slot_weight_[s](a, b);
      if (axisymmetric_ && s == s0 && a == 0) out += A.col(hoop) / m.position[p][0];
    };
    auto row_dot = [&](std::uint32_t s, int a, const Comp& ab) {
      S v = S(0);
      for (int b = 0; b < Dim; ++b)
        v += slot_weight_[s](a, b) * ab[Component<Dim>(a, b)];
      if (axisymmetric_ && s == s0 && a == 0) v += ab[hoop] / m.position[p][0];
      return v;
    };
    const bool has_plane = plane_weight_[p] != Vec<S, Dim>::Zero();
    Comp plane_ab = Comp::Zero();
    if (has_plane) {
      for (int b = 0; b < Dim; ++b)
        plane_ab += A.col(Component<Dim>(z, b)) * plane_weight_[p][b];
    }
    const std::int32_t* map = stress_map_.data() + stress_map_begin_[p];
    const auto width = static_cast<std::size_t>(Dim) * (s1 - s0);
    for (std::uint32_t sc = s0; sc < s1; ++sc) {
      const int pc = slot_particle_[sc];
      for (int c = 0; c < Dim; ++c) {
        Comp ab;
        column_of(sc, c, ab);
        const std::size_t column =
            static_cast<std::size_t>(sc - s0) * Dim + static_cast<std::size_t>(c);
        for (std::uint32_t sr = s0; sr < s1; ++sr) {
          for (int a = 0; a < Dim; ++a) {
            const std::size_t row =
                static_cast<std::size_t>(sr - s0) * Dim + static_cast<std::size_t>(a);
            const std::int32_t e = map[row * width + column];
            if (e >= 0) values[e] += row_dot(sr, a, ab);  // the upper triangle only
          }
        }
        if (has_plane) {
          // Plane row against this dof: T . AB(z-block).
          S v = S(0);
          for (int b = 0; b < Dim; ++b)
            v += plane_weight_[p][b] * ab[Component<Dim>(z, b)];
          const int e =
              plane_entry_[static_cast<std::size_t>(pc) * Dim + static_cast<std::size_t>(c)];
          if (e >= 0) values[e] += v;
        }
      }
    }
    if (has_plane) {
      S v = S(0);
      for (int b = 0; b < Dim; ++b)
        v += plane_weight_[p][b] * plane_ab[Component<Dim>(z, b)];
      values[diagonal_[static_cast<std::size_t>(dofs_ - 1)]] += v;
    }
  }
}

// The value index of (row, col) of the permuted matrix in its upper triangle (the two are
// swapped if need be), or -1 when the pattern has no such entry.
template <typename S, int Dim>
int QuasiStaticSolver<S, Dim>::EntryOf(int row, int col) const {
  if (row > col) std::swap(row, col);
  const int* begin = matrix_.innerIndexPtr() + matrix_.outerIndexPtr()[col];
  const int* end = matrix_.innerIndexPtr() + matrix_.outerIndexPtr()[col + 1];
  const int* it = std::lower_bound(begin, end, row);
  return it != end && *it == row ? static_cast<int>(it - matrix_.innerIndexPtr()) : -1;
}

// The exact derivative of the hourglass forces, symmetrised: H = -df_hg/dx, and 1/2 (H + H^T)
// goes into the upper triangle. For pair q = (i, j) with reverse r, y = y_q, s = d_q + d_r:
//   -df_i = kappa w [ y (x) (dd_q + dd_r) + s dy ],
//   dd_q = g_q . dy_q + G_q : dF_i,  g_q = (e - y - 2 d y) / |y|^2,  G_q(a, b) = y_a X_b / |y|^2,
// with dy_q = -dx_i + sign .* dx_j + offset dz_top, and dd_r likewise with F_j and y_r.
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::AddHourglassTangent() {
  const auto& m = model_;
  constexpr int z = Dim - 1;
  // Per pair: d and its gradient in y.
  for (std::size_t i = 0; i < m.size(); ++i) {
    const Mat<S, Dim> Fi = trial_F_[i].template topLeftCorner<Dim, Dim>();
    for (std::uint32_t q = m.pair_begin[i]; q < m.pair_begin[i + 1]; ++q) {
      const Vec<S, Dim> y = PairVector(q, trial_x_, trial_plane_);
      const S r2 = y.squaredNorm();
      const Vec<S, Dim> e = Fi * m.pair_dX[q] - y;
      const S d = e.dot(y) / r2;
      pair_error_[q] = d;
      pair_gy_[q] = (e - y - (S(2) * d) * y) / r2;
    }
  }
  double* values = matrix_.valuePtr();
  for (std::size_t i = 0; i < m.size(); ++i) {
    const std::uint32_t ring = ring_begin_[i + 1] - ring_begin_[i];
    const Eigen::Index plane_col = Dim * static_cast<Eigen::Index>(ring);
    auto local = local_.leftCols(plane_col + 1);
    local.setZero();
    // M(alpha, a, b) = sum_q kappa w y_alpha G_q(a, b): the F_i dependence, applied once.
    std::array<Mat<S, Dim>, Dim> M{};
    for (auto& mm : M)
      mm.setZero();
    const auto self = static_cast<Eigen::Index>(self_ring_[slot_begin_[i]]) * Dim;
    for (std::uint32_t q = m.pair_begin[i]; q < m.pair_begin[i + 1]; ++q) {
      const std::uint32_t r = m.pair_reverse[q];
      const auto j = static_cast<std::size_t>(m.pair_j[q]);
      const Vec<S, Dim> y = PairVector(q, trial_x_, trial_plane_);
      const Vec<S, Dim> yr = PairVector(r, trial_x_, trial_plane_);
      const S kw = hourglass_stiffness_ * m.pair_hourglass_weight[q];
      const S s = pair_error_[q] + pair_error_[r];
      const Vec<S, Dim>& gq = pair_gy_[q];
      const Vec<S, Dim>& gr = pair_gy_[r];
      const Vec<S, Dim>& sign = m.pair_sign[q];
      const Vec<S, Dim> sign_r = m.pair_sign[r];
      const auto jcol =
          static_cast<Eigen::Index>(self_ring_[static_cast<std::size_t>(pair_slot_of_j_[q])]) * Dim;
      // Row vector ds over the ring's columns, added as kw y (x) ds.
      Vec<S, Dim> ds_i = -gq + sign_r.cwiseProduct(gr);
      Vec<S, Dim> ds_j = sign.cwiseProduct(gq) - gr;
      const S ds_plane = gq.dot(m.pair_offset_unit[q]) + gr.dot(m.pair_offset_unit[r]);
      for (int alpha = 0; alpha < Dim; ++alpha) {
        const S ky = kw * y[alpha];
        for (int c = 0; c < Dim; ++c) {
          local(alpha, self + c) += ky * ds_i[c];
          local(alpha, jcol + c) += ky * ds_j[c];
        }
        local(alpha, plane_col) += ky * ds_plane;
        // s dy.
        local(alpha, self + alpha) -= kw * s;
        local(alpha, jcol + alpha) += kw * s * sign[alpha];
        local(alpha, plane_col) += kw * s * m.pair_offset_unit[q][alpha];
        M[static_cast<std::size_t>(alpha)] +=
            (ky / y.squaredNorm()) * (y * m.pair_dX[q].transpose());
      }
      // The F_j dependence of d_r: G_r(a, b) = y_r,a X_r,b / |y_r|^2 over j's stencil.
      const Mat<S, Dim> Gr = (yr * m.pair_dX[r].transpose()) / yr.squaredNorm();
      std::uint32_t k = pair_ring_begin_[q];
      for (std::uint32_t sj = slot_begin_[j]; sj < slot_begin_[j + 1]; ++sj, ++k) {
        const Mat<S, Dim>& W = slot_weight_[sj];
        const auto col = static_cast<Eigen::Index>(pair_ring_[k]) * Dim;
        for (int c = 0; c < Dim; ++c) {
          const S g = Gr.row(c).dot(W.row(c));
          for (int alpha = 0; alpha < Dim; ++alpha)
            local(alpha, col + c) += kw * y[alpha] * g;
        }
      }
      if (plane_weight_[j] != Vec<S, Dim>::Zero()) {
        const S g = Gr.row(z).dot(plane_weight_[j].transpose());
        for (int alpha = 0; alpha < Dim; ++alpha)
          local(alpha, plane_col) += kw * y[alpha] * g;
      }
    }
    // The F_i dependence through M, over i's own stencil and the plane.
    for (std::uint32_t si = slot_begin_[i]; si < slot_begin_[i + 1]; ++si) {
      const Mat<S, Dim>& W = slot_weight_[si];
      const auto col = static_cast<Eigen::Index>(self_ring_[si]) * Dim;
      for (int alpha = 0; alpha < Dim; ++alpha) {
        for (int c = 0; c < Dim; ++c)
          local(alpha, col + c) += M[static_cast<std::size_t>(alpha)].row(c).dot(W.row(c));
      }
    }
    if (plane_weight_[i] != Vec<S, Dim>::Zero()) {
      for (int alpha = 0; alpha < Dim; ++alpha)
        local(alpha, plane_col) +=
            M[static_cast<std::size_t>(alpha)].row(z).dot(plane_weight_[i].transpose());
    }
    // Scatter 1/2 (H + H^T) into the upper triangle.
    const std::int32_t* map = ring_map_.data() + ring_map_begin_[i];
    for (int alpha = 0; alpha < Dim; ++alpha) {
      for (Eigen::Index c = 0; c <= plane_col; ++c) {
        const std::int32_t e = map[static_cast<Eigen::Index>(alpha) * (plane_col + 1) + c];
        if (e < 0) continue;
        const bool diagonal = c < plane_col && c == self + alpha;
        values[e] += diagonal ? local(alpha, c) : S(0.5) * local(alpha, c);
      }
    }
  }
}

// Friction with its normal force held: k I on the tangential dofs while sticking; sliding,
// k mu N / |t_trial| (I - n n^T) (zero with one tangential direction).
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::AddFrictionTangent(const State<S, Dim>& state) {
  constexpr int z = Dim - 1;
  double* values = matrix_.valuePtr();
  for (std::size_t i = 0; i < model_.size(); ++i) {
    if (friction_normal_[i] == S(0)) continue;
    Vec<S, Dim> n = Vec<S, Dim>::Zero();
    S k = friction_stiffness_[i];
    if (slipping_[i]) {
      Vec<S, Dim> du = trial_x_[i] - state.x[i];
      du[z] = S(0);
      const Vec<S, Dim> t_trial = friction_force_[i] + friction_stiffness_[i] * du;
      k *= friction_ * friction_normal_[i] / t_trial.norm();
      n = t_trial.normalized();
    }
    for (int a = 0; a < z; ++a) {
      for (int b = 0; b < z; ++b) {
        const S v = (a == b ? k : S(0)) - (slipping_[i] ? k * n[a] * n[b] : S(0));
        const int r = permuted_[i * Dim + static_cast<std::size_t>(a)];
        const int c = permuted_[i * Dim + static_cast<std::size_t>(b)];
        if (r <= c) values[EntryOf(r, c)] += v;
      }
    }
  }
}

// Adds w(a, b) c_r(a) c_c(b) for every pair of dofs (stencil slot r, a), (slot c, b) of contact
// point c's particle, c_s(a) = dphi(a)/dx_s(a). The term is symmetric: the upper triangle gets it
// once (the map drops the lower one).
template <typename S, int Dim>
template <typename Weight>
void QuasiStaticSolver<S, Dim>::AddPointTangent(std::size_t c, Weight&& w) {
  double* values = matrix_.valuePtr();
  const std::size_t p = points_[c].particle;
  const std::uint32_t s0 = slot_begin_[p], s1 = slot_begin_[p + 1];
  const std::int32_t* map = stress_map_.data() + stress_map_begin_[p];
  const auto width = static_cast<std::size_t>(Dim) * (s1 - s0);
  for (std::uint32_t sr = s0; sr < s1; ++sr) {
    for (int a = 0; a < Dim; ++a) {
      const std::size_t row = static_cast<std::size_t>(sr - s0) * Dim + static_cast<std::size_t>(a);
      for (std::uint32_t sc = s0; sc < s1; ++sc) {
        for (int b = 0; b < Dim; ++b) {
          const S weight = w(a, b);
          if (weight == S(0)) continue;
          const std::size_t col =
              static_cast<std::size_t>(sc - s0) * Dim + static_cast<std::size_t>(b);
          const std::int32_t e = map[row * width + col];
          if (e >= 0) values[e] += weight * PointWeight(c, sr, a) * PointWeight(c, sc, b);
        }
      }
    }
  }
}

// Penalty dies: k on the normal direction of each contact point that touches; friction with its
// normal force held, k_t on the tangential directions while sticking, sliding k_t mu N / |t_trial|
// (I - n n^T) (zero with one tangential direction).
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::AddPenaltyTangent(const State<S, Dim>& state) {
  constexpr int z = Dim - 1;
  for (std::size_t c = 0; c < points_.size(); ++c) {
    if (point_normal_[c] == S(0)) continue;
    const ContactPoint& cp = points_[c];
    AddPointTangent(c, [&](int a, int b) { return a == z && b == z ? cp.stiffness : S(0); });
    if (friction_ == S(0)) continue;
    S kt = cp.friction_stiffness;
    Vec<S, Dim> n = Vec<S, Dim>::Zero();
    const bool slipping = point_slipping_[c] != 0;
    if (slipping) {
      Vec<S, Dim> slip = PointAt(c, trial_x_) - PointAt(c, state.x);
      slip[z] = S(0);
      const Vec<S, Dim> t_trial = point_friction_[c] + cp.friction_stiffness * slip;
      kt *= friction_ * point_normal_[c] / t_trial.norm();
      n = t_trial.normalized();
    }
    AddPointTangent(c, [&](int a, int b) {
      if (a == z || b == z) return S(0);
      return (a == b ? kt : S(0)) - (slipping ? kt * n[a] * n[b] : S(0));
    });
  }
}

// A die that pushes fixes the plane: its row and column become the identity.
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::ApplyPlaneConstraint() {
  if (plane_free_) return;
  double* values = matrix_.valuePtr();
  // plane_entry_ holds every off-diagonal entry of the plane, whichever side of it the
  // permuted order puts the plane.
  for (const std::int32_t e : plane_entry_) {
    if (e >= 0) values[e] = 0.0;
  }
  values[diagonal_[static_cast<std::size_t>(dofs_ - 1)]] = 1.0;
}

// ---- Newton ----

template <typename S, int Dim>
S QuasiStaticSolver<S, Dim>::Slope() const {
  return -direction_.dot(residual_);
}

template <typename S, int Dim>
bool QuasiStaticSolver<S, Dim>::Factorise(IncrementReport& report) {
  const double start = Now();
  const bool ok = ldlt_.Factorise(matrix_);
  timers_.factorise += Now() - start;
  ++report.tangents;
  factor_valid_ = ok;
  tangent_age_ = 0;
  if (!ok) report.status = IncrementStatus::kSingularTangent;
  return ok;
}

// d = K^-1 r in the dof order, through the permuted factor.
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::SolveDirection() {
  const double start = Now();
  for (int d = 0; d < dofs_; ++d)
    solve_work_[permuted_[static_cast<std::size_t>(d)]] = residual_[d];
  ldlt_.SolveInPlace(solve_work_);
  for (int d = 0; d < dofs_; ++d)
    direction_[d] = solve_work_[permuted_[static_cast<std::size_t>(d)]];
  if (!plane_free_) direction_[dofs_ - 1] = 0;
  timers_.solve += Now() - start;
  ++timers_.solves;
}

template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::SetTrial(S step) {
  const std::size_t n = model_.size();
  for (std::size_t i = 0; i < n; ++i)
    trial_x_[i] =
        start_x_[i] + step * direction_.template segment<Dim>(static_cast<Eigen::Index>(i) * Dim);
  trial_plane_ = start_plane_ + step * direction_[dofs_ - 1];
}

template <typename S, int Dim>
S QuasiStaticSolver<S, Dim>::Tolerance() const {
  return config_.residual_tolerance * std::max(std::abs(load_top_trial_), load_floor_) /
         S(face_particles_);
}

// Newton with line search from the current trial point. Returns converged or the failure.
template <typename S, int Dim>
IncrementStatus QuasiStaticSolver<S, Dim>::Equilibrate(const State<S, Dim>& state, S dt,
                                                       IncrementReport& report) {
  if (!EvaluateResidual(state, dt, report)) return report.status;
  S norm = ResidualNorm();
  report.first_residual = norm;
  bool refresh = !factor_valid_;
  for (int it = 0; it < config_.max_iterations; ++it) {
    report.residual = norm;
    report.tolerance = Tolerance();
    if (norm <= report.tolerance) return IncrementStatus::kConverged;
    ++report.iterations;
    bool fresh = false;
    if (refresh) {
      AssembleTangent(state, dt);
      if (!Factorise(report)) return report.status;
      refresh = false;
      fresh = true;
    }
    SolveDirection();
    for (std::size_t i = 0; i < model_.size(); ++i)
      start_x_[i] = trial_x_[i];
    start_plane_ = trial_plane_;
    const S slope0 = Slope();
    if (!(slope0 < S(0)) && !fresh) {
      refresh = true;  // not a descent direction of the potential: the kept tangent is stale
      continue;
    }
    // Line search on the potential's slope phi'(a) = -d . r(x + a d): the full step when it
    // has fallen to half, otherwise the secant (Illinois) root of phi' in [0, 1].
    S a = S(1), a_lo = S(0), slope_lo = slope0, a_hi = S(-1), slope_hi = S(0);
    bool accepted = false;
    for (int trial = 0; trial < 8; ++trial) {
      SetTrial(a);
      IncrementReport scratch = report;
      if (!EvaluateResidual(state, dt, scratch)) {
        report.residuals = scratch.residuals;
        a *= S(0.5);  // det F or the return mapping failed this far along: shorter
        continue;
      }
      report.residuals = scratch.residuals;
      const S slope = Slope();
      if (std::abs(slope) <= S(0.5) * std::abs(slope0) || (trial == 0 && slope < S(0)) ||
          trial == 7) {
        accepted = true;
        break;
      }
      if (slope > S(0)) {
        a_hi = a;
        slope_hi = slope;
      } else {
        a_lo = a;
        slope_lo = slope;
      }
      if (a_hi < S(0)) {
        a = std::min(S(4), S(2) * a);
        continue;
      }
      a = a_lo - slope_lo * (a_hi - a_lo) / (slope_hi - slope_lo);
      a = std::clamp(a, a_lo + S(0.05) * (a_hi - a_lo), a_hi - S(0.05) * (a_hi - a_lo));
    }
    if (!accepted) {
      report.status = IncrementStatus::kLineSearchFailed;
      return report.status;
    }
    const S next = ResidualNorm();
    ++tangent_age_;
    // A kept tangent that converges slowly, is old, or has had half the iterations: rebuild.
    if (next > config_.tangent_refresh_ratio * norm || tangent_age_ >= config_.tangent_max_age ||
        it + 1 == config_.max_iterations / 2) {
      refresh = true;
    }
    norm = next;
  }
  report.residual = norm;
  report.tolerance = Tolerance();
  return norm <= report.tolerance ? IncrementStatus::kConverged : IncrementStatus::kNotConverged;
}

// The first guess: the positions as a quadratic in the plane's travel through the last three
// committed states, extrapolated to this increment's die travel s (Newton's divided differences:
// x = x_n + f1 s + f2 s (s + a), f1 = dx_n / a, f2 = (dx_n / a - dx_n-1 / b) / (a + b), a and b
// the last two increments' travel) while the die closes and has pushed in the last two
// increments; otherwise the last increment's displacement scaled to s (on retraction the billet
// unloads and lets go, a kink that a quadratic overshoots); for the first, homogeneous upsetting
// (u_z = eps z, u_r = -eps r / 2). The second order starts Newton several times nearer
// equilibrium and saves a fifth to a third of the iterations (issue 12).
template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::Predict(const State<S, Dim>& state, S die, S top_plane) {
  constexpr int z = Dim - 1;
  const S travel = (plane_free_ ? top_plane : die) - top_plane;
  const std::size_t n = model_.size();
  const S last = last_dplane_, previous = previous_dplane_;
  if (config_.predictor_order == 2 && !plane_free_ && pushes_in_row_ >= 2 && travel < S(0) &&
      last < S(0) && previous < S(0)) {
    const S curvature = travel * (travel + last) / (last + previous);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec<S, Dim> f1 = last_dx_[i] / last;
      trial_x_[i] = state.x[i] + travel * f1 + curvature * (f1 - previous_dx_[i] / previous);
    }
  } else if (has_last_ && last != S(0) && !plane_free_) {
    const S ratio = travel / last;
    for (std::size_t i = 0; i < n; ++i)
      trial_x_[i] = state.x[i] + ratio * last_dx_[i];
  } else {
    const S strain = travel / top_plane;
    for (std::size_t i = 0; i < n; ++i) {
      trial_x_[i] = state.x[i];
      if (!plane_free_) {
        trial_x_[i][z] += strain * state.x[i][z];
        for (int a = 0; a < z; ++a)
          trial_x_[i][a] -= S(0.5) * strain * state.x[i][a];
      }
    }
  }
  trial_plane_ = plane_free_ ? top_plane : die;
}

template <typename S, int Dim>
IncrementReport QuasiStaticSolver<S, Dim>::Increment(State<S, Dim>& state, S dt, S die,
                                                     S& top_plane) {
  IncrementReport report;
  // The die lets go when it is above the billet's free plane; otherwise it pushes.
  if (plane_free_ && die <= top_plane) plane_free_ = false;
  ComputeYieldStresses(state);
  for (int attempt = 0; attempt < 3; ++attempt) {
    Predict(state, die, top_plane);
    report.status = Equilibrate(state, dt, report);
    if (report.status != IncrementStatus::kConverged) {
      factor_valid_ = false;  // the retry (a cut-back) starts from a fresh tangent
      return report;
    }
    // Unilateral: a plane held at the die that pulls lets go; a free plane above the die is
    // caught by it.
    if (!plane_free_ && load_top_trial_ < S(0)) {
      plane_free_ = true;
      factor_valid_ = false;
      continue;
    }
    if (plane_free_ && trial_plane_ > die) {
      plane_free_ = false;
      factor_valid_ = false;
      continue;
    }
    break;
  }
  Commit(state, dt, top_plane);
  report.top_released = plane_free_;
  return report;
}

template <typename S, int Dim>
void QuasiStaticSolver<S, Dim>::Commit(State<S, Dim>& state, S dt, S& top_plane) {
  constexpr int z = Dim - 1;
  const auto& m = model_;
  const std::size_t n = m.size();
  for (std::size_t i = 0; i < n; ++i) {
    previous_dx_[i] = last_dx_[i];
    last_dx_[i] = trial_x_[i] - state.x[i];
    state.v[i] = last_dx_[i] / dt;
    state.x[i] = trial_x_[i];
    state.work_density[i] +=
        S(0.5) * (state.P[i] + trial_P_[i]).cwiseProduct(trial_F_[i] - state.F[i]).sum();
    state.F[i] = trial_F_[i];
    state.P[i] = trial_P_[i];
    state.plastic[i] = trial_plastic_[i];
    state.plastic_work[i] += trial_dissipation_[i];
    state.heat_source[i] = material_.taylor_quinney * trial_dissipation_[i] / dt;
    state.f[i] = residual_.template segment<Dim>(static_cast<Eigen::Index>(i) * Dim);
    friction_force_[i] = trial_friction_force_[i];
  }
  previous_dplane_ = last_dplane_;
  last_dplane_ = trial_plane_ - top_plane;
  pushes_in_row_ = plane_free_ || last_dplane_ == S(0) ? 0 : pushes_in_row_ + 1;
  has_last_ = true;
  top_plane = trial_plane_;
  state.time += dt;
  ++state.steps;
  load_top_ = load_top_trial_;
  load_bottom_ = load_bottom_trial_;
  // Contact radius: the largest radius of a particle in the first layer that the top plane
  // presses (as the explicit model reports it, die_contact.hpp), or of a face point the top
  // penalty die presses.
  const S layer = m.spacing * top_plane / die_gap_;
  contact_radius_ = S(0);
  for (std::size_t c = 0; c < points_.size(); ++c) {
    point_friction_[c] = trial_point_friction_[c];
    if (points_[c].sign < S(0) || point_normal_[c] == S(0)) continue;
    Vec<S, Dim> radial = PointAt(c, state.x);
    radial[z] = S(0);
    contact_radius_ = std::max(contact_radius_, radial.norm());
  }
  for (std::size_t i = 0; i < n && !penalty_; ++i) {
    if (normal_top_[i] > S(0) && state.x[i][z] > top_plane - layer) {
      Vec<S, Dim> radial = state.x[i];
      radial[z] = S(0);
      contact_radius_ = std::max(contact_radius_, radial.norm());
    }
  }
}

template class QuasiStaticSolver<double, 2>;
template class QuasiStaticSolver<double, 3>;

}  // namespace forgetwin::solver
