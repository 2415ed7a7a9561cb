// Hyperelastic laws: pure functions of the deformation gradient F (3x3 always: plane strain has
// F_zz = 1, axisymmetry F_tt = r / R). The plastic models build on the Neo-Hookean one.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "solver/core/types.hpp"

namespace forgetwin::solver {

enum class ElasticLaw : std::uint8_t {
  kNeoHookean,         // compressible: psi = mu/2 (I1 - 3) - mu ln J + lambda/2 (ln J)^2
  kStVenantKirchhoff,  // psi = lambda/2 (tr E)^2 + mu E:E, E = (F^T F - I) / 2
};

template <typename S>
struct LameConstants {
  S lambda = S(0);                                      // first Lame parameter [Pa]
  S mu = S(0);                                          // shear modulus [Pa]
  S bulk() const { return lambda + S(2) / S(3) * mu; }  // K [Pa]
  S p_wave() const { return lambda + S(2) * mu; }       // M = K + 4/3 mu [Pa]
};

// Lame constants from Young's modulus E [Pa] and Poisson's ratio nu [-].
template <typename S>
LameConstants<S> LameFromYoung(S youngs_modulus, S poisson_ratio) {
  if (!(youngs_modulus > S(0)) || !(poisson_ratio > S(-1) && poisson_ratio < S(0.5))) {
    throw std::invalid_argument("elastic constants: need E > 0 Pa and -1 < nu < 0.5, got E = " +
                                std::to_string(double(youngs_modulus)) +
                                " Pa, nu = " + std::to_string(double(poisson_ratio)));
  }
  const S e = youngs_modulus, nu = poisson_ratio;
  return {e * nu / ((S(1) + nu) * (S(1) - S(2) * nu)), e / (S(2) * (S(1) + nu))};
}

// First Piola-Kirchhoff stress P = d psi / dF [Pa] (Eq. 16: P = J sigma F^-T).
template <typename S>
Mat3<S> ElasticFirstPiola(ElasticLaw law, const LameConstants<S>& c, const Mat3<S>& F) {
  if (law == ElasticLaw::kNeoHookean) {
    const S J = F.determinant();
    const Mat3<S> F_inv_T = F.inverse().transpose();
    return c.mu * (F - F_inv_T) + c.lambda * log(J) * F_inv_T;
  }
  const Mat3<S> E = S(0.5) * (F.transpose() * F - Mat3<S>::Identity());
  const Mat3<S> second = c.lambda * E.trace() * Mat3<S>::Identity() + S(2) * c.mu * E;
  return F * second;
}

// Strain energy per unit reference volume psi(F) [J/m^3].
template <typename S>
S ElasticEnergyDensity(ElasticLaw law, const LameConstants<S>& c, const Mat3<S>& F) {
  if (law == ElasticLaw::kNeoHookean) {
    const S log_j = log(F.determinant());
    return S(0.5) * c.mu * ((F.transpose() * F).trace() - S(3)) - c.mu * log_j +
           S(0.5) * c.lambda * log_j * log_j;
  }
  const Mat3<S> E = S(0.5) * (F.transpose() * F - Mat3<S>::Identity());
  return S(0.5) * c.lambda * E.trace() * E.trace() + c.mu * E.squaredNorm();
}

}  // namespace forgetwin::solver
