#include "solver/heat/thermal.hpp"

// FORGETWIN_WITHOUT_SUNDIALS builds this file without CVODE, for the bit-identity probes that
// are cross-compiled where no SUNDIALS is installed (tests/replay/CMakeLists.txt): only the
// explicit path is there, and a configuration that may take the CVODE path is refused at
// construction. The library (solver/CMakeLists.txt) always has CVODE.
#ifndef FORGETWIN_WITHOUT_SUNDIALS
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#endif

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace forgetwin::solver {
namespace {

std::string Format(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

void Require(bool ok, const char* what, double value, const char* expected) {
  if (!ok) {
    throw std::invalid_argument(std::string("thermal: ") + what + " = " + Format(value) +
                                "; expected " + expected);
  }
}

#ifndef FORGETWIN_WITHOUT_SUNDIALS
void RequireCvode(int flag, const char* call) {
  if (flag < 0) {
    throw std::runtime_error(std::string("thermal: CVODE set-up failed: ") + call + " returned " +
                             std::to_string(flag));
  }
}
#endif

// Fourth moments of the ideal lattice neighbourhood, per unit volume of particle i:
//   m4 = sum_j m_j |W'(r)| r e_x^4,  m22 = sum_j m_j |W'(r)| r e_x^2 e_y^2  [-],
// over the lattice offsets within the support (the interior neighbourhood of every lattice
// particle, and of particles next to symmetry planes thanks to the images). `measure` is the
// cell measure m_j (dx^Dim, or scaled as MakeCylinder3D does to match the body's volume).
template <typename S, int Dim>
std::array<S, 2> LatticeMoments(KernelType type, S h, S dx, S measure) {
  const S support = KernelSupportFactor<S>() * h;
  const int reach = static_cast<int>(std::ceil(support / dx));
  const int reach_z = Dim == 3 ? reach : 0;
  S m4 = S(0), m22 = S(0);
  for (int c = -reach_z; c <= reach_z; ++c) {
    for (int b = -reach; b <= reach; ++b) {
      for (int a = -reach; a <= reach; ++a) {
        const S x = S(a) * dx, y = S(b) * dx, z = S(c) * dx;
        const S r = std::sqrt(x * x + y * y + z * z);
        if (r == S(0) || r >= support) continue;
        const S f = measure * -KernelDwDr<S, Dim>(type, r, h) / r;  // |W'| / r, per unit volume
        m4 += f * x * x * x * x / (r * r);
        m22 += f * x * x * y * y / (r * r);
      }
    }
  }
  return {m4, m22};
}

// Lattice faces of each particle: bit Face(a, +-) is set in `free` when no particle nor image
// sits one spacing away along +-e_a, in `plane` when only a mirror image does.
template <typename S, int Dim>
void LatticeFaces(const ReferenceModel<S, Dim>& model, std::vector<std::uint8_t>& free,
                  std::vector<std::uint8_t>& plane) {
  const S dx = model.spacing;
  free.assign(model.size(), 0);
  plane.assign(model.size(), 0);
  for (std::size_t i = 0; i < model.size(); ++i) {
    for (int a = 0; a < Dim; ++a) {
      for (const bool positive : {true, false}) {
        Vec<S, Dim> step = Vec<S, Dim>::Zero();
        step[a] = positive ? dx : -dx;
        int found = -1;  // the pair one lattice step away in this direction, if any
        for (std::uint32_t p = model.pair_begin[i]; p < model.pair_begin[i + 1] && found < 0; ++p) {
          if ((model.pair_dX[p] - step).cwiseAbs().maxCoeff() < S(1e-3) * dx) {
            found = static_cast<int>(p);
          }
        }
        const auto bit = static_cast<std::uint8_t>(1u << (2 * a + (positive ? 0 : 1)));
        if (found < 0) {
          free[i] |= bit;
        } else if ((model.pair_sign[static_cast<std::size_t>(found)].array() < S(0)).any()) {
          plane[i] |= bit;
        }
      }
    }
  }
}

// Norm of a gradient weight in the metric of K: sqrt(g . K g).
template <typename R, int Dim>
R KNorm(const Vec<R, Dim>& g, const Mat<R, Dim>& k) {
  return std::sqrt(std::max(R(0), g.dot(k * g)));
}

}  // namespace

const char* ToString(ThermalStatus status) {
  switch (status) {
    case ThermalStatus::kOk:
      return "ok";
    case ThermalStatus::kBadInput:
      return "array size differs from the particle count, or dt < 0";
    case ThermalStatus::kNonFinite:
      return "non-finite temperature, source or F, or det F <= 0";
    case ThermalStatus::kTemperatureOutOfRange:
      return "temperature outside the material's range";
    case ThermalStatus::kCvodeFailure:
      return "CVODE failed";
  }
  return "unknown";
}

// ---- SUNDIALS objects and callbacks ----

#ifdef FORGETWIN_WITHOUT_SUNDIALS
template <typename S, int Dim>
struct HeatConduction<S, Dim>::Cvode {
  std::vector<double> state;  // never read: the constructor refuses every path to CVODE
};
#else
template <typename S, int Dim>
struct HeatConduction<S, Dim>::Cvode {
  SUNContext context = nullptr;
  void* memory = nullptr;
  N_Vector y = nullptr;  // wraps `state`
  SUNLinearSolver linear_solver = nullptr;
  std::vector<double> state;  // CVODE's input and output temperatures [K]
  int last_error = 0;         // last error code CVODE reported through the handler

  ~Cvode() {
    if (memory != nullptr) CVodeFree(&memory);
    if (linear_solver != nullptr) SUNLinSolFree(linear_solver);
    if (y != nullptr) N_VDestroy(y);
    if (context != nullptr) SUNContext_Free(&context);
  }

  // The library reports through return values, never by printing.
  static void SilentErrors(int code, const char*, const char*, char*, void* data) {
    static_cast<Cvode*>(data)->last_error = code;
  }

  static int Rhs(sunrealtype, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<HeatConduction*>(data);
    const bool ok = self->template Rate<double>(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot),
                                                self->ws_cvode_);
    return ok ? 0 : 1;  // 1: recoverable, CVODE retries with a smaller step
  }

  // Jacobi preconditioner: P = diag(I - gamma J), J_ii = -D_i with frozen coefficients.
  static int PrecSetup(sunrealtype, N_Vector y, N_Vector, sunbooleantype jok, sunbooleantype* jcur,
                       sunrealtype gamma, void* data) {
    auto* self = static_cast<HeatConduction*>(data);
    if (!jok) {
      self->template UpdateProperties<double>(N_VGetArrayPointer(y), self->ws_cvode_);
      self->template Diagonal<double>(self->ws_cvode_, self->diagonal_.data());
    }
    *jcur = jok ? SUNFALSE : SUNTRUE;
    for (std::size_t i = 0; i < self->diagonal_.size(); ++i) {
      self->precond_[i] = 1.0 + gamma * self->diagonal_[i];
    }
    return 0;
  }

  static int PrecSolve(sunrealtype, N_Vector, N_Vector, N_Vector r, N_Vector z, sunrealtype,
                       sunrealtype, int, void* data) {
    const auto* self = static_cast<const HeatConduction*>(data);
    const double* rv = N_VGetArrayPointer(r);
    double* zv = N_VGetArrayPointer(z);
    for (std::size_t i = 0; i < self->precond_.size(); ++i)
      zv[i] = rv[i] / self->precond_[i];
    return 0;
  }
};
#endif

template <typename S, int Dim>
template <typename R>
void HeatConduction<S, Dim>::Workspace<R>::Resize(std::size_t n) {
  conductivity.assign(n, R(0));
  capacity.assign(n, R(0));
  norm_sum.assign(n, R(0));
  flux.assign(n, Vec<R, Dim>::Zero());
}

// ---- construction ----

template <typename S, int Dim>
HeatConduction<S, Dim>::HeatConduction(const ReferenceModel<S, Dim>& model,
                                       const ThermalMaterial<S>& material,
                                       const ThermalConfig<S>& config)
    : model_(model), material_(material), config_(config) {
  const auto& m = material;
  Require(model.size() > 0, "model particle count", double(model.size()), "> 0");
  Require(m.conductivity > S(0), "material conductivity", double(m.conductivity), "> 0 W/m/K");
  Require(m.specific_heat > S(0), "material specific_heat", double(m.specific_heat), "> 0 J/kg/K");
  Require(m.density > S(0), "material density", double(m.density), "> 0 kg/m^3");
  Require(m.min_temperature > S(0) && m.min_temperature < m.max_temperature,
          "material min_temperature", double(m.min_temperature), "in (0 K, max_temperature)");
  for (const S t : {m.min_temperature, m.max_temperature}) {
    Require(m.Conductivity(t) > S(0), "material conductivity at the range end [W/m/K], k(T)",
            double(m.Conductivity(t)), "> 0: check conductivity_slope and the range");
    Require(m.SpecificHeat(t) > S(0), "material specific heat at the range end [J/kg/K], c(T)",
            double(m.SpecificHeat(t)), "> 0: check specific_heat_slope and the range");
    Require(m.Density(t) > S(0), "material density at the range end [kg/m^3], rho(T)",
            double(m.Density(t)), "> 0: check density_slope and the range");
  }
  const auto& c = config;
  Require(c.safety > S(0) && c.safety <= S(1), "config safety", double(c.safety), "in (0, 1]");
  Require(c.max_explicit_substeps >= 1, "config max_explicit_substeps",
          double(c.max_explicit_substeps), ">= 1");
  Require(c.relative_tolerance > S(0), "config relative_tolerance", double(c.relative_tolerance),
          "> 0");
  Require(c.absolute_tolerance > S(0), "config absolute_tolerance", double(c.absolute_tolerance),
          "> 0 K");
  Require(c.linear_tolerance > S(0), "config linear_tolerance", double(c.linear_tolerance), "> 0");
  Require(c.max_cvode_steps >= 1, "config max_cvode_steps", double(c.max_cvode_steps), ">= 1");
  Require(c.convection_coefficient >= S(0), "config convection_coefficient",
          double(c.convection_coefficient), ">= 0 W/m^2/K");
  Require(c.contact_conductance >= S(0), "config contact_conductance",
          double(c.contact_conductance), ">= 0 W/m^2/K");
  Require(std::isfinite(c.ambient_temperature) && c.ambient_temperature > S(0),
          "config ambient_temperature", double(c.ambient_temperature), "> 0 K");
  Require(c.surface_depth_over_dx >= S(0), "config surface_depth_over_dx",
          double(c.surface_depth_over_dx), ">= 0");
  Require(c.refresh_strain >= S(0), "config refresh_strain", double(c.refresh_strain), ">= 0");

  // The lattice moment Q (Eqs. in the header): diagonal block D and off-diagonal factor m22.
  S cell = S(0);  // mean cell measure [m^Dim]; uniform on the lattices of particles.hpp
  for (const S v : model.measure)
    cell += v;
  cell /= S(model.size());
  const auto [m4, m22] =
      LatticeMoments<S, Dim>(model.kernel.type, model.smoothing_length, model.spacing, cell);
  Mat<S, Dim> d = Mat<S, Dim>::Constant(S(0.5) * m22);
  d.diagonal().setConstant(S(0.5) * m4);
  q_inverse_diag_ = d.inverse();
  q_inverse_offdiag_ = S(1) / m22;
  isotropic_factor_ = S(2) / (m4 + S(Dim - 1) * m22);

  const std::size_t n = model.size();
  pair_omega_.resize(model.pair_count());
  min_distance_ = std::numeric_limits<S>::max();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t p = model.pair_begin[i]; p < model.pair_begin[i + 1]; ++p) {
      const auto j = static_cast<std::size_t>(model.pair_j[p]);
      const S r = model.pair_dX[p].norm();
      const S dwdr = -KernelDwDr<S, Dim>(model.kernel.type, r, model.smoothing_length);
      S omega = S(0.5) * (model.volume[i] * model.measure[j] + model.volume[j] * model.measure[i]);
      if (model.geometry == Geometry::kAxisymmetric) {
        const S r_mid =
            S(0.5) * (model.position[i][0] + model.pair_sign[p][0] * model.position[j][0]);
        omega = S(2) * Pi<S>() * std::abs(r_mid) * model.measure[i] * model.measure[j];
      }
      pair_omega_[p] = omega * dwdr / (r * r * r);
      if (j != i) min_distance_ = std::min(min_distance_, r);
    }
  }
  if (!(min_distance_ < std::numeric_limits<S>::max())) min_distance_ = model.spacing;
  BuildGhosts();

  convection_area_.assign(n, S(0));
  contact_area_.assign(n, S(0));
  contact_temperature_.assign(n, config.ambient_temperature);
  convection_normal_.assign(n, Vec<S, Dim>::Zero());
  contact_normal_.assign(n, Vec<S, Dim>::Zero());
  coeff_.convection_area.assign(n, S(0));
  coeff_.convection_depth.assign(n, S(0));
  coeff_.contact_area.assign(n, S(0));
  coeff_.contact_depth.assign(n, S(0));
  coeff_.m_hat.assign(n, Mat<S, Dim>::Zero());
  coeff_.excess_hat.assign(n, Mat<S, Dim>::Zero());
  coeff_.k_hat_max.assign(n, S(0));
  coeff_.pair_b.assign(model.pair_count(), S(0));
  coeff_.pair_b_rev.assign(model.pair_count(), S(0));
  coeff_f_.assign(n, Mat3<S>::Identity());
  ws_.Resize(n);
  rate_.assign(n, S(0));
  ws_cvode_.Resize(n);
  diagonal_.assign(n, 0.0);
  precond_.assign(n, 1.0);

  cvode_ = std::make_unique<Cvode>();
  auto& cv = *cvode_;
  cv.state.assign(n, double(material.reference_temperature));
