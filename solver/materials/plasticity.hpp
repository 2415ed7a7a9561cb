// J2 (von Mises) thermo-viscoplasticity at finite strain: the multiplicative split F = Fe Fp with
// a decoupled Neo-Hookean elastic part, integrated by Simo's radial return (Simo & Hughes,
// Computational Inelasticity, 1998, Box 9.1 and Section 9.2). A pure function:
//   (F_n, F_n+1, plastic state, temperature, dt) -> (P, new plastic state, dissipated energy).
//
// Kirchhoff stress tau = K/2 (J^2 - 1) I + mu dev(be_bar), be_bar = J^-2/3 Fe Fe^T. The rate-
// dependent flow stress makes the yield condition implicit in the plastic multiplier; it is solved
// by a safeguarded Newton iteration (bisection inside the bracket [0, |s_trial| / 2 mu_bar]).
// The same iteration (SolveJ2Multiplier) serves the hypoelastic radial return of the
// updated-Lagrangian solver (J2RadialReturn, at the end of this file).
#pragma once

#include <cmath>
#include <limits>

#include "solver/materials/elastic.hpp"
#include "solver/materials/flow_stress.hpp"

namespace forgetwin::solver {

template <typename S>
struct PlasticPoint {
  Mat3<S> be_bar = Mat3<S>::Identity();  // isochoric elastic left Cauchy-Green tensor [-]
  S plastic_strain = S(0);               // equivalent plastic strain eps_p [-]
  S plastic_rate = S(0);                 // its rate over the last step [1/s]
};

template <typename S>
struct ReturnMappingResult {
  Mat3<S> P = Mat3<S>::Zero();  // first Piola-Kirchhoff stress [Pa]
  S dissipation = S(0);         // plastic work over the step per reference volume [J/m^3]
  int iterations = 0;           // Newton iterations (0: elastic step)
  bool converged = true;
};

// Relative tolerance of the yield condition, per scalar type.
template <typename S>
constexpr S ReturnMappingTolerance() {
  return S(1000) * std::numeric_limits<S>::epsilon();  // 2.2e-13 double, 1.2e-4 float
}

// The plastic multiplier of a radial return: the root dgamma of the consistency condition
//   g(dgamma) = |s_trial| - 2 mu dgamma - sqrt(2/3) sigma_y(eps_p + sqrt(2/3) dgamma,
//                                                          sqrt(2/3) dgamma / dt, T) = 0,
// g(0) > 0 and g(|s_trial| / 2 mu) < 0, by a safeguarded Newton iteration (bisection inside the
// bracket). Shared by the finite-strain return below (mu = mu_bar, Kirchhoff deviator) and the
// hypoelastic one of the updated-Lagrangian solver (mu, Cauchy deviator). yield0 is the flow
// stress at zero plastic rate [Pa]; the result's yield is the flow stress at the root [Pa].
template <typename S>
struct PlasticMultiplier {
  S dgamma = S(0);  // [-]
  S yield = S(0);   // [Pa]
  int iterations = 0;
  bool converged = false;
};

template <typename S>
PlasticMultiplier<S> SolveJ2Multiplier(const FlowLaw<S>& law, S s_norm, S mu, S yield0,
                                       const PlasticPoint<S>& point, S temperature, S dt,
                                       int max_iterations) {
  const S root23 = sqrt(S(2) / S(3));
  PlasticMultiplier<S> m;
  S lo = S(0), hi = s_norm / (S(2) * mu);
  // Warm start from the last step's plastic rate (steady flow converges in one or two
  // iterations); the rate-independent return otherwise.
  S dgamma = point.plastic_rate > S(0) ? point.plastic_rate * dt / root23
                                       : (s_norm - root23 * yield0) / (S(2) * mu);
  if (!(dgamma > lo && dgamma < hi)) dgamma = S(0.5) * (lo + hi);
  m.yield = yield0;
  for (int it = 1; it <= max_iterations; ++it) {
    m.iterations = it;
    const S deps = root23 * dgamma;
    const auto y = EvaluateWithSlopes(law, point.plastic_strain + deps, deps / dt, temperature);
    m.yield = y.stress;
    const S g = s_norm - S(2) * mu * dgamma - root23 * y.stress;
    const S slope = -S(2) * mu - S(2) / S(3) * (y.d_stress_d_strain + y.d_stress_d_rate / dt);
    bool converged = abs(g) <= ReturnMappingTolerance<S>() * s_norm;
    if constexpr (ScalarTraits<S>::kFixedPoint) {
      // dgamma is resolved to 2^-32 only, and one step of it moves g by |slope| 2^-32 (up to
      // 1e-3 MPa with a strongly rate-sensitive law, more than the relative tolerance): the
      // root is found when it lies within two resolution steps.
      converged = converged || abs(g) <= S(2) * std::numeric_limits<S>::epsilon() * abs(slope);
    }
    if (converged) {
      m.converged = true;
      break;
    }
    if (g > S(0))
      lo = dgamma;
    else
      hi = dgamma;
    S next = dgamma - g / slope;
    if (!(next > lo && next < hi)) next = S(0.5) * (lo + hi);  // keep inside the bracket
    dgamma = next;
  }
  m.dgamma = dgamma;
  return m;
}

template <typename S>
ReturnMappingResult<S> J2ReturnMapping(const LameConstants<S>& elastic, const FlowLaw<S>& law,
                                       const Mat3<S>& F_old, const Mat3<S>& F, S temperature, S dt,
                                       PlasticPoint<S>& point, int max_iterations = 40) {
  using std::cbrt;
  using std::sqrt;
  const S mu = elastic.mu;
  const S J = F.determinant();
  // 1. Elastic predictor: relative deformation f = F F_old^-1, isochoric part f_bar.
  const Mat3<S> f = F * F_old.inverse();
  const Mat3<S> f_bar = f / cbrt(f.determinant());
  const Mat3<S> be_trial = f_bar * point.be_bar * f_bar.transpose();
  const S ie_bar = be_trial.trace() / S(3);
  const Mat3<S> s_trial = mu * (be_trial - ie_bar * Mat3<S>::Identity());
  const S s_norm = s_trial.norm();
  const S root23 = sqrt(S(2) / S(3));
  const S mu_bar = mu * ie_bar;

  ReturnMappingResult<S> result;
  Mat3<S> s = s_trial;
  // 2. Yield check with the rate of the elastic step (zero plastic rate).
  const S yield0 = Evaluate(law, point.plastic_strain, S(0), temperature);
  if (s_norm - root23 * yield0 <= S(0) || s_norm == S(0)) {
    point.be_bar = be_trial;
    point.plastic_rate = S(0);
  } else {
    // 3. Return on the Kirchhoff deviator, with the shear modulus mu_bar of the isochoric part.
    const auto m =
        SolveJ2Multiplier(law, s_norm, mu_bar, yield0, point, temperature, dt, max_iterations);
    result.iterations = m.iterations;
    result.converged = m.converged;
    const S deps = root23 * m.dgamma;
    s = s_trial - (S(2) * mu_bar * m.dgamma / s_norm) * s_trial;
    point.be_bar = s / mu + ie_bar * Mat3<S>::Identity();
    point.plastic_strain += deps;
    point.plastic_rate = deps / dt;
    // Plastic work per reference volume: Kirchhoff flow stress times the strain increment.
    result.dissipation = m.yield * deps;
  }
  // 4. Kirchhoff stress and P = tau F^-T (Eq. 16 with tau = J sigma).
  const Mat3<S> tau = (elastic.bulk() / S(2) * (J * J - S(1))) * Mat3<S>::Identity() + s;
  result.P = tau * F.inverse().transpose();
  return result;
}

// The hypoelastic J2 return of the updated-Lagrangian solver (solver/explicit/ulsph.hpp): small
// elastic strain, Cauchy deviator s_trial [Pa] already advanced by the elastic predictor (objective
// rate and 2 mu dev(D) dt), radially returned to the flow stress at the new plastic strain and
// rate. Updates the plastic strain and rate of `point` (its be_bar is not used) and returns the
// deviator; dissipation is per CURRENT volume [J/m^3] (Cauchy flow stress times the increment).
template <typename S>
struct RadialReturnResult {
  Mat3<S> deviator = Mat3<S>::Zero();  // Cauchy stress deviator [Pa]
  S dissipation = S(0);                // [J/m^3 of current volume]
  int iterations = 0;
  bool converged = true;
};

template <typename S>
RadialReturnResult<S> J2RadialReturn(S shear_modulus, const FlowLaw<S>& law, const Mat3<S>& s_trial,
                                     S temperature, S dt, PlasticPoint<S>& point,
                                     int max_iterations = 40) {
  const S root23 = sqrt(S(2) / S(3));
  const S s_norm = s_trial.norm();
  RadialReturnResult<S> result;
  result.deviator = s_trial;
  const S yield0 = Evaluate(law, point.plastic_strain, S(0), temperature);
  if (s_norm - root23 * yield0 <= S(0) || s_norm == S(0)) {
    point.plastic_rate = S(0);
    return result;
  }
  const auto m =
      SolveJ2Multiplier(law, s_norm, shear_modulus, yield0, point, temperature, dt, max_iterations);
  result.iterations = m.iterations;
  result.converged = m.converged;
  const S deps = root23 * m.dgamma;
  result.deviator = s_trial - (S(2) * shear_modulus * m.dgamma / s_norm) * s_trial;
  point.plastic_strain += deps;
  point.plastic_rate = deps / dt;
  result.dissipation = m.yield * deps;
  return result;
}

}  // namespace forgetwin::solver
