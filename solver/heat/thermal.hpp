// Heat conduction in the reference configuration of the total-Lagrangian solver (issue 4; seed
// Sections 3-4, Eqs. 17, 19, 22-26), with SUNDIALS CVODE for implicit sub-stepping.
//
// The semi-discrete heat equation of particle i (Eq. 19) is
//   C_i(T_i) dT_i/dt = sum_p w_p (T_j - T_i)        direct pair conduction (the "k T" of Eq. 22)
//                      + H_i                          anisotropic excess, two first derivatives
//                      + V0_i q_i                     volumetric source [W/m^3 of reference volume]
//                      + A_i h_eff (T_b,i - T_i)      convection to ambient and die contact
// with C_i = rho(T_i) c(T_i) V0_i [J/K] (rho the reference density) and T_j the temperature of j or
// of its mirror image (T is even across a symmetry plane and the axis).
//
// Conduction in the reference configuration (Eq. 17's k grad T, pulled back): the current flux
// q = -k grad_x T becomes, per unit reference area, Q = -K0 Grad_X T with
//   K0 = J F^-1 k F^-T = J C^-1 k,   C = F^T F,   J = det F,
// so a stretched billet conducts as it should. In plane strain and axisymmetry only the in-plane
// block of C^-1 enters (no gradient out of plane or along the hoop), J = det F includes F_zz = 1 or
// the hoop stretch F_tt = r / R (it scales the current area of a ring).
//
// Direct pair form (why not Espanol & Revenga as such). Brookshaw (1985) and Cleary & Monaghan
// (1999) write the isotropic Laplacian as 2 k sum_j V_j (T_j - T_i) |W'(r)| / r; Espanol & Revenga
// (2003) generalise it to a tensor K with the weight (d + 2) e.K.e - tr K, e = X_ij / |X_ij|. That
// weight rests on the isotropy of the kernel's fourth moment, which the lattices of this code do
// not have: for K = diag(0.5, 2, 2) on the 3-D lattice with h = 1.05 dx it conducts 0.03 instead of
// 0.5 along x. We therefore use the weight e.M.e with M = Q^-1 K, Q the fourth moment of the
// lattice neighbourhood (Q : M = 1/2 sum_j V_j |W'| r e (x) e (e.M.e)), which reduces to Espanol &
// Revenga for an isotropic moment and to Brookshaw with the lattice normalisation 2 k / mu for
// isotropic K. The form is exact for quadratic fields on the interior lattice, i.e. second-order
// accurate there (a test checks it).
//
// Free surfaces. A particle at an insulated free surface exchanges heat only with the neighbours
// it has, so it gains or loses nothing through the missing ones (the pair form conserves heat by
// construction). But the missing pairs also carried heat along the surface and across the first
// interface below it: a free row conducts 15-20 % less along the face, and the first interface
// 3 % less across it (2-D, h = 1.2 dx), which cost 1-2 % of the jump in the erf test and 1 % of
// the rise in the axisymmetric steady state. At the free faces of the lattice we therefore
// complete the missing pairs with mirror ghosts, added to existing pairs (BuildGhosts() in
// thermal.cpp): along the face with the even ghost (exact for fields varying along the face,
// tested), across it with twice the missing pair's conductance (exact for a profile linear across
// the face, i.e. the heat flux of a held or cooled face). The completion covers the pairs that
// reach one row beyond the face: all missing pairs for h = 1.05 dx in 3-D, all but 0.1 % of the
// moment for h = 1.2 dx in 2-D. Symmetry planes and the axis need no completion: their images are
// real pairs (a die modelled as a mirror plane is insulating for conduction; its contact exchange
// goes through contact_area on the plane faces, see FindSurfaceFaces).
//
// Conservation: w_p = k_i b_p + k_j b_rev(p) with b_p = 1/2 omega_p e.M_i.e is symmetric, so the
// pair flux w_p (T_j - T_i) is antisymmetric and sum_i C_i dT_i/dt = boundary + sources exactly;
// an insulated surface particle exchanges heat only with the neighbours it has. The pair volume
// weight is omega_p |W'| / r with omega_p = (V0_i m_j + V0_j m_i) / 2 (reference_model.cpp's pair
// weight); in axisymmetry omega_p = 2 pi |r_mid| m_i m_j with r_mid the radius of the midpoint
// between i and (the image of) j, which is (V0_i m_j + V0_j m_i) / 2 for ordinary pairs and keeps
// the near-axis Laplacian of z^2 within 0.2 % (the volume average errs by 20 % there).
//
// Strong anisotropy: e.M.e is negative in some directions once K is anisotropic beyond about
// 2.3-4 (lattice dependent), and negative pair weights make the direct form unstable (Biriukov &
// Price 2019, MNRAS, arXiv:1812.04006). Forging reaches that (a 50 % upset gives a ratio of about
// 8). We split K0 = K_d + K_a per particle: K_d = lambda I + theta (K0 - lambda I), lambda = min
// eigenvalue, theta in [0, 1] the largest value keeping M(K_d) >= (lambda c / 2) I (all pair
// weights positive, the checkerboard mode damped); the excess K_a = (1 - theta)(K0 - lambda I) >= 0
// is conducted by the two-first-derivative form that Biriukov & Price show stable:
//   H_i = -d/dT_i [1/2 sum_k V0_k G_k . K_a,k G_k],   G_k = sum_p (T_j - T_k) g_p,
// negative semi-definite and conservative by construction. For isotropic and mildly anisotropic
// conductivity theta = 1 and H = 0.
//
// Time integration over one mechanical step dt. Explicit forward Euler (Eqs. 23-24) when
// dt <= safety x dt_T; dt_T is the smaller of Eq. 25, dr_min^2 / (2 alpha_max) with alpha_max
// from the largest eigenvalue of K0 / (rho c) (bounded by its row sums), and of the stability bound
// of the discrete operator by Gershgorin, min_i 2 C_i / sum_j |L_ij| (the diagonal alone, C_i /
// |L_ii|, is the same bound for the direct form, whose off-diagonal row sum equals the diagonal).
// On the lattices here the operator bound is the smaller (1.5x on the 2-D lattice with h = 1.2 dx):
// Eq. 25 alone would be unstable. The two-hop part enters the bound through Cauchy-Schwarz.
// Otherwise CVODE (BDF, SPGMR with a Jacobi preconditioner) integrates [t, t + dt] to the
// configured tolerances. CVODE's context, memory, vectors and linear solver are made once in the
// constructor, where one warm-up integration also makes CVODE's first-call allocations; Advance()
// allocates nothing on either path (tested).
//
// CVODE re-initialisation: the right-hand side changes with F, the source and the boundary every
// mechanical step (held constant over the step; CVodeSetStopTime keeps CVODE from stepping past
// it), and CVODE's error control follows such changes; re-initialising restarts BDF at order 1
// with a tiny step. ReinitPolicy::kWhenStateChanged (default) re-initialises only when the
// temperatures handed in differ from CVODE's last output (changed from outside, or an explicit
// step came between). Measured on the axisymmetric billet with dies at 100 dt_T per step: 2202
// vs 2889 CVODE steps over 200 steps with F changing every step, 362 vs 870 without, the same
// accuracy against an explicit run (5e-3 K), also when the die contact and die temperature jump
// (thermal_test.cpp). Every advance (kEveryAdvance) makes Advance() a pure function of its
// inputs, at 1.3-2.4x the cost; both are deterministic.
//
// Lifetime: HeatConduction keeps a reference to the model, which must outlive it.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "solver/core/reference_model.hpp"

