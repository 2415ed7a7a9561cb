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

// What a return mapping found that a second return from the same committed point, temperature
// and dt at a nearby F can reuse (the forward differences of the implicit solver's tangent): the
// yield check's flow stress, which depends on neither F nor the multiplier, and the multiplier with
// the flow stress and its slope at the root.
template <typename S>
struct ReturnLinearisation {
  S yield0 = S(0);            // flow stress at the committed plastic strain and zero rate [Pa]
  S dgamma = S(0);            // plastic multiplier at the root; 0 for an elastic step [-]
  S yield = S(0);             // flow stress at the root [Pa]
  S d_yield_d_dgamma = S(0);  // d(sigma_y)/d(dgamma) at the root [Pa]
};

template <typename S>
struct ReturnMappingResult {
  Mat3<S> P = Mat3<S>::Zero();  // first Piola-Kirchhoff stress [Pa]
  S dissipation = S(0);         // plastic work over the step per reference volume [J/m^3]
  int iterations = 0;           // Newton iterations (0: elastic step)
  bool converged = true;
  ReturnLinearisation<S> linearisation;  // for J2ReturnMappingNear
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
  S dgamma = S(0);            // [-]
  S yield = S(0);             // [Pa]
  S d_yield_d_dgamma = S(0);  // [Pa], at the root: sqrt(2/3) (dsigma/deps + dsigma/drate / dt)
  int iterations = 0;
  bool converged = false;
};

