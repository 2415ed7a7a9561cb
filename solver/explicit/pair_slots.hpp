// The reference model's pairs laid out for the lane loops of the total-Lagrangian step
// (solver/core/lanes.hpp, issue 18): structure of arrays, each particle's pairs padded with
// empty slots to a whole number of lane groups. Built once with the solver; read-only after.
//
// An empty slot is made to add nothing without a branch: its neighbour is the particle itself
// (x_ij = 0), its gradients, X_ij and weights are 0, and `empty` = 1 is added to |x_ij|^2 where the
// loops divide by it (so 0 / 1, never 0 / 0). In a pair's slot `empty` is 0.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "solver/core/lanes.hpp"
#include "solver/core/reference_model.hpp"

namespace forgetwin::solver {

template <typename S, int Dim>
struct PairSlots {
  std::vector<std::uint32_t> begin;    // particle i's slots [begin[i], begin[i + 1]), size n + 1
  std::vector<std::int32_t> j;         // the neighbour (the particle itself in an empty slot)
  std::vector<std::uint32_t> reverse;  // slot of the reverse pair (an empty slot: itself)
  std::array<std::vector<S>, Dim> g, g_rev, dX;  // as ReferenceModel::pair_g, pair_g_rev, pair_dX
  std::array<std::vector<S>, Dim> sign;          // ReferenceModel::pair_sign (1 in empty slots)
  std::array<std::vector<S>, Dim> offset_unit;   // ReferenceModel::pair_offset_unit
  std::vector<S> hourglass_weight, viscosity_weight;
  std::vector<S> empty;  // 1 in an empty slot, 0 in a pair's

  std::size_t slot_count() const { return j.size(); }
};

template <typename S, int Dim>
PairSlots<S, Dim> BuildPairSlots(const ReferenceModel<S, Dim>& m) {
  constexpr std::uint32_t kWidth = kLaneWidth<S>;
  const std::size_t n = m.size();
  PairSlots<S, Dim> ps;
  ps.begin.resize(n + 1);
  std::vector<std::uint32_t> slot_of_pair(m.pair_count());
  std::uint32_t slots = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ps.begin[i] = slots;
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p)
      slot_of_pair[p] = slots + (p - m.pair_begin[i]);
    const std::uint32_t pairs = m.pair_begin[i + 1] - m.pair_begin[i];
    slots += (pairs + kWidth - 1) / kWidth * kWidth;
  }
  ps.begin[n] = slots;
  ps.j.resize(slots);
  ps.reverse.resize(slots);
  for (int a = 0; a < Dim; ++a) {
    for (auto* v : {&ps.g[a], &ps.g_rev[a], &ps.dX[a], &ps.offset_unit[a]})
      v->assign(slots, S(0));
    ps.sign[a].assign(slots, S(1));
  }
  ps.hourglass_weight.assign(slots, S(0));
  ps.viscosity_weight.assign(slots, S(0));
  ps.empty.assign(slots, S(1));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t s = ps.begin[i]; s < ps.begin[i + 1]; ++s) {
      ps.j[s] = static_cast<std::int32_t>(i);
      ps.reverse[s] = s;
    }
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      const std::uint32_t s = slot_of_pair[p];
      ps.j[s] = m.pair_j[p];
      ps.reverse[s] = slot_of_pair[m.pair_reverse[p]];
      for (int a = 0; a < Dim; ++a) {
        ps.g[a][s] = m.pair_g[p][a];
        ps.g_rev[a][s] = m.pair_g_rev[p][a];
        ps.dX[a][s] = m.pair_dX[p][a];
        if (m.has_images) {
          ps.sign[a][s] = m.pair_sign[p][a];
          ps.offset_unit[a][s] = m.pair_offset_unit[p][a];
        }
      }
      ps.hourglass_weight[s] = m.pair_hourglass_weight[p];
      ps.viscosity_weight[s] = m.pair_viscosity_weight[p];
      ps.empty[s] = S(0);
    }
  }
  return ps;
}

}  // namespace forgetwin::solver
