// The reference model of the total-Lagrangian scheme, built ONCE from the reference configuration:
// neighbour pairs within the kernel support (cell list, stored as CSR) and the per-pair corrected
// kernel gradients of the seed's Eqs. (12)-(13). Nothing here changes during a run: that is what
// makes the total-Lagrangian scheme cheap (no neighbour search in the time loop, seed Section 1).
//
// Symmetry planes (the coordinate planes X_a = 0 flagged in ReferenceParticles::mirror, and the
// axis r = 0 in axisymmetry) are handled exactly with image pairs: a pair (i, j, sign) couples
// particle i with the mirror image sign .* x_j of particle j.
#pragma once

#include <cstdint>
#include <vector>

#include "solver/core/kernel.hpp"
#include "solver/core/particles.hpp"

namespace forgetwin::solver {

template <typename S>
struct KernelConfig {
  KernelType type = KernelType::kWendlandC2;
  // Smoothing length h as a multiple of the lattice spacing dx; the support radius is 2h.
  // 1.2 gives 20 neighbours in 2-D; in 3-D 1.05 gives 32 (1.2 would give 80).
  S h_over_dx = S(1.2);
};

template <typename S, int Dim>
struct ReferenceModel {
  Geometry geometry = Geometry::kThreeD;
  KernelConfig<S> kernel;
  S spacing = S(0);           // dx [m]
  S smoothing_length = S(0);  // h [m]

  // Per particle.
  std::vector<Vec<S, Dim>> position;      // X [m]
  std::vector<S> measure;                 // cell area [m^2] (2-D) or volume [m^3] (3-D)
  std::vector<S> volume;                  // V0 [m^3]
  std::vector<Vec<S, Dim>> gradient_sum;  // s_i = sum_p g_p [1/m], used by the force (Eq. 20)
  // Sums of g_p over the pairs imaged across the bottom plane z = 0 and the top plane: the
  // derivative of the energy with respect to each plane's position, i.e. the die loads.
  std::vector<Vec<S, Dim>> bottom_image_gradient_sum;  // [1/m]
  std::vector<Vec<S, Dim>> top_image_gradient_sum;     // [1/m]
  std::vector<std::uint32_t> pair_begin;               // CSR offsets, size n + 1

  // Per pair p = (i, j, sign), ordered by i, then j, then image.
  std::vector<std::int32_t> pair_j;
  std::vector<Vec<S, Dim>> pair_sign;  // +1 / -1 per coordinate: the image of j is sign .* x_j
  // Images across the top plane add offset_unit * z_top(t): offset_unit = 2 e_z, else 0.
  std::vector<Vec<S, Dim>> pair_offset_unit;
  std::vector<Vec<S, Dim>> pair_dX;     // X_ij = sign .* X_j - X_i [m]
  std::vector<Vec<S, Dim>> pair_g;      // corrected gradient g_ij = B_i grad W_ij m_j [1/m]
  std::vector<Vec<S, Dim>> pair_g_rev;  // g of the reverse pair (j, i, sign), for the gather form
  std::vector<std::uint32_t> pair_reverse;  // index of the reverse pair (j, i, sign)
  std::vector<S> pair_hourglass_weight;     // w_ij W(R_ij) / R_ij^2 [m] (3-D; [m] also in 2-D)
  std::vector<S> pair_viscosity_weight;     // w_ij |W'(R_ij)| [m^2]

  // True when any pair couples a particle with a mirror image (symmetry planes or the axis).
  bool has_images = false;

  std::size_t size() const { return position.size(); }
  std::size_t pair_count() const { return pair_j.size(); }
  // Smallest eigenvalue ratio of a correction matrix that was regularised (1 if none was).
  S worst_conditioning = S(1);
  int regularised_particles = 0;
};

// Builds the reference model. Throws std::invalid_argument on a bad spacing or kernel size.
template <typename S, int Dim>
ReferenceModel<S, Dim> BuildReferenceModel(const ReferenceParticles<S, Dim>& particles,
                                           const KernelConfig<S>& kernel);

}  // namespace forgetwin::solver