#ifdef FORGETWIN_WITHOUT_SUNDIALS
  Require(c.path == PathChoice::kExplicit, "config path (0 auto, 1 explicit, 2 cvode)",
          double(c.path),
          "1 (explicit): this build has no SUNDIALS (FORGETWIN_WITHOUT_SUNDIALS), so no CVODE");
#else
  RequireCvode(SUNContext_Create(nullptr, &cv.context), "SUNContext_Create");
  cv.y = N_VMake_Serial(static_cast<sunindextype>(n), cv.state.data(), cv.context);
  if (cv.y == nullptr) RequireCvode(-1, "N_VMake_Serial");
  cv.memory = CVodeCreate(CV_BDF, cv.context);
  if (cv.memory == nullptr) RequireCvode(-1, "CVodeCreate");
  RequireCvode(CVodeInit(cv.memory, &Cvode::Rhs, 0.0, cv.y), "CVodeInit");
  RequireCvode(
      CVodeSStolerances(cv.memory, double(c.relative_tolerance), double(c.absolute_tolerance)),
      "CVodeSStolerances");
  RequireCvode(CVodeSetUserData(cv.memory, this), "CVodeSetUserData");
  RequireCvode(CVodeSetErrHandlerFn(cv.memory, &Cvode::SilentErrors, &cv), "CVodeSetErrHandlerFn");
  cv.linear_solver = SUNLinSol_SPGMR(cv.y, SUN_PREC_LEFT, 0, cv.context);
  if (cv.linear_solver == nullptr) RequireCvode(-1, "SUNLinSol_SPGMR");
  RequireCvode(CVodeSetLinearSolver(cv.memory, cv.linear_solver, nullptr), "CVodeSetLinearSolver");
  RequireCvode(CVodeSetPreconditioner(cv.memory, &Cvode::PrecSetup, &Cvode::PrecSolve),
               "CVodeSetPreconditioner");
  RequireCvode(CVodeSetEpsLin(cv.memory, double(c.linear_tolerance)), "CVodeSetEpsLin");
  RequireCvode(CVodeSetMaxNumSteps(cv.memory, c.max_cvode_steps), "CVodeSetMaxNumSteps");
  WarmUpCvode();
