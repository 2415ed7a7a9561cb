// A uniform cell list over moving particles, rebuilt every step by the updated-Lagrangian solver
// (solver/explicit/ulsph.hpp) and used once at set-up by the neighbour metrics
// (neighbour_metrics.hpp).
//
// Cells are cubes (squares in 2-D) of edge `cell_size` over the bounding box of the current
// positions. Particles are bucketed by a counting sort that keeps index order inside a cell, and
// ForEachCandidate visits the (2 reach + 1)^Dim cells around a particle in lexicographic order,
// so the order of visits depends only on the positions: deterministic, with no unordered
// container. A search radius r needs cell_size >= r / reach: reach 1 with cells of the radius
// (27 cells in 3-D, 3^3 r^3 of candidates), or reach 2 with cells of half of it (125 cells,
// 2.5^3 r^3: 42 % fewer candidates to test).
//
// All arrays are sized by Reserve() (set-up); Bin() allocates nothing and reports, instead of
// growing, when the bounding box needs more cells than reserved.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "solver/core/types.hpp"

namespace forgetwin::solver {

enum class CellListStatus : std::uint8_t {
  kOk,
  kNonFinite,         // a position is NaN or infinite
  kCapacityExceeded,  // the bounding box needs more cells than Reserve() allowed
};

template <typename S, int Dim>
class CellList {
 public:
  // Set-up (allocates): room for `particles` particles and at most `cells` cells; `reach` cells
  // on each side are searched.
  void Reserve(std::size_t particles, std::size_t cells, int reach = 1) {
    reach_ = reach;
    cell_capacity_ = cells;
    begin_.assign(cells + 1, 0);
    fill_.assign(cells, 0);
    items_.assign(particles, 0);
    cell_of_.assign(particles, 0);
  }

  std::size_t cell_capacity() const { return cell_capacity_; }
  // Number of cells of the last successful Bin().
  std::size_t cell_count() const { return cells_; }

  // Number of cells of edge cell_size [m] that the bounding box of x needs, as a real number so
  // that a body flung far away cannot overflow an integer; NaN if a position is not finite.
  // lo and hi receive the bounding box [m].
  static S CellsNeeded(const std::vector<Vec<S, Dim>>& x, S cell_size, Vec<S, Dim>& lo,
                       Vec<S, Dim>& hi) {
    lo = hi = x.front();
    for (const auto& p : x) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    if (!lo.allFinite() || !hi.allFinite()) return std::numeric_limits<S>::quiet_NaN();
    S cells = S(1);
    for (int a = 0; a < Dim; ++a)
      cells *= floor((hi[a] - lo[a]) / cell_size) + S(1);
    return cells;
  }

  // Buckets the positions x [m] into cells of edge cell_size [m]. Allocation-free.
  CellListStatus Bin(const std::vector<Vec<S, Dim>>& x, S cell_size) {
    cell_size_ = cell_size;
    Vec<S, Dim> hi;
    const S needed = CellsNeeded(x, cell_size, lo_, hi);
    if (isnan(needed)) return CellListStatus::kNonFinite;
    if (needed > S(cell_capacity_)) return CellListStatus::kCapacityExceeded;
    cells_ = 1;
    for (int a = 0; a < Dim; ++a) {
      dims_[a] = static_cast<int>(floor((hi[a] - lo_[a]) / cell_size_)) + 1;
      cells_ *= static_cast<std::size_t>(dims_[a]);
    }
    std::fill(begin_.begin(), begin_.begin() + static_cast<std::ptrdiff_t>(cells_ + 1), 0u);
    for (std::size_t i = 0; i < x.size(); ++i) {
      cell_of_[i] = static_cast<std::uint32_t>(Flat(CellOf(x[i])));
      ++begin_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < cells_; ++c)
      begin_[c + 1] += begin_[c];
    std::copy(begin_.begin(), begin_.begin() + static_cast<std::ptrdiff_t>(cells_), fill_.begin());
    for (std::size_t i = 0; i < x.size(); ++i) {
      items_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
    }
    return CellListStatus::kOk;
  }

  // Calls visit(j) for every particle j (itself included) in the (2 reach + 1)^Dim cells around
  // the cell of position y (one of the binned positions), cells in lexicographic order, j
  // ascending inside a cell.
  template <typename Visit>
  void ForEachCandidate(const Vec<S, Dim>& y, Visit&& visit) const {
    const auto c = CellOf(y);
    std::array<int, 3> from{0, 0, 0}, to{0, 0, 0};
    for (int a = 0; a < Dim; ++a) {
      from[a] = c[a] > reach_ ? c[a] - reach_ : 0;
      to[a] = c[a] + reach_ < dims_[a] ? c[a] + reach_ : dims_[a] - 1;
    }
    for (int k = from[2]; k <= to[2]; ++k) {
      for (int j = from[1]; j <= to[1]; ++j) {
        // Consecutive cells along x are contiguous in items_: one run per (j, k).
        const std::size_t first = Flat({from[0], j, k}), last = Flat({to[0], j, k});
        for (std::uint32_t q = begin_[first]; q < begin_[last + 1]; ++q)
          visit(items_[q]);
      }
    }
  }

 private:
  std::array<int, 3> CellOf(const Vec<S, Dim>& y) const {
    std::array<int, 3> c{0, 0, 0};
    for (int a = 0; a < Dim; ++a) {
      const int t = static_cast<int>(floor((y[a] - lo_[a]) / cell_size_));
      c[a] = t < 0 ? 0 : (t >= dims_[a] ? dims_[a] - 1 : t);
    }
    return c;
  }
  std::size_t Flat(const std::array<int, 3>& c) const {
    std::size_t f = 0;
    for (int a = Dim - 1; a >= 0; --a) {
      f = f * static_cast<std::size_t>(dims_[a]) + static_cast<std::size_t>(c[a]);
    }
    return f;
  }

  S cell_size_ = S(1);
  Vec<S, Dim> lo_ = Vec<S, Dim>::Zero();
  std::array<int, 3> dims_{1, 1, 1};
  std::size_t cells_ = 0, cell_capacity_ = 0;
  int reach_ = 1;
  std::vector<std::uint32_t> begin_;  // CSR offsets per cell, cells_ + 1 used
  std::vector<std::uint32_t> fill_;   // counting-sort cursor per cell
  std::vector<std::uint32_t> items_;  // particle indices grouped by cell, ascending in each
  std::vector<std::uint32_t> cell_of_;
};

}  // namespace forgetwin::solver
