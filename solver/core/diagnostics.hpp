// Whole-body sums shared by the solvers' diagnostics (kinetic energy, momenta, energies per
// reference volume): one definition, summed in particle order so the figures are deterministic.
// Allocation-free.
#pragma once

#include <cstddef>
#include <vector>

#include "solver/core/types.hpp"

namespace forgetwin::solver {

// sum m_i |v_i|^2 / 2 [J].
template <typename S, int Dim>
S KineticEnergyOf(const std::vector<S>& mass, const std::vector<Vec<S, Dim>>& v) {
  S e = S(0);
  for (std::size_t i = 0; i < mass.size(); ++i)
    e += S(0.5) * mass[i] * v[i].squaredNorm();
  return e;
}

// sum V_i w_i: a density per unit reference volume [J/m^3] integrated over the body [J].
template <typename S>
S VolumeIntegral(const std::vector<S>& volume, const std::vector<S>& density) {
  S e = S(0);
  for (std::size_t i = 0; i < volume.size(); ++i)
    e += volume[i] * density[i];
  return e;
}

// sum m_i v_i [kg m/s].
template <typename S, int Dim>
Vec<S, Dim> LinearMomentumOf(const std::vector<S>& mass, const std::vector<Vec<S, Dim>>& v) {
  Vec<S, Dim> p = Vec<S, Dim>::Zero();
  for (std::size_t i = 0; i < mass.size(); ++i)
    p += mass[i] * v[i];
  return p;
}

// sum m_i x_i x v_i about the origin [kg m^2/s]; in 2-D the in-plane vectors lie in z = 0.
template <typename S, int Dim>
Vec<S, 3> AngularMomentumOf(const std::vector<S>& mass, const std::vector<Vec<S, Dim>>& x,
                            const std::vector<Vec<S, Dim>>& v) {
  Vec<S, 3> l = Vec<S, 3>::Zero();
  for (std::size_t i = 0; i < mass.size(); ++i) {
    Vec<S, 3> xi = Vec<S, 3>::Zero(), vi = Vec<S, 3>::Zero();
    xi.template head<Dim>() = x[i];
    vi.template head<Dim>() = v[i];
    l += mass[i] * xi.cross(vi);
  }
  return l;
}

}  // namespace forgetwin::solver
