// The fixed-point scalar (solver/scalar/fixed_point.hpp): rounding, saturation and its sticky
// status, Eigen's small matrices, and each elementary function against long double over the
// ranges the flow laws use, within the bound stated in the header (issue 13).
#include "solver/scalar/fixed_point.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

namespace forgetwin::solver {
namespace {

constexpr long double kUlp = 0x1p-32L;

long double L(Fixed x) {
  return static_cast<long double>(x);
}

// |x - exact| in units of the resolution 2^-32.
double Ulps(Fixed x, long double exact) {
  return static_cast<double>(std::fabs(L(x) - exact) / kUlp);
}

TEST(FixedPoint, ConversionRoundsToNearestTiesAwayFromZero) {
  EXPECT_EQ(Fixed(1.0).raw(), Fixed::kOneRaw);
  EXPECT_EQ(Fixed(0x1p-33).raw(), 1);  // half an ulp: away from zero
  EXPECT_EQ(Fixed(-0x1p-33).raw(), -1);
  EXPECT_EQ(Fixed(0x1p-34).raw(), 0);  // a quarter: down
  EXPECT_EQ(Fixed(3 * 0x1p-34).raw(), 1);
  EXPECT_EQ(Fixed(-2.5).raw(), -5 * (Fixed::kOneRaw / 2));
  EXPECT_EQ(static_cast<double>(Fixed(12.7)), std::ldexp(std::round(12.7 * 0x1p32), -32));
}

TEST(FixedPoint, ProductAndQuotientRoundToNearestAndAreSignSymmetric) {
  const Fixed a = Fixed::FromRaw(3), half = Fixed(0.5);
  EXPECT_EQ((a * half).raw(), 2);      // 1.5 raw: away from zero
  EXPECT_EQ(((-a) * half).raw(), -2);  // the mirror of it
  EXPECT_EQ((Fixed(1) / Fixed(3)).raw(), (Fixed::kOneRaw + 1) / 3);
  EXPECT_EQ((Fixed(-1) / Fixed(3)).raw(), -((Fixed::kOneRaw + 1) / 3));
  const Fixed x(1234.5678), y(-0.000321);
  EXPECT_EQ((-x * y).raw(), -(x * y).raw());
  EXPECT_LE(Ulps(x * y, L(x) * L(y)), 0.5);
  EXPECT_LE(Ulps(x / y, L(x) / L(y)), 0.5);
}

TEST(FixedPoint, OverflowSaturatesAndRaisesTheStickyStatusWithTheQuantity) {
  ClearFixedStatus();
  SetFixedQuantity("test quantity");
  const Fixed big(2e9);
  EXPECT_FALSE(FixedStatus().overflow);
  const Fixed sum = big + big;
  EXPECT_EQ(sum.raw(), Fixed::kMaxRaw);
  EXPECT_FALSE(isfinite(sum));
  ASSERT_TRUE(FixedStatus().overflow);
  EXPECT_EQ(std::string(FixedStatus().operation), "addition");
  EXPECT_EQ(std::string(FixedStatus().quantity), "test quantity");
  // Sticky: a later overflow does not overwrite the first.
  (void)(big * big);
  EXPECT_EQ(std::string(FixedStatus().operation), "addition");
  EXPECT_EQ(((-big) * big).raw(), -Fixed::kMaxRaw);
  ClearFixedStatus();
  EXPECT_EQ((Fixed(1) / Fixed()).raw(), Fixed::kMaxRaw);
  EXPECT_EQ(std::string(FixedStatus().operation), "division by zero");
  ClearFixedStatus();
  (void)Fixed(7e10);  // E in Pa does not fit: the reason for the mm-ms-g units
  EXPECT_EQ(std::string(FixedStatus().operation), "conversion from floating point");
  ClearFixedStatus();
  (void)log(Fixed(0));
  EXPECT_TRUE(FixedStatus().overflow);
  ClearFixedStatus();
}

TEST(FixedPoint, EigenSmallMatricesDeterminantAndInverse) {
  Eigen::Matrix<Fixed, 3, 3> F;
  F << Fixed(1.1), Fixed(0.05), Fixed(0), Fixed(-0.02), Fixed(0.9), Fixed(0.01), Fixed(0),
      Fixed(0.03), Fixed(1.2);
  const Eigen::Matrix<long double, 3, 3> Fl = F.unaryExpr([](Fixed v) { return L(v); });
  const long double det = Fl.determinant();
  EXPECT_LE(Ulps(F.determinant(), det), 8);
  const Eigen::Matrix<Fixed, 3, 3> identity = F * F.inverse();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_LE(Ulps(identity(r, c), r == c ? 1.0L : 0.0L), 16) << r << c;
  Eigen::Matrix<Fixed, 2, 2> m;
  m << Fixed(3), Fixed(1), Fixed(1), Fixed(2);
  EXPECT_EQ(m.determinant(), Fixed(5));
  EXPECT_LE(Ulps(m.inverse()(0, 0), 0.4L), 0.5);
  const Eigen::Matrix<Fixed, 3, 1> v(Fixed(3), Fixed(4), Fixed(12));
  EXPECT_EQ(v.norm(), Fixed(13));
}

// Largest error of f against the long double reference g over n points of [lo, hi], in ulps,
// after subtracting the stated relative part rel |g|.
double WorstUlps(const std::function<Fixed(Fixed)>& f,
                 const std::function<long double(long double)>& g, double lo, double hi,
                 long double rel, int n = 4001) {
  double worst = 0;
  for (int k = 0; k < n; ++k) {
    const Fixed x(lo + (hi - lo) * k / (n - 1));
    const long double exact = g(L(x));
    const long double err = std::fabs(L(f(x)) - exact) - rel * std::fabs(exact);
    worst = std::max(worst, static_cast<double>(err / kUlp));
  }
  return worst;
}

TEST(FixedPoint, SqrtAndCbrtAreCorrectlyRounded) {
  auto s = [](Fixed x) { return sqrt(x); };
  auto c = [](Fixed x) { return cbrt(x); };
  EXPECT_LE(WorstUlps(
                s, [](long double x) { return std::sqrt(x); }, 0, 4, 0),
            0.5 + 1e-6);
  EXPECT_LE(WorstUlps(
                s, [](long double x) { return std::sqrt(x); }, 1, 2e9, 0),
            0.5 + 1e-6);
  EXPECT_LE(WorstUlps(
                c, [](long double x) { return std::cbrt(x); }, -3, 3, 0),
            0.5 + 1e-6);
  EXPECT_LE(WorstUlps(
                c, [](long double x) { return std::cbrt(x); }, 0.5, 2e9, 0),
            0.5 + 1e-6);
}

TEST(FixedPoint, ExpAndExpm1WithinTheStatedBound) {
  // The flow laws: Hensel-Spittel's exp(ln sigma) up to ln(1e3 MPa), Zener-Hollomon's exp(y)
  // up to 20, the ln-Z shift exp(+-5), Johnson-Cook's expm1 of m ln T* in [-1, 0].
  const long double rel = 0x1p-57L;
  auto e = [](Fixed x) { return exp(x); };
  auto em1 = [](Fixed x) { return expm1(x); };
  EXPECT_LE(WorstUlps(
                e, [](long double x) { return std::exp(x); }, -23, 21.4, rel),
            0.5 + 1e-3);
  EXPECT_LE(WorstUlps(
                em1, [](long double x) { return std::expm1(x); }, -23, 21.4, rel),
            0.5 + 1e-3);
  EXPECT_LE(WorstUlps(
                em1, [](long double x) { return std::expm1(x); }, -1, 0, rel),
            0.5 + 1e-3);
  EXPECT_EQ(exp(Fixed()), Fixed(1));
  ClearFixedStatus();
  (void)exp(Fixed(21.5));  // e^21.5 > 2^31
  EXPECT_TRUE(FixedStatus().overflow);
  ClearFixedStatus();
}

TEST(FixedPoint, LogLog1pAndAsinhWithinTheStatedBound) {
  auto l = [](Fixed x) { return log(x); };
  auto l1 = [](Fixed x) { return log1p(x); };
  auto as = [](Fixed x) { return asinh(x); };
  const double bound = 0.5 + 0x1p-58 / 0x1p-32 + 1e-3;
  EXPECT_LE(WorstUlps(
                l, [](long double x) { return std::log(x); }, 1e-6, 2, 0),
            bound);
  EXPECT_LE(WorstUlps(
                l, [](long double x) { return std::log(x); }, 1, 2e9, 0),
            bound);
  EXPECT_LE(WorstUlps(
                l1, [](long double x) { return std::log1p(x); }, -0.999, 1, 0),
            bound);
  EXPECT_LE(WorstUlps(
                as, [](long double x) { return std::asinh(x); }, -10, 10, 0),
            bound);
  EXPECT_LE(WorstUlps(
                as, [](long double x) { return std::asinh(x); }, 1, 5e8, 0),
            bound);
  // Smallest and largest arguments.
  EXPECT_LE(Ulps(log(Fixed::FromRaw(1)), -32 * std::log(2.0L)), 0.5);
  EXPECT_LE(Ulps(log(Fixed::FromRaw(Fixed::kMaxRaw - 1)), 31 * std::log(2.0L)), 0.5);
}

TEST(FixedPoint, PowWithinTheStatedBound) {
  // Johnson-Cook's eps^n, n = 0.5088, over the plastic strains of a forging. The reference
  // takes the same (rounded) exponent and base.
  const Fixed n(0.5088), base(1.7);
  auto p = [n](Fixed x) { return pow(x, n); };
  const long double rel = 0x1p-54L * 2;
  EXPECT_LE(WorstUlps(
                p, [n](long double x) { return std::pow(x, L(n)); }, 1e-6, 3, rel),
            0.5 + 1e-3);
  auto q = [base](Fixed x) { return pow(base, x); };
  EXPECT_LE(WorstUlps(
                q, [base](long double x) { return std::pow(L(base), x); }, -30, 30, rel * 31),
            0.5 + 1e-3);
  EXPECT_EQ(pow(Fixed(), Fixed(0.5)), Fixed());
  EXPECT_EQ(pow(Fixed(4), Fixed(0.5)), Fixed(2));
}

TEST(FixedPoint, RoundingFunctionsFollowTheStandardOnes) {
  for (double x : {-2.5, -2.0, -1.75, -0.5, -0.25, 0.0, 0.25, 0.5, 1.5, 2.0, 1e6 + 0.5}) {
    EXPECT_EQ(static_cast<double>(floor(Fixed(x))), std::floor(x)) << x;
    EXPECT_EQ(static_cast<double>(ceil(Fixed(x))), std::ceil(x)) << x;
    EXPECT_EQ(static_cast<double>(round(Fixed(x))), std::round(x)) << x;
    EXPECT_EQ(static_cast<double>(trunc(Fixed(x))), std::trunc(x)) << x;
    EXPECT_EQ(static_cast<std::int64_t>(Fixed(x)), static_cast<std::int64_t>(x)) << x;
  }
}

}  // namespace
}  // namespace forgetwin::solver