#endif
}

template <typename S, int Dim>
HeatConduction<S, Dim>::~HeatConduction() = default;

// Completion at free lattice faces (header: "Free surfaces"), for a pair (i, j):
//  - tangential: i and j in the same row of a free face n of both (X_ij . n = 0). The missing
//    pair from i to the particle one row out, X_ij + dx n, is replaced by its mirror ghost
//    across the face, j itself (T_ghost = T_j): the pair gets the ghost's conductance. At edges
//    and corners every combination of the shared free faces is added (X_ij + dx n1 + dx n2).
//  - normal: i in the face row of a free face n, j one row inside (X_ij . n = -dx) without that
//    face. The pairs from one row outside to one row inside, which carry a share of the heat
//    across the first interface in the interior, are missing; the pair (i, j) gets twice the
//    conductance of the missing pair X_ij - dx n, which restores that interface's conductance
//    for a profile linear across the face (the flux of a held or cooled face).
// Both are computed from each side of the pair with the mirrored vector, so the pair weights
// stay symmetric and positive.
template <typename S, int Dim>
void HeatConduction<S, Dim>::BuildGhosts() {
  const auto& m = model_;
  std::vector<std::uint8_t> free, plane;
  LatticeFaces(m, free, plane);
  const S dx = m.spacing;
  const S support = KernelSupportFactor<S>() * m.smoothing_length;
  auto has = [&](std::size_t k, int a, bool positive) {
    return ((free[k] >> SurfaceFaces<S, Dim>::Face(a, positive)) & 1) != 0;
  };
  for (std::size_t i = 0; i < size(); ++i) {
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      const auto j = static_cast<std::size_t>(m.pair_j[p]);
      if ((free[i] == 0 && free[j] == 0) || j == i) continue;
      const Vec<S, Dim>& x = m.pair_dX[p];
      Mat<S, Dim> moment = Mat<S, Dim>::Zero();
      // Adds factor x omega' |W'| / r'^3 X' (x) X' for a ghost pair of vector X' whose midpoint
      // is X_i + mid.
      auto add = [&](const Vec<S, Dim>& ghost, const Vec<S, Dim>& mid, S factor) {
        const S r = ghost.norm();
        if (r < support)
          moment += factor * GhostWeight(i, j, ghost, mid) * ghost * ghost.transpose();
      };
      std::array<int, Dim> shared{};  // per axis: +1 / -1 if that free face is shared, else 0
      for (int a = 0; a < Dim; ++a) {
        for (const bool positive : {true, false}) {
          // The image of j has j's faces mirrored along the flipped coordinates.
          const bool partner = m.pair_sign[p][a] > S(0) ? positive : !positive;
          const S along = positive ? x[a] : -x[a];  // X_ij . n [m]
          Vec<S, Dim> n = Vec<S, Dim>::Zero();
          n[a] = positive ? S(1) : S(-1);
          if (std::abs(along) < S(1e-3) * dx && has(i, a, positive) && has(j, a, partner) &&
              shared[static_cast<std::size_t>(a)] == 0) {
            shared[static_cast<std::size_t>(a)] = positive ? 1 : -1;
          }
          if (std::abs(along + dx) < S(1e-3) * dx && has(i, a, positive) && !has(j, a, partner)) {
            add(x - dx * n, S(0.5) * (x + dx * n), S(2));  // from the ghost row to j
          }
          if (std::abs(along - dx) < S(1e-3) * dx && has(j, a, partner) && !has(i, a, positive)) {
            add(x + dx * n, S(0.5) * (x + dx * n), S(2));  // from i to the ghost row
          }
        }
      }
      for (int subset = 1; subset < (1 << Dim); ++subset) {
        Vec<S, Dim> ghost = x;
        bool valid = true;
        for (int a = 0; a < Dim; ++a) {
          if (!((subset >> a) & 1)) continue;
          valid = valid && shared[static_cast<std::size_t>(a)] != 0;
          ghost[a] += S(shared[static_cast<std::size_t>(a)]) * dx;
        }
        if (valid) add(ghost, S(0.5) * ghost, S(1));
      }
      if (moment == Mat<S, Dim>::Zero()) continue;
      ghost_pair_.push_back(p);
      ghost_owner_.push_back(static_cast<std::uint32_t>(i));
      ghost_moment_.push_back(moment);
    }
  }
}