namespace forgetwin::solver {

// Thermal properties, each linear in temperature about reference_temperature:
//   k(T) = k0 (1 + k_slope (T - T_ref)), likewise c(T) and rho(T).
// rho is the reference density (mass per reference volume), so rho c is the heat capacity per
// unit reference volume. The linear laws must stay positive over [min_temperature,
// max_temperature] (checked); Advance() reports temperatures outside that range.
template <typename S>
struct ThermalMaterial {
  S conductivity = S(150);              // k0 [W/m/K] (7075 at 400 C)
  S conductivity_slope = S(0);          // k_slope [1/K]
  S specific_heat = S(960);             // c0 [J/kg/K]
  S specific_heat_slope = S(0);         // c_slope [1/K]
  S density = S(2810);                  // rho0 [kg/m^3]
  S density_slope = S(0);               // rho_slope [1/K]
  S reference_temperature = S(673.15);  // T_ref [K]
  S min_temperature = S(200);           // lower end of the validity range [K]
  S max_temperature = S(1500);          // upper end [K]

  S Conductivity(S t) const {
    return conductivity * (S(1) + conductivity_slope * (t - reference_temperature));
  }
  S SpecificHeat(S t) const {
    return specific_heat * (S(1) + specific_heat_slope * (t - reference_temperature));
  }
  S Density(S t) const { return density * (S(1) + density_slope * (t - reference_temperature)); }
};

enum class ThermalPath : std::uint8_t { kExplicit, kCvode };
enum class PathChoice : std::uint8_t {
  kAuto,      // explicit when it needs <= max_explicit_substeps sub-steps, else CVODE
  kExplicit,  // always forward Euler, with as many equal sub-steps as stability needs
  kCvode,     // always CVODE
};
enum class ReinitPolicy : std::uint8_t {
  kWhenStateChanged,  // CVodeReInit only when the temperatures were changed from outside
  kEveryAdvance,      // CVodeReInit at every Advance(): Advance() is then a pure function
};

template <typename S>
struct ThermalConfig {
  PathChoice path = PathChoice::kAuto;
  S safety = S(0.9);               // explicit step <= safety x dt_T [-], in (0, 1]
  int max_explicit_substeps = 1;   // kAuto: explicit with up to this many sub-steps [-], >= 1
  S relative_tolerance = S(1e-6);  // CVODE rtol [-]
  S absolute_tolerance = S(1e-6);  // CVODE atol [K]
  S linear_tolerance = S(0.01);    // CVodeSetEpsLin [-]: Krylov tolerance / Newton tolerance
  long max_cvode_steps = 20000;    // CVODE internal steps per Advance() [-]
  ReinitPolicy reinit = ReinitPolicy::kWhenStateChanged;
  S convection_coefficient = S(0);    // h_air [W/m^2/K] on the convection areas
  S ambient_temperature = S(293.15);  // T_air [K]
  S contact_conductance = S(0);       // h_die [W/m^2/K] on the contact areas
  // Depth of a surface particle below the face it exposes, in lattice spacings [-]: the
  // conduction resistance depth / k is put in series with h (h_eff = h / (1 + h depth / k)), so
  // that a very large h holds the face, not the particle half a cell inside, at the die
  // temperature. 0 gives the plain h A (T_b - T_i).
  S surface_depth_over_dx = S(0.5);
  // The pair coefficients (K0 = J C^-1 k pulled back, the split, the ghosts) are recomputed when
  // some component of F has moved by more than this since they were last computed [-]; between
  // refreshes they lag F by at most this strain (O(1e-4) relative in the conductivity). In the
  // coupled explicit solver F moves by ~1e-6 per step, so most steps skip the recomputation,
  // about half the cost of an explicit Advance(). 0 recomputes whenever F changes at all.
  S refresh_strain = S(1e-4);
};

enum class ThermalStatus : std::uint8_t {
  kOk = 0,
  kBadInput,               // array sizes differ from the particle count, or dt < 0
  kNonFinite,              // a NaN or Inf in T, F or the source, or det F <= 0
  kTemperatureOutOfRange,  // a temperature outside the material's validity range
  kCvodeFailure,           // CVODE returned an error (cvode_flag says which)
};

const char* ToString(ThermalStatus status);

struct ThermalReport {
  ThermalPath path = ThermalPath::kExplicit;
  long steps = 0;  // explicit sub-steps, or CVODE internal steps in this Advance()
  ThermalStatus status = ThermalStatus::kOk;
  int cvode_flag = 0;          // CVODE's return flag (CV_SUCCESS = 0 or CV_TSTOP_RETURN = 1 if ok)
  bool reinitialised = false;  // CVodeReInit was called
  double diffusion_limit = 0;  // dt_T [s] at the start of the step
};

template <typename S, int Dim>
class HeatConduction {
 public:
  // Throws std::invalid_argument naming the bad value.
  HeatConduction(const ReferenceModel<S, Dim>& model, const ThermalMaterial<S>& material,
                 const ThermalConfig<S>& config);
  ~HeatConduction();
  HeatConduction(const HeatConduction&) = delete;
  HeatConduction& operator=(const HeatConduction&) = delete;

