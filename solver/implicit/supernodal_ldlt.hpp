// A supernodal sparse LDL^T factorisation of a fixed pattern (issue 12), the drop-in successor of
// FixedPatternLdlt (the same interface) for the implicit press model's tangent.
//
// Columns of L with the same structure below their diagonal block (each particle's Dim dofs, and
// the chains that the fill-reducing order makes) are grouped into supernodes and stored as dense
// column-major panels, so that the numeric work is dense loops over contiguous memory instead of
// the scalar, indirectly indexed up-looking sweep of SimplicialLDLT. Analyse() does the symbolic
// work once (Davis, "Direct Methods for Sparse Linear Systems", 2006: the elimination tree, ch.
// 4.1, the row subtrees that give the column counts and structure, ch. 4.2-4.4, fundamental
// supernodes, optionally relaxed by merging a child into its parent with explicit zeros) and sizes
// every buffer; Factorise() is numeric only: a right-looking supernodal LDL^T (each panel factored
// in place, left-looking across its columns, then its Schur complement scattered into its
// ancestors through relative indices computed in Analyse), without pivoting, allocation-free, and
// deterministic (one thread, every sum in a fixed order). The matrix may be indefinite: the
// pivots' signs tell it (MinPivot, MaxPivot).
//
// On the press model's tangents (tests/bench/press_bench.cpp, BM_FactoriseTangent and
// BM_SolveTangent, one core): 1,025 unknowns, 167 supernodes, 3.0 ms per factorisation against
// 9-10 ms for SimplicialLDLT, 0.23 ms per solve against 0.42 ms; 4,097 unknowns, 397 supernodes,
// 46-50 ms against 170-180 ms, 2.0-2.5 ms against 4.4 ms. Relaxed amalgamation (5-10 % explicit
// zeros) made no difference that the (noisy, shared) machine resolved; 20-30 % made it slower.
//
// As FixedPatternLdlt: the caller orders the unknowns itself and hands in the upper triangle,
// column-major, in that order, always with the pattern given to Analyse.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace forgetwin::solver {

class SupernodalLdlt {
 public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  // Relaxed amalgamation: a supernode is merged into its parent when the merged panel would be at
  // most this fraction explicit zeros (0: fundamental supernodes only) [-].
  explicit SupernodalLdlt(double relax_zero_fraction = 0.0)
      : relax_zero_fraction_(relax_zero_fraction) {}

  // Symbolic analysis of the pattern of `upper` (a compressed upper triangle with every diagonal
  // entry present); sizes all storage (allocates; once).
  void Analyse(const Matrix& upper);
  // Numeric factorisation of a matrix with the analysed pattern. Allocation-free. Returns false
  // on a zero pivot (the factor is then unusable), or when the number of entries is not the
  // analysed one.
  bool Factorise(const Matrix& upper);
  // Smallest and largest pivot of D (their signs tell an indefinite matrix).
  double MinPivot() const { return pivot_.minCoeff(); }
  double MaxPivot() const { return pivot_.maxCoeff(); }
  // b <- A^-1 b: L y = b, D z = y, L^T x = z on the panels. Allocation-free.
  void SolveInPlace(Eigen::VectorXd& b) const;

  // Shape of the factor, for tests and benchmarks.
  int supernodes() const { return static_cast<int>(col_begin_.size()) - 1; }
  // Entries of the panels (the strict upper part of the diagonal blocks and the explicit zeros
  // of relaxed supernodes included).
  std::int64_t stored_entries() const { return static_cast<std::int64_t>(value_.size()); }

 private:
  // The rows of supernode s's below-diagonal part [begin, end) that fall in supernode `target`,
  // and where the relative indices of rows begin.. (to the panel's end) into target's panel are.
  struct Segment {
    int target = 0;
    int begin = 0, end = 0;  // local row positions in the source panel
    std::int64_t relative = 0;
    bool contiguous = false;  // the rows land on consecutive rows of the target panel
  };

  // Symbolic steps of Analyse.
  void BuildEliminationTree(const Matrix& upper);
  void FindSupernodes(const Matrix& upper);
  void RelaxSupernodes();
  void BuildPanels(const Matrix& upper);
  void BuildSegments();
  // Numeric steps of Factorise: panel s factored in place; its Schur complement subtracted from
  // its ancestors.
  bool FactorPanel(int s);
  void UpdateAncestors(int s);

  int Rows(int s) const { return row_begin_[s + 1] - row_begin_[s]; }
  int Width(int s) const { return col_begin_[s + 1] - col_begin_[s]; }
  double* Panel(int s) { return value_.data() + value_begin_[s]; }
  const double* Panel(int s) const { return value_.data() + value_begin_[s]; }

  double relax_zero_fraction_ = 0;
  int n_ = 0;
  std::vector<int> parent_;  // elimination tree of the columns, -1 at a root
  // Below-diagonal structure of each column's L (the row subtrees), for the supernode pass.
  std::vector<std::vector<int>> column_rows_;
  // Supernodes: columns [col_begin_[s], col_begin_[s+1]); rows row_index_[row_begin_[s]..), the
  // diagonal block's columns first, then the rows below in increasing order; the panel Rows(s) x
  // Width(s), column-major, at value_begin_[s].
  std::vector<int> col_begin_;
  std::vector<int> supernode_of_;  // per column
  std::vector<int> row_begin_;
  std::vector<int> row_index_;
  std::vector<std::int64_t> value_begin_;
  std::vector<double> value_;
  Eigen::VectorXd pivot_;                  // D
  std::vector<std::int64_t> from_matrix_;  // value index in the panels of each entry of `upper`
  std::vector<int> segment_begin_;         // per supernode, into segment_
  std::vector<Segment> segment_;
  std::vector<int> relative_;        // row positions in the target panels
  std::vector<double> work_;         // one column of a Schur complement
  std::vector<double> coefficient_;  // D_c L(i, c) over one panel's columns c
  // The rows below one panel in a solve (scratch of the const SolveInPlace: one solve at a time).
  mutable std::vector<double> solve_work_;
};

}  // namespace forgetwin::solver
