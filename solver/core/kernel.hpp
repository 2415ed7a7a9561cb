// SPH smoothing kernels W(r, h) and their radial derivatives dW/dr, normalised in 2-D or 3-D.
// Both have compact support of radius 2h. They are evaluated only when the reference model is
// built (total-Lagrangian: the kernel lives in the reference configuration, seed Section 3).
#pragma once

#include <cstdint>

#include "solver/core/types.hpp"

namespace forgetwin::solver {

enum class KernelType : std::uint8_t {
  kWendlandC2,    // Wendland (1995) C2; default: no pairing instability, smooth gradient.
  kCubicBSpline,  // Monaghan & Lattanzio (1985) M4 spline.
};

// Support radius as a multiple of the smoothing length h, for both kernels.
template <typename S>
constexpr S KernelSupportFactor() {
  return S(2);
}

// Normalisation constant sigma_d / h^d (so that the kernel integrates to one in Dim dimensions).
template <typename S, int Dim>
S KernelNormalisation(KernelType type, S h) {
  const S hd = Dim == 2 ? h * h : h * h * h;
  if (type == KernelType::kWendlandC2) {
    // 2-D: 7 / (4 pi h^2); 3-D: 21 / (16 pi h^3).
    return Dim == 2 ? S(7) / (S(4) * Pi<S>() * hd) : S(21) / (S(16) * Pi<S>() * hd);
  }
  // Cubic B-spline: 2-D: 10 / (7 pi h^2); 3-D: 1 / (pi h^3).
  return Dim == 2 ? S(10) / (S(7) * Pi<S>() * hd) : S(1) / (Pi<S>() * hd);
}

// W(r, h) [1/m^Dim].
template <typename S, int Dim>
S KernelW(KernelType type, S r, S h) {
  const S q = r / h;
  if (q >= S(2)) return S(0);
  const S a = KernelNormalisation<S, Dim>(type, h);
  if (type == KernelType::kWendlandC2) {
    const S t = S(1) - q / S(2);
    return a * t * t * t * t * (S(2) * q + S(1));
  }
  if (q < S(1)) return a * (S(1) - S(1.5) * q * q + S(0.75) * q * q * q);
  const S t = S(2) - q;
  return a * S(0.25) * t * t * t;
}

// dW/dr(r, h) [1/m^(Dim+1)], non-positive.
template <typename S, int Dim>
S KernelDwDr(KernelType type, S r, S h) {
  const S q = r / h;
  if (q >= S(2)) return S(0);
  const S a = KernelNormalisation<S, Dim>(type, h) / h;
  if (type == KernelType::kWendlandC2) {
    const S t = S(1) - q / S(2);
    return a * S(-5) * q * t * t * t;  // d/dq [(1-q/2)^4 (2q+1)] = -5 q (1-q/2)^3
  }
  if (q < S(1)) return a * (S(-3) * q + S(2.25) * q * q);
  const S t = S(2) - q;
  return a * S(-0.75) * t * t;
}

}  // namespace forgetwin::solver