// omega' |W'(r')| / r'^3 [m^-1] of a ghost pair of vector X' with midpoint X_i + mid: the pair
// volume weight, with the midpoint radius in axisymmetry.
template <typename S, int Dim>
S HeatConduction<S, Dim>::GhostWeight(std::size_t i, std::size_t j, const Vec<S, Dim>& ghost,
                                      const Vec<S, Dim>& mid) const {
  const auto& m = model_;
  const S r = ghost.norm();
  const S dwdr = -KernelDwDr<S, Dim>(m.kernel.type, r, m.smoothing_length);
  S omega = S(0.5) * (m.volume[i] * m.measure[j] + m.volume[j] * m.measure[i]);
  if (m.geometry == Geometry::kAxisymmetric) {
    omega = S(2) * Pi<S>() * std::abs(m.position[i][0] + mid[0]) * m.measure[i] * m.measure[j];
  }
  return omega * dwdr / (r * r * r);
}

// CVODE allocates in its first CVode() call (BUILD-NOTES); one short integration of a
// non-uniform field here (Newton, SPGMR and the preconditioner all run) makes those allocations
// at set-up, so that every Advance() is allocation-free, the first one included.
#ifdef FORGETWIN_WITHOUT_SUNDIALS
template <typename S, int Dim>
void HeatConduction<S, Dim>::WarmUpCvode() {}  // no CVODE, nothing to warm up
#else
template <typename S, int Dim>
void HeatConduction<S, Dim>::WarmUpCvode() {
  const std::size_t n = size();
  const std::vector<Mat3<S>> identity(n, Mat3<S>::Identity());
  const std::vector<S> zero(n, S(0));
  std::vector<S> t(n);
  const S t0 = std::clamp(material_.reference_temperature, material_.min_temperature,
                          material_.max_temperature);
  const S span = S(0.01) * (material_.max_temperature - material_.min_temperature);
  for (std::size_t i = 0; i < n; ++i)
    t[i] = t0 + span * S(i % 2 == 0 ? 1 : -1) * S(0.5);
  UpdateCoefficients(identity);
  source_ = zero.data();
  const double horizon = 20.0 * double(Limit(t.data()));
  for (std::size_t i = 0; i < n; ++i)
    cvode_->state[i] = double(t[i]);
  RequireCvode(CVodeReInit(cvode_->memory, 0.0, cvode_->y), "CVodeReInit (warm-up)");
  RequireCvode(CVodeSetStopTime(cvode_->memory, horizon), "CVodeSetStopTime (warm-up)");
  double reached = 0;
  RequireCvode(CVode(cvode_->memory, horizon, cvode_->y, &reached, CV_NORMAL), "CVode (warm-up)");
  source_ = nullptr;
  cvode_current_ = false;
  time_ = 0;
}
#endif

// ---- per-F coefficients ----

// M = Q^-1 K on the lattice: diag(M) = D^-1 diag(K), M_ab = K_ab / m22 (cubic symmetry of Q).
template <typename S, int Dim>
Mat<S, Dim> HeatConduction<S, Dim>::ApplyQInverse(const Mat<S, Dim>& k) const {
  Mat<S, Dim> m = q_inverse_offdiag_ * k;
  m.diagonal() = q_inverse_diag_ * k.diagonal();
  return m;
}