  // Advances the temperatures [K] over one mechanical step dt [s] with the deformation gradients
  // F (per particle, held over the step) and the volumetric heat source [W/m^3 of reference
  // volume] (e.g. beta sigma : d J for plastic dissipation). Allocation-free.
  ThermalReport Advance(S dt, const std::vector<Mat3<S>>& F, const std::vector<S>& source,
                        std::vector<S>& temperature);
  // Forgets the history (thermal time, CVODE's step history, the cached coefficients): the next
  // billet then advances bit for bit as the first did. Allocation-free.
  void Reset() {
    time_ = 0;
    cvode_current_ = false;
    coeff_valid_ = false;
  }

  // dt_T [s]: the smaller of Eq. 25 and the discrete operator's stability bound, for these F and
  // temperatures, boundary included; 0 if an array size differs from the particle count.
  // Allocation-free; it uses the coefficient scratch space that Advance() recomputes every call.
  S DiffusionLimit(const std::vector<Mat3<S>>& F, const std::vector<S>& temperature) const;

  // Enthalpy sum_i V0_i int_0^T_i rho c dT [J]: sum rho c V0 T for constant properties, and the
  // quantity the semi-discrete equations conserve when the body is insulated.
  S TotalHeat(const std::vector<S>& temperature) const;

  // dT/dt [K/s] per particle for these F, source and temperatures (rate sized like the
  // particles). Allocation-free; the status is that Advance() would report for the inputs.
  ThermalStatus HeatingRate(const std::vector<Mat3<S>>& F, const std::vector<S>& source,
                            const std::vector<S>& temperature, std::vector<S>& rate) const;

