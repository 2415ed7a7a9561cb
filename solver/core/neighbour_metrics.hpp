// Numerical fracture and clustering of a particle body (issue 8, seed Section 6.2: "particles
// keep their initial neighbors and do not suffer from tensile instability"), measured the same way
// for both formulations from the particles alone:
//  - the nearest-neighbour ratio of particle i: the current distance to the nearest of its
//    INITIAL neighbours over the initial nearest-neighbour distance. It is 1 for a rigid motion
//    and stays near 1 in a smooth flow; far above 1 where a particle was torn from its
//    neighbourhood, far below 1 where particles clump. (The nearest initial neighbour is an upper
//    bound of the true nearest particle, equal to it while the neighbourhood holds.)
//  - bond stretch: the largest current / initial distance over the nearest-neighbour "bonds" of
//    the initial lattice (the pairs at the initial nearest-neighbour distance, within 1 %). A
//    smooth stretch by lambda gives lambda; a numerical crack, which the two metrics below miss
//    (the particles on its faces keep their neighbours on their own side, and lose fewer than
//    half), gives its opening over the spacing.
//  - lost neighbours: an initial neighbour (within the support radius 2h at t = 0) is lost when
//    its current distance exceeds the support radius; a particle counts when it lost more than
//    half of its initial neighbours. A smooth stretch by lambda loses none of the neighbours
//    closer than 2h / lambda, so only a strain concentrated over a few spacings (a numerical
//    crack) makes a particle lose half.
// The initial lists are built once (FindInitialNeighbours, or from the total-Lagrangian reference
// model without its mirror images); MeasureNeighbourhood then allocates nothing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "solver/core/cell_list.hpp"
#include "solver/core/reference_model.hpp"

namespace forgetwin::solver {

// Pairs within the support radius at t = 0, CSR by particle, neighbours ascending.
struct InitialNeighbours {
  std::vector<std::uint32_t> begin;  // offsets, size n + 1
  std::vector<std::uint32_t> j;      // neighbour indices
  std::size_t size() const { return begin.empty() ? 0 : begin.size() - 1; }
};

template <typename S>
struct NeighbourhoodMetrics {
  S max_nearest_ratio = S(0);        // largest current / initial nearest-neighbour distance [-]
  S min_nearest_ratio = S(0);        // smallest one [-] (clumping)
  S max_bond_stretch = S(0);         // largest current / initial nearest-neighbour bond length [-]
  std::int32_t worst_particle = -1;  // where the largest ratio is
  std::int32_t particles_lost_half = 0;  // particles that lost more than half their neighbours
  std::int64_t lost_pairs = 0;           // initial pairs now farther apart than the support radius
};

// Neighbours within support_radius [m] of each reference position [m] (set-up; allocates).
template <typename S, int Dim>
InitialNeighbours FindInitialNeighbours(const std::vector<Vec<S, Dim>>& reference,
                                        S support_radius) {
  if (reference.empty() || !(support_radius > S(0))) {
    throw std::invalid_argument("neighbour metrics: need particles and a support radius > 0 m");
  }
  CellList<S, Dim> cells;
  Vec<S, Dim> lo, hi;
  const S needed = CellList<S, Dim>::CellsNeeded(reference, support_radius, lo, hi);
  if (!(needed < S(1e9))) throw std::invalid_argument("neighbour metrics: bad reference positions");
  cells.Reserve(reference.size(), static_cast<std::size_t>(needed));
  cells.Bin(reference, support_radius);
  InitialNeighbours out;
  out.begin.assign(reference.size() + 1, 0);
  const S r2 = support_radius * support_radius;
  std::vector<std::uint32_t> list;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    list.clear();
    cells.ForEachCandidate(reference[i], [&](std::uint32_t j) {
      if (j != i && (reference[j] - reference[i]).squaredNorm() < r2) list.push_back(j);
    });
    std::sort(list.begin(), list.end());
    out.j.insert(out.j.end(), list.begin(), list.end());
    out.begin[i + 1] = static_cast<std::uint32_t>(out.j.size());
  }
  return out;
}

// The ordinary (non-image) pairs of a total-Lagrangian reference model (set-up; allocates).
template <typename S, int Dim>
InitialNeighbours InitialNeighboursOf(const ReferenceModel<S, Dim>& m) {
  InitialNeighbours out;
  out.begin.assign(m.size() + 1, 0);
  for (std::size_t i = 0; i < m.size(); ++i) {
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      const bool image =
          m.pair_sign[p] != Vec<S, Dim>::Ones() || m.pair_offset_unit[p] != Vec<S, Dim>::Zero();
      if (!image) out.j.push_back(static_cast<std::uint32_t>(m.pair_j[p]));
    }
    out.begin[i + 1] = static_cast<std::uint32_t>(out.j.size());
  }
  return out;
}

// The metrics of the current positions [m] against the reference ones [m]; support_radius [m] is
// the radius the initial lists were built with (2h). Allocation-free.
template <typename S, int Dim>
NeighbourhoodMetrics<S> MeasureNeighbourhood(const std::vector<Vec<S, Dim>>& reference,
                                             const std::vector<Vec<S, Dim>>& current,
                                             const InitialNeighbours& neighbours,
                                             S support_radius) {
  NeighbourhoodMetrics<S> out;
  out.min_nearest_ratio = std::numeric_limits<S>::infinity();
  const S r2 = support_radius * support_radius;
  for (std::size_t i = 0; i < neighbours.size(); ++i) {
    const std::uint32_t first = neighbours.begin[i], last = neighbours.begin[i + 1];
    if (first == last) continue;
    S now = std::numeric_limits<S>::infinity(), then = now;
    std::uint32_t lost = 0;
    for (std::uint32_t q = first; q < last; ++q) {
      const std::uint32_t j = neighbours.j[q];
      const S d2 = (current[j] - current[i]).squaredNorm();
      now = std::min(now, d2);
      then = std::min(then, (reference[j] - reference[i]).squaredNorm());
      if (!(d2 <= r2)) ++lost;  // NaN counts as lost
    }
    const S bond2 = then * S(1.0201);  // (1.01 x the nearest distance)^2
    for (std::uint32_t q = first; q < last; ++q) {
      const std::uint32_t j = neighbours.j[q];
      const S initial2 = (reference[j] - reference[i]).squaredNorm();
      if (initial2 > bond2) continue;
      const S stretch = sqrt((current[j] - current[i]).squaredNorm() / initial2);
      if (!(stretch <= out.max_bond_stretch)) out.max_bond_stretch = stretch;  // NaN sticks
    }
    const S ratio = sqrt(now / then);
    if (ratio > out.max_nearest_ratio || !(ratio == ratio)) {
      out.max_nearest_ratio = ratio;
      out.worst_particle = static_cast<std::int32_t>(i);
    }
    out.min_nearest_ratio = std::min(out.min_nearest_ratio, ratio);
    out.lost_pairs += lost;
    if (2 * lost > last - first) ++out.particles_lost_half;
  }
  return out;
}

}  // namespace forgetwin::solver