// K0 / k = J C^-1 (in-plane block) split into the direct part, kept as M(K_d) / k, and the
// excess K_a / k for the two-first-derivative form (header: "Strong anisotropy"). theta = 1
// (K_d = K0) exactly when M(K0) >= (c lambda / 2) I; that is tested first with one Cholesky
// factorisation against lambda_u = min diag(K0) >= lambda, so that the eigenvalue solves run only
// for strongly anisotropic particles. lambda_max (for Eq. 25) is bounded by the largest absolute
// row sum, exact for a diagonal K0.
template <typename S, int Dim>
void HeatConduction<S, Dim>::SplitConductivity(std::size_t i, const Mat3<S>& F) const {
  const Mat<S, Dim> f = F.template topLeftCorner<Dim, Dim>();
  const Mat<S, Dim> k_hat = F.determinant() * (f.transpose() * f).inverse();
  coeff_.k_hat_max[i] = k_hat.cwiseAbs().rowwise().sum().maxCoeff();
  const Mat<S, Dim> m_full = ApplyQInverse(k_hat);
  const S lambda_upper = k_hat.diagonal().minCoeff();
  const Mat<S, Dim> margin =
      m_full - S(0.5) * isotropic_factor_ * lambda_upper * Mat<S, Dim>::Identity();
  if (Eigen::LLT<Mat<S, Dim>>(margin).info() == Eigen::Success) {
    coeff_.m_hat[i] = m_full;
    coeff_.excess_hat[i].setZero();
    return;
  }
  Eigen::SelfAdjointEigenSolver<Mat<S, Dim>> eig;
  eig.computeDirect(k_hat, Eigen::EigenvaluesOnly);
  const S lambda = eig.eigenvalues()[0];
  const Mat<S, Dim> excess = k_hat - lambda * Mat<S, Dim>::Identity();
  const Mat<S, Dim> b = ApplyQInverse(excess);
  eig.computeDirect(b, Eigen::EigenvaluesOnly);
  const S floor = isotropic_factor_ * lambda;  // M(lambda I) = floor I
  // Keep M(K_d) >= floor / 2 so that every pair weight stays positive.
  const S theta =
      eig.eigenvalues()[0] < -S(0.5) * floor ? S(0.5) * floor / -eig.eigenvalues()[0] : S(1);
  coeff_.m_hat[i] = floor * Mat<S, Dim>::Identity() + theta * b;
  coeff_.excess_hat[i] = (S(1) - theta) * excess;
  if (theta < S(1)) coeff_.two_hop = true;
}

template <typename S, int Dim>
void HeatConduction<S, Dim>::UpdateCoefficients(const std::vector<Mat3<S>>& F) const {
  MapBoundary(F);  // the boundary follows F at every call; it is cheap
  bool fresh = coeff_valid_;
  for (std::size_t i = 0; i < size() && fresh; ++i) {
    fresh = (F[i] - coeff_f_[i]).cwiseAbs().maxCoeff() <= config_.refresh_strain;
  }
  if (fresh) return;
  std::copy(F.begin(), F.end(), coeff_f_.begin());
  coeff_valid_ = true;
  const auto& m = model_;
  coeff_.two_hop = false;
  for (std::size_t i = 0; i < size(); ++i)
    SplitConductivity(i, F[i]);
  for (std::size_t i = 0; i < size(); ++i) {
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      const Vec<S, Dim>& x = m.pair_dX[p];
      // A pair with its own image carries no heat (T_image = T_i).
      const bool self = static_cast<std::size_t>(m.pair_j[p]) == i;
      coeff_.pair_b[p] = self ? S(0) : S(0.5) * pair_omega_[p] * x.dot(coeff_.m_hat[i] * x);
    }
  }
  for (std::size_t g = 0; g < ghost_pair_.size(); ++g) {
    const Mat<S, Dim>& mi = coeff_.m_hat[ghost_owner_[g]];
    coeff_.pair_b[ghost_pair_[g]] += S(0.5) * mi.cwiseProduct(ghost_moment_[g]).sum();
  }
  for (std::size_t p = 0; p < m.pair_count(); ++p) {
    coeff_.pair_b_rev[p] = coeff_.pair_b[m.pair_reverse[p]];
  }
}

// Reference boundary areas and surface depths to the current configuration (Nanson).
template <typename S, int Dim>
void HeatConduction<S, Dim>::MapBoundary(const std::vector<Mat3<S>>& F) const {
  const S depth0 = config_.surface_depth_over_dx * model_.spacing;
  auto map = [&](std::size_t i, const Vec<S, Dim>& normal, S area0, S& area, S& depth) {
    area = area0;
    depth = depth0;
    if (area0 == S(0) || normal.squaredNorm() == S(0)) return;
    const Vec<S, Dim> n = normal.normalized();
    const S stretch = NormalStretchInverse<S, Dim>(F[i], n);
    area = F[i].determinant() * stretch * area0;
    depth = depth0 / stretch;
  };
  for (std::size_t i = 0; i < size(); ++i) {
    map(i, convection_normal_[i], convection_area_[i], coeff_.convection_area[i],
        coeff_.convection_depth[i]);
    map(i, contact_normal_[i], contact_area_[i], coeff_.contact_area[i], coeff_.contact_depth[i]);
  }
}

// ---- the semi-discrete heat equation ----

template <typename S, int Dim>
template <typename R>
void HeatConduction<S, Dim>::UpdateProperties(const R* temperature, Workspace<R>& ws) const {
  const auto& mat = material_;
  for (std::size_t i = 0; i < size(); ++i) {
    const R u = temperature[i] - R(mat.reference_temperature);
    ws.conductivity[i] = R(mat.conductivity) * (R(1) + R(mat.conductivity_slope) * u);
    ws.capacity[i] = R(mat.density) * (R(1) + R(mat.density_slope) * u) * R(mat.specific_heat) *
                     (R(1) + R(mat.specific_heat_slope) * u) * R(model_.volume[i]);
  }
}

// h_eff = h / (1 + h depth / k) [W/m^2/K]: the exchange coefficient in series with the conduction
// resistance of the layer between the particle and its face.
template <typename S, int Dim>
template <typename R>
R HeatConduction<S, Dim>::SurfaceConductance(R h, R depth, R k) {
  return h == R(0) ? R(0) : h / (R(1) + h * depth / k);
}

