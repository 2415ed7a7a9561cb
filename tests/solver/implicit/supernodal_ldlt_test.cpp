// SupernodalLdlt against Eigen's SimplicialLDLT (through FixedPatternLdlt, the factorisation it
// replaces): solutions and pivots on a grid like the press model's tangent, a random SPD matrix
// and an indefinite one, with and without relaxed supernodes; zero pivots; no allocation in
// Factorise and SolveInPlace; the same bits from two factorisations (issue 12).
#include "solver/implicit/supernodal_ldlt.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include <Eigen/OrderingMethods>

#include "solver/implicit/fixed_pattern_ldlt.hpp"
#include "tests/support/heap_guard.hpp"

namespace forgetwin::solver {
namespace {

using Matrix = SupernodalLdlt::Matrix;
using Triplets = std::vector<Eigen::Triplet<double, int>>;

// The upper triangle of the symmetric matrix with the entries `full` (both triangles), in an
// AMD order as the press model uses.
Matrix OrderedUpper(int n, const Triplets& full) {
  Matrix symmetric(n, n);
  symmetric.setFromTriplets(full.begin(), full.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> inverse;
  Eigen::AMDOrdering<int> amd;
  amd(symmetric, inverse);
  const Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> perm = inverse.inverse();
  Triplets upper;
  for (const auto& e : full) {
    const int r = perm.indices()[e.row()], c = perm.indices()[e.col()];
    if (r <= c) upper.emplace_back(r, c, e.value());
  }
  Matrix result(n, n);
  result.setFromTriplets(upper.begin(), upper.end());
  result.makeCompressed();
  return result;
}

// Adds the symmetric pair (r, c), (c, r) with value v (once for r == c).
void AddSymmetric(Triplets& full, int r, int c, double v) {
  full.emplace_back(r, c, v);
  if (r != c) full.emplace_back(c, r, v);
}

// A 2-D grid of nx x ny nodes, 2 dofs each, coupled to the nodes up to two away in each
// direction by 2x2 blocks (the press model's second-neighbour pattern); diagonally dominant with
// diagonal signs `sign(dof)`.
template <typename Sign>
Matrix GridMatrix(int nx, int ny, Sign&& sign) {
  const int n = 2 * nx * ny;
  Triplets full;
  std::vector<double> row_sum(static_cast<std::size_t>(n), 0.0);
  auto node = [nx](int x, int y) { return y * nx + x; };
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          const int x2 = x + dx, y2 = y + dy;
          if (x2 < 0 || x2 >= nx || y2 < 0 || y2 >= ny || node(x2, y2) <= node(x, y)) continue;
          for (int a = 0; a < 2; ++a) {
            for (int b = 0; b < 2; ++b) {
              const double v = -(a == b ? 1.0 : 0.3) / (1.0 + dx * dx + dy * dy);
              const int r = 2 * node(x, y) + a, c = 2 * node(x2, y2) + b;
              AddSymmetric(full, r, c, v);
              row_sum[static_cast<std::size_t>(r)] += std::abs(v);
              row_sum[static_cast<std::size_t>(c)] += std::abs(v);
            }
          }
        }
      }
    }
  }
  for (int d = 0; d < n; ++d) {
    const double coupling = 0.2 * (d % 2 == 0 ? 1.0 : -1.0);  // inside each node's block
    if (d % 2 == 0) AddSymmetric(full, d, d + 1, coupling);
    AddSymmetric(full, d, d, sign(d) * (row_sum[static_cast<std::size_t>(d)] + 0.5));
  }
  return OrderedUpper(n, full);
}

// A random symmetric matrix with about `per_row` off-diagonal entries a row, diagonally dominant
// with diagonal signs `sign(row)`.
template <typename Sign>
Matrix RandomMatrix(int n, int per_row, unsigned seed, Sign&& sign) {
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> column(0, n - 1);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  Triplets full;
  std::vector<double> row_sum(static_cast<std::size_t>(n), 0.0);
  for (int r = 0; r < n; ++r) {
    for (int k = 0; k < per_row / 2; ++k) {
      const int c = column(random);
      if (c == r) continue;
      const double v = value(random);
      AddSymmetric(full, r, c, v);
      row_sum[static_cast<std::size_t>(r)] += std::abs(v);
      row_sum[static_cast<std::size_t>(c)] += std::abs(v);
    }
  }
  for (int d = 0; d < n; ++d)
    AddSymmetric(full, d, d, sign(d) * (row_sum[static_cast<std::size_t>(d)] + 0.1));
  return OrderedUpper(n, full);  // setFromTriplets sums the duplicates
}

