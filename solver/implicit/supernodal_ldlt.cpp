#include "solver/implicit/supernodal_ldlt.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

namespace forgetwin::solver {

namespace {

// out[k] -= sum_c column_c[k] coefficient[c] for k in [0, length): `count` columns `stride`
// apart from `columns`. Eight (then four, two, one) columns at a time, summed pairwise as
// ((c0 + c1) + (c2 + c3)) + ..., so that out is read and written once per eight columns; a fixed
// order, and every loop over k independent (vectorisable without reassociation).
void SubtractColumns(const double* columns, std::ptrdiff_t stride, int count,
                     const double* coefficient, int length, double* out) {
  int c = 0;
  for (; c + 8 <= count; c += 8) {
    const double* c0 = columns + c * stride;
    const double* c1 = c0 + stride;
    const double* c2 = c1 + stride;
    const double* c3 = c2 + stride;
    const double* c4 = c3 + stride;
    const double* c5 = c4 + stride;
    const double* c6 = c5 + stride;
    const double* c7 = c6 + stride;
    const double* a = coefficient + c;
    for (int k = 0; k < length; ++k) {
      out[k] -= ((c0[k] * a[0] + c1[k] * a[1]) + (c2[k] * a[2] + c3[k] * a[3])) +
                ((c4[k] * a[4] + c5[k] * a[5]) + (c6[k] * a[6] + c7[k] * a[7]));
    }
  }
  for (; c + 4 <= count; c += 4) {
    const double* c0 = columns + c * stride;
    const double* c1 = c0 + stride;
    const double* c2 = c1 + stride;
    const double* c3 = c2 + stride;
    const double a0 = coefficient[c], a1 = coefficient[c + 1];
    const double a2 = coefficient[c + 2], a3 = coefficient[c + 3];
    for (int k = 0; k < length; ++k)
      out[k] -= (c0[k] * a0 + c1[k] * a1) + (c2[k] * a2 + c3[k] * a3);
  }
  for (; c + 2 <= count; c += 2) {
    const double* c0 = columns + c * stride;
    const double* c1 = c0 + stride;
    const double a0 = coefficient[c], a1 = coefficient[c + 1];
    for (int k = 0; k < length; ++k)
      out[k] -= c0[k] * a0 + c1[k] * a1;
  }
  for (; c < count; ++c) {
    const double* c0 = columns + c * stride;
    const double a0 = coefficient[c];
    for (int k = 0; k < length; ++k)
      out[k] -= c0[k] * a0;
  }
}

}  // namespace

void SupernodalLdlt::Analyse(const Matrix& upper) {
  if (upper.rows() != upper.cols() || !upper.isCompressed()) {
    throw std::invalid_argument("SupernodalLdlt: the matrix must be square and compressed");
  }
  n_ = static_cast<int>(upper.cols());
  BuildEliminationTree(upper);
  FindSupernodes(upper);
  if (relax_zero_fraction_ > 0) RelaxSupernodes();
  BuildPanels(upper);
  BuildSegments();
  column_rows_.clear();
  column_rows_.shrink_to_fit();
}

// Liu's algorithm with path compression on the upper triangle (Davis, cs_etree): column k's
// entries i < k are the row k of L's sources; k becomes the root of their subtrees.
void SupernodalLdlt::BuildEliminationTree(const Matrix& upper) {
  parent_.assign(static_cast<std::size_t>(n_), -1);
  std::vector<int> ancestor(static_cast<std::size_t>(n_), -1);
  const int* outer = upper.outerIndexPtr();
  const int* inner = upper.innerIndexPtr();
  for (int k = 0; k < n_; ++k) {
    for (int p = outer[k]; p < outer[k + 1]; ++p) {
      int i = inner[p];
      while (i != -1 && i < k) {
        const int next = ancestor[static_cast<std::size_t>(i)];
        ancestor[static_cast<std::size_t>(i)] = k;
        if (next == -1) parent_[static_cast<std::size_t>(i)] = k;
        i = next;
      }
    }
  }
}

// Row k of L is the union of the etree paths from each i < k with A(i, k) != 0 up to k (the row
// subtree, Davis ch. 4.2); walking them row by row lists every column's structure in increasing
// row order. Column j then continues the supernode of j - 1 when it is j - 1's parent and j - 1's
// structure is j's plus j itself (the fundamental supernodes' condition without the single-child
// one, which only matters for the assembly tree of a multifrontal method).
void SupernodalLdlt::FindSupernodes(const Matrix& upper) {
  column_rows_.assign(static_cast<std::size_t>(n_), {});
  std::vector<int> mark(static_cast<std::size_t>(n_), -1);
  const int* outer = upper.outerIndexPtr();
  const int* inner = upper.innerIndexPtr();
  for (int k = 0; k < n_; ++k) {
    mark[static_cast<std::size_t>(k)] = k;
    for (int p = outer[k]; p < outer[k + 1]; ++p) {
      for (int i = inner[p]; i < k && mark[static_cast<std::size_t>(i)] != k;
           i = parent_[static_cast<std::size_t>(i)]) {
        mark[static_cast<std::size_t>(i)] = k;
        column_rows_[static_cast<std::size_t>(i)].push_back(k);
      }
    }
  }
  col_begin_.assign(1, 0);
  for (int j = 1; j < n_; ++j) {
    const auto prev = static_cast<std::size_t>(j - 1);
    const bool continues =
        parent_[prev] == j &&
        column_rows_[prev].size() == column_rows_[static_cast<std::size_t>(j)].size() + 1;
    if (!continues) col_begin_.push_back(j);
  }
  col_begin_.push_back(n_);
}

// Greedy relaxed amalgamation: a run of supernodes, each the parent of the one before it and
// adjacent to it, is merged while the merged panel's lower trapezoid stays within the allowed
// share of explicit zeros. The merged structure is its columns plus the last column's rows
// below: each child's rows below its block are inside its parent's columns and structure.
void SupernodalLdlt::RelaxSupernodes() {
  auto true_entries = [this](int first, int end) {
    std::int64_t count = 0;
    for (int j = first; j < end; ++j)
      count += 1 + static_cast<std::int64_t>(column_rows_[static_cast<std::size_t>(j)].size());
    return count;
  };
  auto stored_entries = [this](int first, int end) {
    const std::int64_t width = end - first;
    const std::int64_t rows =
        width + static_cast<std::int64_t>(column_rows_[static_cast<std::size_t>(end - 1)].size());
    return width * rows - width * (width - 1) / 2;
  };
  std::vector<int> merged(1, 0);
  const int count = static_cast<int>(col_begin_.size()) - 1;
  for (int s = 1; s < count; ++s) {
    const int first = merged.back(), split = col_begin_[static_cast<std::size_t>(s)];
    const int end = col_begin_[static_cast<std::size_t>(s) + 1];
    const bool child = parent_[static_cast<std::size_t>(split - 1)] == split;
    const double zeros =
        static_cast<double>(stored_entries(first, end) - true_entries(first, end)) /
        static_cast<double>(stored_entries(first, end));
    if (!child || zeros > relax_zero_fraction_) merged.push_back(split);
  }
  merged.push_back(n_);
  col_begin_ = std::move(merged);
}

// Panel rows, value offsets, and where each entry of `upper` goes: A(i, j), i <= j, is L's
// column i, row j.
void SupernodalLdlt::BuildPanels(const Matrix& upper) {
  const int count = static_cast<int>(col_begin_.size()) - 1;
  supernode_of_.assign(static_cast<std::size_t>(n_), 0);
  row_begin_.assign(1, 0);
  row_index_.clear();
  value_begin_.assign(1, 0);
  std::size_t widest = 1;
  for (int s = 0; s < count; ++s) {
    const int first = col_begin_[static_cast<std::size_t>(s)];
    const int end = col_begin_[static_cast<std::size_t>(s) + 1];
    for (int j = first; j < end; ++j) {
      supernode_of_[static_cast<std::size_t>(j)] = s;
      row_index_.push_back(j);
    }
    const auto& below = column_rows_[static_cast<std::size_t>(end - 1)];
    row_index_.insert(row_index_.end(), below.begin(), below.end());
    row_begin_.push_back(static_cast<int>(row_index_.size()));
    widest = std::max(widest, static_cast<std::size_t>(Rows(s)));
    value_begin_.push_back(value_begin_.back() + static_cast<std::int64_t>(Rows(s)) *
                                                     static_cast<std::int64_t>(Width(s)));
  }
  value_.assign(static_cast<std::size_t>(value_begin_.back()), 0.0);
  pivot_.setZero(n_);
  work_.assign(widest, 0.0);
  coefficient_.assign(widest, 0.0);
  solve_work_.assign(widest, 0.0);
  from_matrix_.resize(static_cast<std::size_t>(upper.nonZeros()));
  const int* outer = upper.outerIndexPtr();
  const int* inner = upper.innerIndexPtr();
  for (int j = 0; j < n_; ++j) {
    for (int p = outer[j]; p < outer[j + 1]; ++p)
      from_matrix_[static_cast<std::size_t>(p)] = [&] {
        const int i = inner[p];
        const int s = supernode_of_[static_cast<std::size_t>(i)];
        const int* rows = row_index_.data() + row_begin_[static_cast<std::size_t>(s)];
        const int* at = std::lower_bound(rows, rows + Rows(s), j);
        if (i > j || at == rows + Rows(s) || *at != j) {
          throw std::logic_error("SupernodalLdlt: entry (" + std::to_string(i) + ", " +
                                 std::to_string(j) + ") is outside the factor's structure");
        }
        return value_begin_[static_cast<std::size_t>(s)] +
               static_cast<std::int64_t>(i - col_begin_[static_cast<std::size_t>(s)]) * Rows(s) +
               (at - rows);
      }();
  }
}

// The rows below each panel's block, cut into runs that fall in one target supernode, with the
// positions of every row from the run's start to the panel's end in the target's panel (they are
// all there: L's column of a row r of the run holds every later row of the source).
void SupernodalLdlt::BuildSegments() {
  const int count = supernodes();
  segment_begin_.assign(1, 0);
  segment_.clear();
  relative_.clear();
  for (int s = 0; s < count; ++s) {
    const int* rows = row_index_.data() + row_begin_[static_cast<std::size_t>(s)];
    for (int k = Width(s); k < Rows(s);) {
      Segment segment;
      segment.target = supernode_of_[static_cast<std::size_t>(rows[k])];
      segment.begin = k;
      while (k < Rows(s) && supernode_of_[static_cast<std::size_t>(rows[k])] == segment.target)
        ++k;
      segment.end = k;
      segment.relative = static_cast<std::int64_t>(relative_.size());
      const int* target_rows =
          row_index_.data() + row_begin_[static_cast<std::size_t>(segment.target)];
      const int target_count = Rows(segment.target);
      for (int r = segment.begin; r < Rows(s); ++r) {
        const int* at = std::lower_bound(target_rows, target_rows + target_count, rows[r]);
        if (at == target_rows + target_count || *at != rows[r]) {
          throw std::logic_error("SupernodalLdlt: a Schur complement row is outside its target");
        }
        relative_.push_back(static_cast<int>(at - target_rows));
      }
      segment.contiguous = true;
      for (int r = segment.begin; r < Rows(s); ++r) {
        const std::size_t at = static_cast<std::size_t>(segment.relative + (r - segment.begin));
        segment.contiguous =
            segment.contiguous &&
            relative_[at] ==
                relative_[static_cast<std::size_t>(segment.relative)] + (r - segment.begin);
      }
      segment_.push_back(segment);
    }
    segment_begin_.push_back(static_cast<int>(segment_.size()));
  }
}

bool SupernodalLdlt::Factorise(const Matrix& upper) {
  if (static_cast<std::size_t>(upper.nonZeros()) != from_matrix_.size()) return false;
  std::fill(value_.begin(), value_.end(), 0.0);
  const double* a = upper.valuePtr();
  for (std::size_t p = 0; p < from_matrix_.size(); ++p)
    value_[static_cast<std::size_t>(from_matrix_[p])] = a[p];
  for (int s = 0; s < supernodes(); ++s) {
    if (!FactorPanel(s)) return false;
    UpdateAncestors(s);
  }
  return true;
}

// Dense left-looking LDL^T of the panel (its block and the rows below at once): column j loses
// sum_{c<j} L(:, c) D_c L(j, c) from row j down, then its pivot d is taken and it is divided by d.
bool SupernodalLdlt::FactorPanel(int s) {
  const int rows = Rows(s), width = Width(s);
  const int first = col_begin_[static_cast<std::size_t>(s)];
  double* panel = Panel(s);
  double* coefficient = coefficient_.data();
  for (int j = 0; j < width; ++j) {
    double* column = panel + static_cast<std::ptrdiff_t>(j) * rows;
    for (int c = 0; c < j; ++c)
      coefficient[c] = pivot_[first + c] * panel[static_cast<std::ptrdiff_t>(c) * rows + j];
    SubtractColumns(panel + j, rows, j, coefficient, rows - j, column + j);
    const double d = column[j];
    if (d == 0.0) return false;
    pivot_[first + j] = d;
    for (int k = j + 1; k < rows; ++k)
      column[k] /= d;
  }
  return true;
}

// Schur complement of panel s, L21 D L21^T, one column at a time: column i (a row of L21) is
// sum_c L21(k, c) D_c L21(i, c) for the rows k >= i, subtracted from the target panel directly
// where the rows land on consecutive target rows, else summed into work_ (negated) and scattered
// through the relative indices.
void SupernodalLdlt::UpdateAncestors(int s) {
  const int rows = Rows(s), width = Width(s);
  const int first = col_begin_[static_cast<std::size_t>(s)];
  const double* panel = Panel(s);
  const int* row = row_index_.data() + row_begin_[static_cast<std::size_t>(s)];
  double* work = work_.data();
  double* coefficient = coefficient_.data();
  for (int g = segment_begin_[static_cast<std::size_t>(s)];
       g < segment_begin_[static_cast<std::size_t>(s) + 1]; ++g) {
    const Segment& segment = segment_[static_cast<std::size_t>(g)];
    const int t = segment.target;
    const int target_rows = Rows(t), target_first = col_begin_[static_cast<std::size_t>(t)];
    double* target = Panel(t);
    for (int i = segment.begin; i < segment.end; ++i) {
      const int length = rows - i;
      for (int c = 0; c < width; ++c)
        coefficient[c] = pivot_[first + c] * panel[static_cast<std::ptrdiff_t>(c) * rows + i];
      double* target_column =
          target + static_cast<std::ptrdiff_t>(row[i] - target_first) * target_rows;
      const int* relative =
          relative_.data() + segment.relative + static_cast<std::ptrdiff_t>(i - segment.begin);
      if (segment.contiguous) {
        SubtractColumns(panel + i, rows, width, coefficient, length, target_column + relative[0]);
        continue;
      }
      std::fill(work, work + length, 0.0);
      SubtractColumns(panel + i, rows, width, coefficient, length, work);
      for (int k = 0; k < length; ++k)
        target_column[relative[k]] += work[k];
    }
  }
}

// Per panel: the block's unit triangle by columns, then the rows below all at once (L21 times
// the block's solution summed into a work column, then scattered; gathered once for L21^T).
void SupernodalLdlt::SolveInPlace(Eigen::VectorXd& b) const {
  const int count = supernodes();
  double* x = b.data();
  double* below = solve_work_.data();
  for (int s = 0; s < count; ++s) {  // L y = b
    const int rows = Rows(s), width = Width(s);
    const int first = col_begin_[static_cast<std::size_t>(s)];
    const double* panel = Panel(s);
    const int* row = row_index_.data() + row_begin_[static_cast<std::size_t>(s)];
    for (int c = 0; c < width; ++c) {
      const double* column = panel + static_cast<std::ptrdiff_t>(c) * rows;
      for (int k = c + 1; k < width; ++k)
        x[first + k] -= column[k] * x[first + c];
    }
    std::fill(below, below + (rows - width), 0.0);
    SubtractColumns(panel + width, rows, width, x + first, rows - width, below);
    for (int k = width; k < rows; ++k)
      x[row[k]] += below[k - width];
  }
  b.array() /= pivot_.array();            // D z = y
  for (int s = count - 1; s >= 0; --s) {  // L^T x = z
    const int rows = Rows(s), width = Width(s);
    const int first = col_begin_[static_cast<std::size_t>(s)];
    const double* panel = Panel(s);
    const int* row = row_index_.data() + row_begin_[static_cast<std::size_t>(s)];
    for (int k = width; k < rows; ++k)
      below[k - width] = x[row[k]];
    for (int c = width - 1; c >= 0; --c) {
      const double* column = panel + static_cast<std::ptrdiff_t>(c) * rows;
      double sum = x[first + c];
      for (int k = c + 1; k < width; ++k)
        sum -= column[k] * x[first + k];
      for (int k = width; k < rows; ++k)
        sum -= column[k] * below[k - width];
      x[first + c] = sum;
    }
  }
}

}  // namespace forgetwin::solver