// Sum of the boundary conductances of particle i [W/K].
template <typename S, int Dim>
template <typename R>
R HeatConduction<S, Dim>::BoundaryConductance(std::size_t i, const Workspace<R>& ws) const {
  const R k = ws.conductivity[i];
  const auto& c = coeff_;
  return R(c.convection_area[i]) *
             SurfaceConductance(R(config_.convection_coefficient), R(c.convection_depth[i]), k) +
         R(c.contact_area[i]) *
             SurfaceConductance(R(config_.contact_conductance), R(c.contact_depth[i]), k);
}

template <typename S, int Dim>
template <typename R>
bool HeatConduction<S, Dim>::Rate(const R* temperature, R* rate, Workspace<R>& ws) const {
  const auto& m = model_;
  const R t_min = R(material_.min_temperature), t_max = R(material_.max_temperature);
  for (std::size_t i = 0; i < size(); ++i) {
    if (!(temperature[i] >= t_min && temperature[i] <= t_max)) return false;
  }
  UpdateProperties(temperature, ws);
  const R h_air = R(config_.convection_coefficient), h_die = R(config_.contact_conductance);
  const R t_air = R(config_.ambient_temperature);
  for (std::size_t i = 0; i < size(); ++i) {
    const R ti = temperature[i], ki = ws.conductivity[i];
    R heat = R(0);  // [W]
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      const auto j = static_cast<std::size_t>(m.pair_j[p]);
      const R w = ki * R(coeff_.pair_b[p]) + ws.conductivity[j] * R(coeff_.pair_b_rev[p]);
      heat += w * (temperature[j] - ti);
    }
    heat += R(m.volume[i]) * R(source_[i]);
    const auto& c = coeff_;
    heat += R(c.convection_area[i]) * SurfaceConductance(h_air, R(c.convection_depth[i]), ki) *
            (t_air - ti);
    heat += R(c.contact_area[i]) * SurfaceConductance(h_die, R(c.contact_depth[i]), ki) *
            (R(contact_temperature_[i]) - ti);
    rate[i] = heat;
  }
  if (coeff_.two_hop) AddTwoHop(temperature, rate, ws);
  bool finite = true;
  for (std::size_t i = 0; i < size(); ++i) {
    rate[i] /= ws.capacity[i];
    finite = finite && std::isfinite(rate[i]);
  }
  return finite;
}

// H_i = -d/dT_i [1/2 sum_k V0_k G_k . K_a,k G_k] = f_i . s_i - sum_p f_j . g_rev(p), with
// f_k = V0_k K_a,k G_k: the gather form of reference_model's force, for a scalar that is even
// across mirrors (so no image signs).
template <typename S, int Dim>
template <typename R>
void HeatConduction<S, Dim>::AddTwoHop(const R* temperature, R* heat, Workspace<R>& ws) const {
  const auto& m = model_;
  for (std::size_t i = 0; i < size(); ++i) {
    Vec<R, Dim> g = Vec<R, Dim>::Zero();
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      const auto j = static_cast<std::size_t>(m.pair_j[p]);
      g += (temperature[j] - temperature[i]) * m.pair_g[p].template cast<R>();
    }
    const Mat<R, Dim> k_a = ws.conductivity[i] * coeff_.excess_hat[i].template cast<R>();
    ws.flux[i] = R(m.volume[i]) * (k_a * g);
  }
  for (std::size_t i = 0; i < size(); ++i) {
    R h = ws.flux[i].dot(m.gradient_sum[i].template cast<R>());
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      const auto j = static_cast<std::size_t>(m.pair_j[p]);
      h -= ws.flux[j].dot(m.pair_g_rev[p].template cast<R>());
    }
    heat[i] += h;
  }
}

// D_i = -dRate_i/dT_i with the coefficients frozen [1/s]. The two-hop part keeps the dominant
// terms V0 g.K_a g of its diagonal (cross terms of several images of one neighbour are dropped):
// a preconditioner only.
template <typename S, int Dim>
template <typename R>
void HeatConduction<S, Dim>::Diagonal(Workspace<R>& ws, R* diagonal) const {
  const auto& m = model_;
  for (std::size_t i = 0; i < size(); ++i) {
    R d = BoundaryConductance(i, ws);
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      const auto j = static_cast<std::size_t>(m.pair_j[p]);
      d += ws.conductivity[i] * R(coeff_.pair_b[p]) + ws.conductivity[j] * R(coeff_.pair_b_rev[p]);
      if (coeff_.two_hop && j != i) {
        const Vec<R, Dim> g = m.pair_g_rev[p].template cast<R>();
        d += R(m.volume[j]) * ws.conductivity[j] *
             g.dot(coeff_.excess_hat[j].template cast<R>() * g);
      }
    }
    if (coeff_.two_hop) {
      const Vec<R, Dim> s = m.gradient_sum[i].template cast<R>();
      d += R(m.volume[i]) * ws.conductivity[i] * s.dot(coeff_.excess_hat[i].template cast<R>() * s);
    }
    diagonal[i] = d / ws.capacity[i];
  }
}

