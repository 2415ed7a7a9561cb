// J2 (von Mises) thermo-viscoplasticity at finite strain: the multiplicative split F = Fe Fp with
// a decoupled Neo-Hookean elastic part, integrated by Simo's radial return (Simo & Hughes,
// Computational Inelasticity, 1998, Box 9.1 and Section 9.2). A pure function:
//   (F_n, F_n+1, plastic state, temperature, dt) -> (P, new plastic state, dissipated energy).
//
// Kirchhoff stress tau = K/2 (J^2 - 1) I + mu dev(be_bar), be_bar = J^-2/3 Fe Fe^T. The rate-
// dependent flow stress makes the yield condition implicit in the plastic multiplier; it is solved
// by a safeguarded Newton iteration (bisection inside the bracket [0, |s_trial| / 2 mu_bar]).
#pragma once

#include <cmath>
#include <limits>

#include "solver/elastic.hpp"
#include "solver/flow_stress.hpp"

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

template <typename S>
ReturnMappingResult<S> J2ReturnMapping(const LameConstants<S>& elastic, const FlowLaw<S>& law,
                                       const Mat3<S>& F_old, const Mat3<S>& F, S temperature,
                                       S dt, PlasticPoint<S>& point, int max_iterations = 40) {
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
    // 3. Return: g(dgamma) = |s_trial| - 2 mu_bar dgamma - sqrt(2/3) sigma_y(eps_p + sqrt(2/3)
    //    dgamma, sqrt(2/3) dgamma / dt, T) = 0, g(0) > 0 and g(hi) < 0.
    S lo = S(0), hi = s_norm / (S(2) * mu_bar);
    // Warm start from the last step's plastic rate (steady flow converges in one or two
    // iterations); the rate-independent return otherwise.
    S dgamma = point.plastic_rate > S(0) ? point.plastic_rate * dt / root23
                                         : (s_norm - root23 * yield0) / (S(2) * mu_bar);
    if (!(dgamma > lo && dgamma < hi)) dgamma = S(0.5) * (lo + hi);
    S yield = yield0;
    result.converged = false;
    for (int it = 1; it <= max_iterations; ++it) {
      result.iterations = it;
      const S deps = root23 * dgamma;
      const auto y = EvaluateWithSlopes(law, point.plastic_strain + deps, deps / dt, temperature);
      yield = y.stress;
      const S g = s_norm - S(2) * mu_bar * dgamma - root23 * y.stress;
      if (std::abs(g) <= ReturnMappingTolerance<S>() * s_norm) {
        result.converged = true;
        break;
      }
      if (g > S(0)) lo = dgamma; else hi = dgamma;
      const S slope = -S(2) * mu_bar -
                      S(2) / S(3) * (y.d_stress_d_strain + y.d_stress_d_rate / dt);
      S next = dgamma - g / slope;
      if (!(next > lo && next < hi)) next = S(0.5) * (lo + hi);  // keep inside the bracket
      dgamma = next;
    }
    const S deps = root23 * dgamma;
    s = s_trial - (S(2) * mu_bar * dgamma / s_norm) * s_trial;
    point.be_bar = s / mu + ie_bar * Mat3<S>::Identity();
    point.plastic_strain += deps;
    point.plastic_rate = deps / dt;
    // Plastic work per reference volume: Kirchhoff flow stress times the strain increment.
    result.dissipation = yield * deps;
  }
  // 4. Kirchhoff stress and P = tau F^-T (Eq. 16 with tau = J sigma).
  const Mat3<S> tau = (elastic.bulk() / S(2) * (J * J - S(1))) * Mat3<S>::Identity() + s;
  result.P = tau * F.inverse().transpose();
  return result;
}

}  // namespace forgetwin::solver