  // Boundary arrays, one entry per particle, zero unless the caller writes them (any time between
  // steps; no allocation). Areas are REFERENCE areas [m^2] (in axisymmetry of the whole ring,
  // 2 pi R x length) with their outward unit normal N in the reference configuration: each step
  // maps them to the current area J |F^-T N| A0 (Nanson) and the surface depth to
  // depth0 / |F^-T N|. A zero normal takes the area as it is and the depth unscaled. A particle
  // with several exposed faces (a corner) gets one normal per set: e.g. the mean of its faces'.
  std::span<S> convection_area() { return convection_area_; }
  std::span<Vec<S, Dim>> convection_normal() { return convection_normal_; }
  std::span<S> contact_area() { return contact_area_; }
  std::span<Vec<S, Dim>> contact_normal() { return contact_normal_; }
  std::span<S> contact_temperature() { return contact_temperature_; }  // T_die [K]
  std::span<const S> convection_area() const { return convection_area_; }
  std::span<const S> contact_area() const { return contact_area_; }
  std::span<const S> contact_temperature() const { return contact_temperature_; }

  const ReferenceModel<S, Dim>& model() const { return model_; }
  const ThermalMaterial<S>& material() const { return material_; }
  const ThermalConfig<S>& config() const { return config_; }
  std::size_t size() const { return model_.size(); }
  // True when the last coefficients computed needed the two-first-derivative part (K_a != 0).
  bool anisotropic_excess() const { return coeff_.two_hop; }