// max_i sum_j |L_ij| / C_i [1/s] (Gershgorin): 2 W_i + boundary for the direct part, and for the
// two-hop part the Cauchy-Schwarz bound sum_k V0_k |dG_k/dT_i|_K sum_j |dG_k/dT_j|_K.
template <typename S, int Dim>
template <typename R>
R HeatConduction<S, Dim>::GershgorinRate(Workspace<R>& ws) const {
  const auto& m = model_;
  if (coeff_.two_hop) {
    for (std::size_t k = 0; k < size(); ++k) {
      const Mat<R, Dim> ka = ws.conductivity[k] * coeff_.excess_hat[k].template cast<R>();
      R c = KNorm<R, Dim>(m.gradient_sum[k].template cast<R>(), ka);
      for (std::uint32_t p = m.pair_begin[k]; p < m.pair_begin[k + 1]; ++p) {
        c += KNorm<R, Dim>(m.pair_g[p].template cast<R>(), ka);
      }
      ws.norm_sum[k] = c;
    }
  }
  R worst = R(0);
  for (std::size_t i = 0; i < size(); ++i) {
    R row = BoundaryConductance(i, ws);
    const Mat<R, Dim> ki = ws.conductivity[i] * coeff_.excess_hat[i].template cast<R>();
    R self = coeff_.two_hop ? KNorm<R, Dim>(m.gradient_sum[i].template cast<R>(), ki) : R(0);
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      const auto j = static_cast<std::size_t>(m.pair_j[p]);
      row += R(2) * (ws.conductivity[i] * R(coeff_.pair_b[p]) +
                     ws.conductivity[j] * R(coeff_.pair_b_rev[p]));
      if (!coeff_.two_hop) continue;
      if (j == i) {
        self += KNorm<R, Dim>(m.pair_g[p].template cast<R>(), ki);
      } else {
        const Mat<R, Dim> kj = ws.conductivity[j] * coeff_.excess_hat[j].template cast<R>();
        row +=
            R(m.volume[j]) * KNorm<R, Dim>(m.pair_g_rev[p].template cast<R>(), kj) * ws.norm_sum[j];
      }
    }
    if (coeff_.two_hop) row += R(m.volume[i]) * self * ws.norm_sum[i];
    worst = std::max(worst, row / ws.capacity[i]);
  }
  return worst;
}

// Eqs. 25-26 with the pulled-back diffusivity: dr_min^2 / (2 max_i lambda_max(K0_i) / (rho c)_i).
template <typename S, int Dim>
S HeatConduction<S, Dim>::FourierLimit() const {
  S alpha = S(0);  // [m^2/s]
  for (std::size_t i = 0; i < size(); ++i) {
    const S rho_c = ws_.capacity[i] / model_.volume[i];
    alpha = std::max(alpha, ws_.conductivity[i] * coeff_.k_hat_max[i] / rho_c);
  }
  return min_distance_ * min_distance_ / (S(2) * alpha);
}

// dt_T for the coefficients of the current F and the given temperatures [s].
template <typename S, int Dim>
S HeatConduction<S, Dim>::Limit(const S* temperature) const {
  UpdateProperties(temperature, ws_);
  const S fourier = FourierLimit();
  const S rate = GershgorinRate(ws_);
  return rate > S(0) ? std::min(fourier, S(2) / rate) : fourier;
}

template <typename S, int Dim>
S HeatConduction<S, Dim>::DiffusionLimit(const std::vector<Mat3<S>>& F,
                                         const std::vector<S>& temperature) const {
  if (F.size() != size() || temperature.size() != size()) return S(0);
  UpdateCoefficients(F);
  return Limit(temperature.data());
}

template <typename S, int Dim>
ThermalStatus HeatConduction<S, Dim>::HeatingRate(const std::vector<Mat3<S>>& F,
                                                  const std::vector<S>& source,
                                                  const std::vector<S>& temperature,
                                                  std::vector<S>& rate) const {
  ThermalStatus status = CheckInputs(S(0), F, source, temperature);
  if (status != ThermalStatus::kOk) return status;
  if (rate.size() != size()) return ThermalStatus::kBadInput;
  UpdateCoefficients(F);
  source_ = source.data();
  status =
      Rate(temperature.data(), rate.data(), ws_) ? ThermalStatus::kOk : ThermalStatus::kNonFinite;
  source_ = nullptr;
  return status;
}

// ---- time integration ----

template <typename S, int Dim>
ThermalStatus HeatConduction<S, Dim>::CheckInputs(S dt, const std::vector<Mat3<S>>& F,
                                                  const std::vector<S>& source,
                                                  const std::vector<S>& temperature) const {
  if (!(dt >= S(0)) || F.size() != size() || source.size() != size() ||
      temperature.size() != size()) {
    return ThermalStatus::kBadInput;
  }
  for (std::size_t i = 0; i < size(); ++i) {
    if (!std::isfinite(source[i]) || !F[i].allFinite() || !(F[i].determinant() > S(0))) {
      return ThermalStatus::kNonFinite;
    }
  }
  return TemperatureStatus(temperature);
}

template <typename S, int Dim>
ThermalReport HeatConduction<S, Dim>::Advance(S dt, const std::vector<Mat3<S>>& F,
                                              const std::vector<S>& source,
                                              std::vector<S>& temperature) {
  ThermalReport report;
  report.status = CheckInputs(dt, F, source, temperature);
  if (report.status != ThermalStatus::kOk || dt == S(0)) return report;
  source_ = source.data();
  UpdateCoefficients(F);
  const S limit = Limit(temperature.data());
  // Equal explicit sub-steps that forward Euler needs to be stable.
  const S needed = std::ceil(dt / (config_.safety * limit));
  const bool explicit_path =
      config_.path == PathChoice::kExplicit ||
      (config_.path == PathChoice::kAuto && needed <= S(config_.max_explicit_substeps));
  report = explicit_path ? AdvanceExplicit(dt, limit, temperature) : AdvanceCvode(dt, temperature);
  report.diffusion_limit = double(limit);
  source_ = nullptr;
  return report;
}

template <typename S, int Dim>
ThermalReport HeatConduction<S, Dim>::AdvanceExplicit(S dt, S limit, std::vector<S>& temperature) {
  ThermalReport report;
  report.path = ThermalPath::kExplicit;
  const S needed = std::ceil(dt / (config_.safety * limit));
  report.steps = needed < S(1e9) ? std::max(1L, static_cast<long>(needed)) : 1000000000L;
  const S sub_dt = dt / S(report.steps);
  cvode_current_ = false;  // the temperatures move without CVODE
  for (long s = 0; s < report.steps; ++s) {
    if (!Rate(temperature.data(), rate_.data(), ws_)) {
      const ThermalStatus status = TemperatureStatus(temperature);
      report.status = status == ThermalStatus::kOk ? ThermalStatus::kNonFinite : status;
      return report;
    }
    for (std::size_t i = 0; i < size(); ++i)
      temperature[i] += sub_dt * rate_[i];  // Eq. 23
  }
  report.status = TemperatureStatus(temperature);
  return report;
}

