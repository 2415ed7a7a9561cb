// A sparse LDL^T factorisation whose pattern is analysed once (issue 12). Eigen's SimplicialLDLT
// does the work; this wrapper only keeps its numeric factorisation from allocating: Eigen's
// factorize() builds a temporary matrix on every call, while factorize_preordered() works in the
// storage that the symbolic analysis sized. The caller orders the unknowns itself (a fill-reducing
// permutation computed once at start-up) and hands in the upper triangle, column-major, in that
// order, always with the same pattern. Solve() works in place on a vector of that order.
#pragma once

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace forgetwin::solver {

class FixedPatternLdlt
    : public Eigen::SimplicialLDLT<Eigen::SparseMatrix<double, Eigen::ColMajor, int>, Eigen::Upper,
                                   Eigen::NaturalOrdering<int>> {
 public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  // Symbolic analysis of the pattern of `upper` (allocates; once).
  void Analyse(const Matrix& upper) { analyzePattern_preordered(upper, true); }
  // Numeric factorisation of a matrix with the analysed pattern. Allocation-free. Returns false
  // on a zero pivot.
  bool Factorise(const Matrix& upper) {
    factorize_preordered<true>(upper);
    return info() == Eigen::Success;
  }
  // Smallest and largest pivot of D (their signs tell an indefinite matrix).
  double MinPivot() const { return m_diag.minCoeff(); }
  double MaxPivot() const { return m_diag.maxCoeff(); }
  // b <- A^-1 b: L y = b, D z = y, L^T x = z on the column-major unit lower factor (Eigen's
  // transposed triangular view copies the matrix, so the two sweeps are written out).
  // Allocation-free.
  void SolveInPlace(Eigen::VectorXd& b) const {
    const Matrix& L = matrixL().nestedExpression();
    const int* outer = L.outerIndexPtr();
    const int* inner = L.innerIndexPtr();
    const double* value = L.valuePtr();
    const int n = static_cast<int>(L.cols());
    for (int j = 0; j < n; ++j) {
      const double bj = b[j];
      for (int p = outer[j]; p < outer[j + 1]; ++p)
        b[inner[p]] -= value[p] * bj;
    }
    b.array() /= m_diag.array();  // (vectorD() returns a copy)
    for (int j = n - 1; j >= 0; --j) {
      double bj = b[j];
      for (int p = outer[j]; p < outer[j + 1]; ++p)
        bj -= value[p] * b[inner[p]];
      b[j] = bj;
    }
  }
};

}  // namespace forgetwin::solver