 private:
  struct Cvode;  // SUNDIALS objects and callbacks (thermal.cpp), made once
  template <typename R>
  struct Workspace {                // per-particle scratch for rate evaluations in arithmetic R
    std::vector<R> conductivity;    // k(T_i) [W/m/K]
    std::vector<R> capacity;        // C_i [J/K]
    std::vector<R> norm_sum;        // sum_p |g_p|_{K_a,i}: Gershgorin bound of the two-hop part
    std::vector<Vec<R, Dim>> flux;  // V0_i K_a,i G_i [W m]
    void Resize(std::size_t n);
  };
  struct Coefficients {                   // per F: the geometric factors per unit conductivity
    std::vector<Mat<S, Dim>> m_hat;       // M(K_d) / k = Q^-1 K_d / k [-]
    std::vector<Mat<S, Dim>> excess_hat;  // K_a / k [-]
    std::vector<S> k_hat_max;             // bound on the largest eigenvalue of J C^-1 [-]
    std::vector<S> pair_b;                // b_p [m]
    std::vector<S> pair_b_rev;            // b_rev(p) [m]
    std::vector<S> convection_area;       // current area [m^2]
    std::vector<S> convection_depth;      // current surface depth [m]
    std::vector<S> contact_area;          // current area [m^2]
    std::vector<S> contact_depth;         // current surface depth [m]
    bool two_hop = false;                 // some particle has K_a != 0
  };

  ThermalStatus CheckInputs(S dt, const std::vector<Mat3<S>>& F, const std::vector<S>& source,
                            const std::vector<S>& temperature) const;
  ThermalStatus TemperatureStatus(const std::vector<S>& temperature) const;
  void UpdateCoefficients(const std::vector<Mat3<S>>& F) const;
  void SplitConductivity(std::size_t i, const Mat3<S>& F) const;
  void MapBoundary(const std::vector<Mat3<S>>& F) const;
  template <typename R>
  void UpdateProperties(const R* temperature, Workspace<R>& ws) const;
  // Writes dT/dt [K/s]; false if a temperature is outside the material's range or non-finite.
  template <typename R>
  bool Rate(const R* temperature, R* rate, Workspace<R>& ws) const;
  template <typename R>
  void AddTwoHop(const R* temperature, R* heat, Workspace<R>& ws) const;
  template <typename R>
  static R SurfaceConductance(R h, R depth, R k);
  template <typename R>
  R BoundaryConductance(std::size_t i, const Workspace<R>& ws) const;
  template <typename R>
  void Diagonal(Workspace<R>& ws, R* diagonal) const;
  template <typename R>
  R GershgorinRate(Workspace<R>& ws) const;
  Mat<S, Dim> ApplyQInverse(const Mat<S, Dim>& k) const;
  S FourierLimit() const;
  S Limit(const S* temperature) const;

  ThermalReport AdvanceExplicit(S dt, S limit, std::vector<S>& temperature);
  ThermalReport AdvanceCvode(S dt, std::vector<S>& temperature);
  bool NeedsReinit(const std::vector<S>& temperature) const;
  void WarmUpCvode();
  void BuildGhosts();
  S GhostWeight(std::size_t i, std::size_t j, const Vec<S, Dim>& ghost,
                const Vec<S, Dim>& mid) const;