template <typename S>
PlasticMultiplier<S> SolveJ2Multiplier(const FlowLawAtTemperature<S>& law, S s_norm, S mu, S yield0,
                                       const PlasticPoint<S>& point, S dt, int max_iterations,
                                       S guess = S(0)) {
  const S root23 = sqrt(S(2) / S(3));
  PlasticMultiplier<S> m;
  S lo = S(0), hi = s_norm / (S(2) * mu);
  // Warm start from the caller's guess (a nearby root), else from the last step's plastic rate
  // (steady flow converges in one or two iterations), else the rate-independent return.
  S dgamma = guess > S(0)                ? guess
             : point.plastic_rate > S(0) ? point.plastic_rate * dt / root23
                                         : (s_norm - root23 * yield0) / (S(2) * mu);
  if (!(dgamma > lo && dgamma < hi)) dgamma = S(0.5) * (lo + hi);
  m.yield = yield0;
  for (int it = 1; it <= max_iterations; ++it) {
    m.iterations = it;
    const S deps = root23 * dgamma;
    const auto y = EvaluateWithSlopes(law, point.plastic_strain + deps, deps / dt);
    m.yield = y.stress;
    m.d_yield_d_dgamma = root23 * (y.d_stress_d_strain + y.d_stress_d_rate / dt);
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

namespace detail {

// The elastic predictor of the finite-strain return: relative deformation f = F F_old^-1, its
// isochoric part f_bar, trial be_bar and the Kirchhoff deviator's trial value.
template <typename S>
struct ElasticTrial {
  Mat3<S> be = Mat3<S>::Identity();  // trial be_bar [-]
  Mat3<S> s = Mat3<S>::Zero();       // trial Kirchhoff deviator mu dev(be_bar) [Pa]
  S s_norm = S(0);                   // |s| [Pa]
  S ie_bar = S(1);                   // tr(be_bar) / 3 [-]
};

template <typename S>
ElasticTrial<S> PredictElastically(S mu, const Mat3<S>& F_old, const Mat3<S>& F,
                                   const Mat3<S>& be_bar) {
  using std::cbrt;
  ElasticTrial<S> t;
  const Mat3<S> f = F * F_old.inverse();
  const Mat3<S> f_bar = f / cbrt(f.determinant());
  t.be = f_bar * be_bar * f_bar.transpose();
  t.ie_bar = t.be.trace() / S(3);
  t.s = mu * (t.be - t.ie_bar * Mat3<S>::Identity());
  t.s_norm = t.s.norm();
  return t;
}

// Steps 3 and 4 of the return: the deviator returned by the multiplier m (none when elastic), the
// new plastic point and P = tau F^-T (Eq. 16 with tau = J sigma).
template <typename S>
ReturnMappingResult<S> FinishReturn(const LameConstants<S>& elastic, const Mat3<S>& F,
                                    const ElasticTrial<S>& t, const PlasticMultiplier<S>* m,
                                    S yield0, S dt, PlasticPoint<S>& point) {
  const S mu = elastic.mu;
  const S root23 = sqrt(S(2) / S(3));
  ReturnMappingResult<S> result;
  result.linearisation.yield0 = yield0;
  Mat3<S> s = t.s;
  if (m == nullptr) {
    point.be_bar = t.be;
    point.plastic_rate = S(0);
  } else {
    // The return on the Kirchhoff deviator, with the shear modulus mu_bar of the isochoric part.
    const S mu_bar = mu * t.ie_bar;
    result.iterations = m->iterations;
    result.converged = m->converged;
    result.linearisation = {yield0, m->dgamma, m->yield, m->d_yield_d_dgamma};
    const S deps = root23 * m->dgamma;
    s = t.s - (S(2) * mu_bar * m->dgamma / t.s_norm) * t.s;
    point.be_bar = s / mu + t.ie_bar * Mat3<S>::Identity();
    point.plastic_strain += deps;
    point.plastic_rate = deps / dt;
    // Plastic work per reference volume: Kirchhoff flow stress times the strain increment.
    result.dissipation = m->yield * deps;
  }
  const S J = F.determinant();
  const Mat3<S> tau = (elastic.bulk() / S(2) * (J * J - S(1))) * Mat3<S>::Identity() + s;
  result.P = tau * F.inverse().transpose();
  return result;
}

// Yield check with the rate of the elastic step (zero plastic rate): true when the trial state
// lies on or inside the yield surface.
template <typename S>
bool IsElastic(const ElasticTrial<S>& t, S yield0) {
  return t.s_norm - sqrt(S(2) / S(3)) * yield0 <= S(0) || t.s_norm == S(0);
}

// The return with the yield check's flow stress given, on the law at the point's temperature.
template <typename S>
ReturnMappingResult<S> ReturnFromYield(const LameConstants<S>& elastic,
                                       const FlowLawAtTemperature<S>& law, const Mat3<S>& F_old,
                                       const Mat3<S>& F, S dt, S yield0, PlasticPoint<S>& point,
                                       int max_iterations, S dgamma_guess) {
  const ElasticTrial<S> t = PredictElastically(elastic.mu, F_old, F, point.be_bar);
  if (IsElastic(t, yield0)) return FinishReturn<S>(elastic, F, t, nullptr, yield0, dt, point);
  const S mu_bar = elastic.mu * t.ie_bar;
  const PlasticMultiplier<S> m =
      SolveJ2Multiplier(law, t.s_norm, mu_bar, yield0, point, dt, max_iterations, dgamma_guess);
  return FinishReturn(elastic, F, t, &m, yield0, dt, point);
}

}  // namespace detail

// The return with the yield check's flow stress yield0 = sigma_y(point.plastic_strain, 0, T)
// given [Pa]: it depends on the committed point and the temperature only, so a solver that
// returns the same point many times over one increment evaluates it once. A positive
// `dgamma_guess` starts the multiplier's iteration there (the root of the last Newton iterate).
template <typename S>
ReturnMappingResult<S> J2ReturnMappingFromYield(const LameConstants<S>& elastic,
                                                const FlowLaw<S>& law, const Mat3<S>& F_old,
                                                const Mat3<S>& F, S temperature, S dt, S yield0,
                                                PlasticPoint<S>& point, int max_iterations = 40,
                                                S dgamma_guess = S(0)) {
  return detail::ReturnFromYield(elastic, AtTemperature(law, temperature), F_old, F, dt, yield0,
                                 point, max_iterations, dgamma_guess);
}

template <typename S>
ReturnMappingResult<S> J2ReturnMapping(const LameConstants<S>& elastic, const FlowLaw<S>& law,
                                       const Mat3<S>& F_old, const Mat3<S>& F, S temperature, S dt,
                                       PlasticPoint<S>& point, int max_iterations = 40) {
  const FlowLawAtTemperature<S> at = AtTemperature(law, temperature);
  const S yield0 = Evaluate(at, point.plastic_strain, S(0));
  return detail::ReturnFromYield(elastic, at, F_old, F, dt, yield0, point, max_iterations, S(0));
}

// The return at an F near that of an earlier return `near` from the same committed point,
// temperature and dt, without evaluating the flow law: the multiplier is one Newton step of the
// yield condition from the earlier root, with the flow stress and its slope found there. Its
// error is second order in the distance between the two F (the forward differences of the
// implicit solver's tangent move F by 1e-7, so the multiplier is exact to about 1e-14 relative),
// and the step cannot cross the yield surface unnoticed: a trial state inside it is returned
// elastically; one outside it after an elastic `near` (no root to start from), or one whose step
// leaves the multiplier's bracket (0, |s_trial| / 2 mu_bar), is returned by the full iteration of
// J2ReturnMappingFromYield.
template <typename S>
ReturnMappingResult<S> J2ReturnMappingNear(const LameConstants<S>& elastic, const FlowLaw<S>& law,
                                           const Mat3<S>& F_old, const Mat3<S>& F, S temperature,
                                           S dt, const ReturnLinearisation<S>& near,
                                           PlasticPoint<S>& point, int max_iterations = 40) {
  const detail::ElasticTrial<S> t = detail::PredictElastically(elastic.mu, F_old, F, point.be_bar);
  if (detail::IsElastic(t, near.yield0))
    return detail::FinishReturn<S>(elastic, F, t, nullptr, near.yield0, dt, point);
  if (!(near.dgamma > S(0)))
    return J2ReturnMappingFromYield(elastic, law, F_old, F, temperature, dt, near.yield0, point,
                                    max_iterations);
  const S root23 = sqrt(S(2) / S(3));
  const S mu_bar = elastic.mu * t.ie_bar;
  // g(dgamma) = |s_trial| - 2 mu_bar dgamma - sqrt(2/3) sigma_y(dgamma), at the earlier root.
  const S g = t.s_norm - S(2) * mu_bar * near.dgamma - root23 * near.yield;
  const S slope = -S(2) * mu_bar - root23 * near.d_yield_d_dgamma;
  PlasticMultiplier<S> m;
  m.dgamma = near.dgamma - g / slope;
  m.yield = near.yield + near.d_yield_d_dgamma * (m.dgamma - near.dgamma);
  m.d_yield_d_dgamma = near.d_yield_d_dgamma;
  m.iterations = 1;
  m.converged = true;
  if (!(m.dgamma > S(0) && m.dgamma < t.s_norm / (S(2) * mu_bar)))
    return J2ReturnMappingFromYield(elastic, law, F_old, F, temperature, dt, near.yield0, point,
                                    max_iterations, near.dgamma);
  return detail::FinishReturn(elastic, F, t, &m, near.yield0, dt, point);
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
  const FlowLawAtTemperature<S> at = AtTemperature(law, temperature);
  const S yield0 = Evaluate(at, point.plastic_strain, S(0));
  if (s_norm - root23 * yield0 <= S(0) || s_norm == S(0)) {
    point.plastic_rate = S(0);
    return result;
  }
  const auto m = SolveJ2Multiplier(at, s_norm, shear_modulus, yield0, point, dt, max_iterations);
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