double Positive(int) {
  return 1.0;
}
// Mixed signs: a quarter of the diagonal negative.
double Mixed(int d) {
  return d % 4 == 1 ? -1.0 : 1.0;
}

Eigen::VectorXd RightHandSide(int n) {
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i)
    b[i] = std::sin(0.37 * i) + 0.1;
  return b;
}

class SupernodalLdltTest : public ::testing::TestWithParam<double> {};

// Solution and pivots against SimplicialLDLT on the same (ordered) matrix.
void ExpectMatchesSimplicial(const Matrix& upper, double relax) {
  FixedPatternLdlt reference;
  reference.Analyse(upper);
  ASSERT_TRUE(reference.Factorise(upper));
  SupernodalLdlt ldlt(relax);
  ldlt.Analyse(upper);
  ASSERT_TRUE(ldlt.Factorise(upper));
  const int n = static_cast<int>(upper.cols());
  Eigen::VectorXd expected = RightHandSide(n), x = expected;
  reference.SolveInPlace(expected);
  ldlt.SolveInPlace(x);
  EXPECT_LE((x - expected).norm(), 1e-12 * expected.norm());
  EXPECT_NEAR(ldlt.MinPivot(), reference.MinPivot(), 1e-12 * std::abs(reference.MinPivot()));
  EXPECT_NEAR(ldlt.MaxPivot(), reference.MaxPivot(), 1e-12 * std::abs(reference.MaxPivot()));
  EXPECT_LT(ldlt.supernodes(), n);  // some columns are grouped
}

TEST_P(SupernodalLdltTest, GridWithSecondNeighboursMatchesSimplicial) {
  ExpectMatchesSimplicial(GridMatrix(12, 9, Positive), GetParam());
}

TEST_P(SupernodalLdltTest, RandomSpdMatchesSimplicial) {
  ExpectMatchesSimplicial(RandomMatrix(300, 8, 12345u, Positive), GetParam());
}

TEST_P(SupernodalLdltTest, IndefiniteMatchesSimplicialAndHasPivotsOfBothSigns) {
  for (const Matrix& upper : {GridMatrix(10, 10, Mixed), RandomMatrix(250, 6, 777u, Mixed)}) {
    ExpectMatchesSimplicial(upper, GetParam());
    SupernodalLdlt ldlt(GetParam());
    ldlt.Analyse(upper);
    ASSERT_TRUE(ldlt.Factorise(upper));
    EXPECT_LT(ldlt.MinPivot(), 0.0);
    EXPECT_GT(ldlt.MaxPivot(), 0.0);
  }
}

TEST_P(SupernodalLdltTest, ZeroPivotReturnsFalse) {
  // A zero on the diagonal, and a pivot that becomes exactly zero: [[1, 1], [1, 1]] in one block.
  Matrix upper = GridMatrix(6, 6, Positive);
  SupernodalLdlt ldlt(GetParam());
  ldlt.Analyse(upper);
  ASSERT_TRUE(ldlt.Factorise(upper));
  upper.coeffRef(0, 0) = 0.0;
  EXPECT_FALSE(ldlt.Factorise(upper));
  Matrix singular(3, 3);
  Triplets entries = {{0, 0, 1.0}, {0, 1, 1.0}, {1, 1, 1.0}, {1, 2, 0.5}, {2, 2, 2.0}};
  singular.setFromTriplets(entries.begin(), entries.end());
  singular.makeCompressed();
  SupernodalLdlt small(GetParam());
  small.Analyse(singular);
  EXPECT_FALSE(small.Factorise(singular));
}

TEST_P(SupernodalLdltTest, FactoriseAndSolveAllocateNothingAndRepeatBitForBit) {
  const Matrix upper = GridMatrix(16, 16, Mixed);
  SupernodalLdlt ldlt(GetParam());
  ldlt.Analyse(upper);
  const int n = static_cast<int>(upper.cols());
  Eigen::VectorXd first = RightHandSide(n), second = first;
  const std::int64_t before = test::ProcessAllocationCount();
  const bool ok = ldlt.Factorise(upper);
  ldlt.SolveInPlace(first);
  const bool again = ldlt.Factorise(upper);
  ldlt.SolveInPlace(second);
  EXPECT_EQ(test::ProcessAllocationCount(), before);
  ASSERT_TRUE(ok && again);
  EXPECT_EQ(std::memcmp(first.data(), second.data(), sizeof(double) * first.size()), 0);
}

// 0: fundamental supernodes; 0.3: relaxed with up to 30 % explicit zeros.
INSTANTIATE_TEST_SUITE_P(Relaxation, SupernodalLdltTest, ::testing::Values(0.0, 0.3));

}  // namespace
}  // namespace forgetwin::solver