  const ReferenceModel<S, Dim>& model_;
  ThermalMaterial<S> material_;
  ThermalConfig<S> config_;
  Mat<S, Dim> q_inverse_diag_;  // inverse of the diagonal block of the lattice moment Q [-]
  S q_inverse_offdiag_ = S(0);  // 1 / m22 [-]
  S isotropic_factor_ = S(0);   // c = M(I) / I = 2 / mu [-]
  S min_distance_ = S(0);       // dr_min [m]
  std::vector<S> pair_omega_;   // omega_p |W'| / r^3 [m^-1]: b_p = 1/2 omega X.M.X
  // Free-face ghosts: pair index, its particle i, and sum omega' |W'| / r'^3 X' (x) X' [m].
  std::vector<std::uint32_t> ghost_pair_, ghost_owner_;
  std::vector<Mat<S, Dim>> ghost_moment_;
  std::vector<S> convection_area_, contact_area_, contact_temperature_;
  std::vector<Vec<S, Dim>> convection_normal_, contact_normal_;
  mutable const S* source_ = nullptr;  // this step's source [W/m^3], set per call
  // Scratch, sized once. `mutable`: DiffusionLimit() recomputes it like Advance() does.
  mutable Coefficients coeff_;
  mutable std::vector<Mat3<S>> coeff_f_;  // F the coefficients were computed with [-]
  mutable bool coeff_valid_ = false;
  mutable Workspace<S> ws_;       // explicit path and diagnostics
  mutable std::vector<S> rate_;   // dT/dt [K/s] on the explicit path
  Workspace<double> ws_cvode_;    // CVODE's right-hand side, always in double (sunrealtype)
  std::vector<double> diagonal_;  // D_i = -dRate_i/dT_i (frozen coefficients) [1/s]
  std::vector<double> precond_;   // 1 + gamma D_i [-]
  std::unique_ptr<Cvode> cvode_;
  double time_ = 0;             // thermal time seen by CVODE [s]
  bool cvode_current_ = false;  // CVODE's state is the last output (no reinit needed)
};

// |F^-T N| [-] for a reference unit normal N (in-plane in 2-D): the current area of a reference
// face is J |F^-T N| dA0 (Nanson's formula) and a material layer of reference thickness d normal
// to N is d / |F^-T N| thick now.
template <typename S, int Dim>
S NormalStretchInverse(const Mat3<S>& F, const Vec<S, Dim>& normal) {
  Vec<S, 3> n = Vec<S, 3>::Zero();
  n.template head<Dim>() = normal;
  return (F.inverse().transpose() * n).norm();
}

// Current area [m^2] of a reference face of area dA0 [m^2] and unit normal N (Nanson).
template <typename S, int Dim>
S CurrentArea(const Mat3<S>& F, const Vec<S, Dim>& normal, S reference_area) {
  return F.determinant() * NormalStretchInverse<S, Dim>(F, normal) * reference_area;
}

// Exposed faces of a lattice body: a particle's face with outward normal +e_a or -e_a is free
// when no particle sits one spacing away in that direction, and meets a symmetry plane when only
// a mirror image does (the axis, a symmetry plane, or a die modelled as a mirror plane: the
// contact faces of such a die). Free faces get convection, die faces contact conductance.
enum class SurfaceShape : std::uint8_t {
  kBox,       // faces are the lattice faces: dx^2 (3-D), dx x 1 m (plane strain), or the ring
              // areas 2 pi (R +- dx/2) dx (r faces) and 2 pi R dx (z faces) in axisymmetry
  kCylinder,  // 3-D cylinder with its axis along z through X = 0: side faces (+-x, +-y) count
              // |n . e_a| dx^2 with n the radial unit normal, so that the staircase adds up to
              // the smooth side area 2 pi R H (the projected-area rule); z faces as kBox
};

template <typename S, int Dim>
struct SurfaceFaces {
  // Reference area [m^2] per particle and face: index 2a for the normal +e_a, 2a + 1 for -e_a.
  std::vector<std::array<S, 2 * Dim>> area;        // free faces
  std::vector<std::array<S, 2 * Dim>> plane_area;  // faces on a symmetry (or die) plane
  static constexpr int Face(int axis, bool positive) { return 2 * axis + (positive ? 0 : 1); }
};

// Throws std::invalid_argument for kCylinder on a 2-D model.
template <typename S, int Dim>
SurfaceFaces<S, Dim> FindSurfaceFaces(const ReferenceModel<S, Dim>& model, SurfaceShape shape);

extern template class HeatConduction<float, 2>;
extern template class HeatConduction<float, 3>;
extern template class HeatConduction<double, 2>;
extern template class HeatConduction<double, 3>;

}  // namespace forgetwin::solver