template <typename S, int Dim>
ThermalStatus HeatConduction<S, Dim>::TemperatureStatus(const std::vector<S>& temperature) const {
  ThermalStatus status = ThermalStatus::kOk;
  for (const S t : temperature) {
    if (!std::isfinite(t)) return ThermalStatus::kNonFinite;
    if (t < material_.min_temperature || t > material_.max_temperature) {
      status = ThermalStatus::kTemperatureOutOfRange;
    }
  }
  return status;
}

template <typename S, int Dim>
bool HeatConduction<S, Dim>::NeedsReinit(const std::vector<S>& temperature) const {
  if (config_.reinit == ReinitPolicy::kEveryAdvance || !cvode_current_) return true;
  for (std::size_t i = 0; i < size(); ++i) {
    if (temperature[i] != static_cast<S>(cvode_->state[i])) return true;
  }
  return false;
}

#ifdef FORGETWIN_WITHOUT_SUNDIALS
// Unreachable: the constructor accepts only the explicit path in this build.
template <typename S, int Dim>
ThermalReport HeatConduction<S, Dim>::AdvanceCvode(S, std::vector<S>&) {
  ThermalReport report;
  report.path = ThermalPath::kCvode;
  report.status = ThermalStatus::kCvodeFailure;
  report.cvode_flag = -1;
  return report;
}
#else
template <typename S, int Dim>
ThermalReport HeatConduction<S, Dim>::AdvanceCvode(S dt, std::vector<S>& temperature) {
  ThermalReport report;
  report.path = ThermalPath::kCvode;
  auto& cv = *cvode_;
  report.reinitialised = NeedsReinit(temperature);
  if (report.reinitialised) {
    for (std::size_t i = 0; i < size(); ++i)
      cv.state[i] = double(temperature[i]);
    report.cvode_flag = CVodeReInit(cv.memory, time_, cv.y);
  }
  const double t_end = time_ + double(dt);
  if (report.cvode_flag >= 0) report.cvode_flag = CVodeSetStopTime(cv.memory, t_end);
  long before = 0, after = 0;
  CVodeGetNumSteps(cv.memory, &before);
  double reached = time_;
  if (report.cvode_flag >= 0)
    report.cvode_flag = CVode(cv.memory, t_end, cv.y, &reached, CV_NORMAL);
  CVodeGetNumSteps(cv.memory, &after);
  report.steps = after - before;
  if (report.cvode_flag < 0) {
    report.status = ThermalStatus::kCvodeFailure;
    cvode_current_ = false;
    return report;
  }
  for (std::size_t i = 0; i < size(); ++i)
    temperature[i] = static_cast<S>(cv.state[i]);
  time_ = t_end;
  cvode_current_ = true;
  return report;
}
#endif

template <typename S, int Dim>
S HeatConduction<S, Dim>::TotalHeat(const std::vector<S>& temperature) const {
  const auto& mat = material_;
  const S a = mat.density_slope, b = mat.specific_heat_slope;
  // int rho c dT = rho0 c0 [u + (a + b) u^2 / 2 + a b u^3 / 3], u = T - T_ref.
  auto primitive = [&](S u) { return u + (a + b) * u * u / S(2) + a * b * u * u * u / S(3); };
  const S rho_c = mat.density * mat.specific_heat;
  const S base = primitive(-mat.reference_temperature);
  S total = S(0);
  for (std::size_t i = 0; i < size() && i < temperature.size(); ++i) {
    total +=
        model_.volume[i] * rho_c * (primitive(temperature[i] - mat.reference_temperature) - base);
  }
  return total;
}

// ---- surfaces ----

template <typename S, int Dim>
SurfaceFaces<S, Dim> FindSurfaceFaces(const ReferenceModel<S, Dim>& model, SurfaceShape shape) {
  if (shape == SurfaceShape::kCylinder && model.geometry != Geometry::kThreeD) {
    throw std::invalid_argument(
        "FindSurfaceFaces: SurfaceShape::kCylinder needs a 3-D model; use kBox for the "
        "axisymmetric half plane");
  }
  const S dx = model.spacing;
  std::vector<std::uint8_t> free, plane;
  LatticeFaces(model, free, plane);
  SurfaceFaces<S, Dim> faces;
  faces.area.assign(model.size(), {});
  faces.plane_area.assign(model.size(), {});
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Vec<S, Dim>& x = model.position[i];
    for (int a = 0; a < Dim; ++a) {
      for (const bool positive : {true, false}) {
        const int f = SurfaceFaces<S, Dim>::Face(a, positive);
        const bool is_free = (free[i] >> f) & 1, is_plane = (plane[i] >> f) & 1;
        if (!is_free && !is_plane) continue;  // an interior face
        S area = Dim == 3 ? dx * dx : dx;     // plane strain: unit thickness [1 m]
        if (model.geometry == Geometry::kAxisymmetric) {
          const S r = a == 0 ? x[0] + (positive ? S(0.5) : S(-0.5)) * dx : x[0];
          area = S(2) * Pi<S>() * std::abs(r) * dx;
        }
        if (shape == SurfaceShape::kCylinder && a < 2 && is_free) {
          const S radius = std::sqrt(x[0] * x[0] + x[1] * x[1]);
          area *= radius > S(0) ? std::abs(x[a]) / radius : S(1);
        }
        (is_plane ? faces.plane_area : faces.area)[i][static_cast<std::size_t>(f)] = area;
      }
    }
  }
  return faces;
}

template class HeatConduction<float, 2>;
template class HeatConduction<float, 3>;
template class HeatConduction<double, 2>;
template class HeatConduction<double, 3>;
template SurfaceFaces<float, 2> FindSurfaceFaces(const ReferenceModel<float, 2>&, SurfaceShape);
template SurfaceFaces<float, 3> FindSurfaceFaces(const ReferenceModel<float, 3>&, SurfaceShape);
template SurfaceFaces<double, 2> FindSurfaceFaces(const ReferenceModel<double, 2>&, SurfaceShape);
template SurfaceFaces<double, 3> FindSurfaceFaces(const ReferenceModel<double, 3>&, SurfaceShape);

}  // namespace forgetwin::solver
