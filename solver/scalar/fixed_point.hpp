// The fixed-point scalar of the solver (issue 13): the same bits on every compiler and CPU.
//
// Fixed is a two's-complement Q31.32 number: a signed 64-bit integer `raw` standing for
// raw * 2^-32, so the resolution is 2^-32 = 2.3e-10 and the range +-(2^31 - 2^-32) = +-2.1e9.
// Products and quotients are formed exactly in 128 bits (__int128, GCC and Clang on x86-64 and
// aarch64) and rounded to the nearest representable value, ties away from zero (so that
// -(a b) == (-a) b exactly: the mirror images of the symmetry planes stay exact mirrors).
// Nothing is undefined: a result outside the range saturates to +-(2^63 - 1) raw and raises the
// sticky status FixedStatus() (like IEEE's sticky overflow flag, per thread), which records the
// first operation that overflowed and the quantity the solver was computing (SetFixedQuantity).
// isfinite() is false for a saturated value, so the solvers' existing non-finite checks see it.
//
// The elementary functions (sqrt, cbrt, exp, log, pow, expm1, log1p, asinh) are integer
// algorithms, bit-identical by construction: range reduction by powers of two and ln 2, then a
// polynomial evaluated in Q2.62 (62 fraction bits) in 128-bit arithmetic, then one rounding to
// Q31.32. Their error bounds (checked against long double in tests/solver/scalar/):
//   sqrt, cbrt          correctly rounded: <= 0.5 ulp (ulp = 2^-32)
//   log, log1p, asinh   <= 0.5 ulp + 2^-58 absolute (the Q62 series and ln 2 terms)
//   exp, expm1          <= 0.5 ulp + 2^-57 |exp(x)| (relative in the Q62 mantissa, scaled by
//                       2^k: for large results that is more than an ulp, e.g. exp(20) ~ 5e8
//                       carries ~4e-9 absolute = 15 ulp)
//   pow(x, y)           exp(y ln x) with ln x kept in Q62: <= 0.5 ulp + 2^-54 |x^y| (1 + |y|)
//
// Units. One Q format has to hold every quantity of a press case, and SI does not fit (E = 7e10
// Pa needs 37 integer bits while a particle volume of 1e-9 m^3 needs 50 fraction bits), so the
// fixed-point solver runs in the mm-ms-g system, where force is the newton, stress the MPa and
// energy the mJ. The boundary (solver/scalar/model_units.hpp) converts SI doubles in and out;
// molar energies stay J/mol (only Q / (R T) appears). Ranges of the press cases (4-32 across,
// 12.7 x 25.4 mm billets, mass scaling to 1000 x the ram speed) against the format:
//
// clang-format off
//   quantity               unit        range in the cases       resolution 2^-32  note
//   position, dx, h        mm          0.4 .. 60                2.3e-10 mm
//   volume V0              mm^3        0.06 .. 600              2.3e-10 mm^3      >= 4e-9 rel.
//   velocity               mm/ms=m/s   0 .. 3 (the plate test)  2.3e-10 m/s
//   time, dt               ms          dt 1e-4 .. 1, t <= 1e6   2.3e-10 ms        dt >= 2e-6 rel.
//   density (scaled)       g/mm^3      1e-3 .. 2e4              2.3e-10           rubber 2e-7 rel.
//   mass (scaled)          g           1e-3 .. 1e7              2.3e-10 g
//   stress, E, lambda, mu  MPa         1e-4 .. 2.1e5            2.3e-10 MPa
//   strain rate            1/ms        1e-9 .. 1                2.3e-10 /ms       floors ~2e-1 rel.
//   force, load            N           0 .. 1e6                 2.3e-10 N
//   stiffness              N/mm        1e2 .. 1e9                                 release spring
//   energy, work           mJ          0 .. 2e6                 2.3e-10 mJ
//   energy density         MPa=mJ/mm^3 0 .. 500
//   temperature            K           273 .. 1200              2.3e-10 K
//   Q / R                  K           1e4 .. 5e4               (Q in J/mol, R in J/(mol K))
//   exp() arguments        -           <= 21.4 (exp(21.4) = 2e9), the flow laws' exponentials
// clang-format on
// The largest intermediate is the release spring of the top die (4 M A / dx, 5e8 N/mm at 32
// across); squares of stresses (|s|^2 in the return mapping) stay below 1e6 MPa^2. A quantity
// outside its range saturates and raises the status (never a silent wrap).
#pragma once

#include <Eigen/Core>
#include <compare>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace forgetwin::solver {

__extension__ typedef __int128 FixedWide;            // exact products and quotients
__extension__ typedef unsigned __int128 FixedWideU;  // roots

// The sticky status: the first fixed-point operation that left the range, and the quantity the
// solver was computing when it did (SetFixedQuantity). Per thread, like the floating-point
// environment's flags; the solver reads and clears it around each step.
struct FixedPointStatus {
  bool overflow = false;
  const char* operation = nullptr;  // "multiplication", "exp", ...
  const char* quantity = nullptr;   // "stress", "force", ... (the solver's phase)
  const char* current = nullptr;    // the phase now running
};

inline FixedPointStatus& FixedStatus() {
  static thread_local FixedPointStatus status;
  return status;
}
inline void ClearFixedStatus() {
  FixedStatus() = FixedPointStatus{};
}
inline void SetFixedQuantity(const char* quantity) {
  FixedStatus().current = quantity;
}

namespace fixed_detail {

constexpr std::int64_t kMaxRaw = std::numeric_limits<std::int64_t>::max();

inline void RaiseOverflow(const char* operation) {
  FixedPointStatus& s = FixedStatus();
  if (s.overflow) return;
  s.overflow = true;
  s.operation = operation;
  s.quantity = s.current;
}

// v to int64, saturating (and raising) outside +-kMaxRaw.
constexpr std::int64_t Narrow(FixedWide v, const char* operation) {
  if (v > kMaxRaw || v < -kMaxRaw) {
    if (!std::is_constant_evaluated()) RaiseOverflow(operation);
    return v > 0 ? kMaxRaw : -kMaxRaw;
  }
  return static_cast<std::int64_t>(v);
}

// round(v / 2^shift), ties away from zero, shift in [1, 126].
constexpr FixedWide RoundShift(FixedWide v, int shift) {
  const FixedWide half = FixedWide(1) << (shift - 1);
  const FixedWide m = v < 0 ? -v : v;
  const FixedWide r = (m + half) >> shift;
  return v < 0 ? -r : r;
}

// round(n / d), ties away from zero, d != 0.
constexpr FixedWide RoundDivide(FixedWide n, FixedWide d) {
  const bool negative = (n < 0) != (d < 0);
  const FixedWide an = n < 0 ? -n : n, ad = d < 0 ? -d : d;
  const FixedWide q = (an + ad / 2) / ad;
  return negative ? -q : q;
}

}  // namespace fixed_detail

class Fixed {
 public:
  static constexpr int kFractionBits = 32;
  static constexpr std::int64_t kOneRaw = std::int64_t{1} << kFractionBits;
  static constexpr std::int64_t kMaxRaw = fixed_detail::kMaxRaw;

  constexpr Fixed() = default;
  // Integers convert implicitly (exactly, or saturating), as Eigen writes `x != 0` and `m << 0`;
  // floating point only explicitly, so that no double arithmetic slips into the solver.
  template <typename I, std::enable_if_t<std::is_integral_v<I>, int> = 0>
  constexpr Fixed(I n)  // NOLINT(google-explicit-constructor)
      : raw_(fixed_detail::Narrow(FixedWide(n) * kOneRaw, "conversion from an integer")) {}
  constexpr explicit Fixed(float x) : raw_(FromFloating(static_cast<double>(x))) {}
  constexpr explicit Fixed(double x) : raw_(FromFloating(x)) {}
  constexpr explicit Fixed(long double x) : raw_(FromFloating(x)) {}

  static constexpr Fixed FromRaw(std::int64_t raw) {
    Fixed f;
    f.raw_ = raw;
    return f;
  }
  constexpr std::int64_t raw() const { return raw_; }
  constexpr bool saturated() const { return raw_ == kMaxRaw || raw_ == -kMaxRaw; }

  // To floating point: exact below 2^53 raw, else IEEE round-to-nearest (deterministic).
  constexpr explicit operator double() const { return static_cast<double>(raw_) * 0x1p-32; }
  constexpr explicit operator float() const { return static_cast<float>(double(*this)); }
  constexpr explicit operator long double() const {
    return static_cast<long double>(raw_) * 0x1p-32L;
  }
  // To an integer: truncated toward zero, like a floating-point conversion.
  template <typename I,
            std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, bool>, int> = 0>
  constexpr explicit operator I() const {
    return static_cast<I>(raw_ / kOneRaw);
  }

  friend constexpr bool operator==(const Fixed&, const Fixed&) = default;
  friend constexpr auto operator<=>(Fixed a, Fixed b) { return a.raw_ <=> b.raw_; }

  constexpr Fixed operator-() const { return FromRaw(-raw_); }  // the range is symmetric
  constexpr Fixed operator+() const { return *this; }
  friend constexpr Fixed operator+(Fixed a, Fixed b) {
    return FromRaw(fixed_detail::Narrow(FixedWide(a.raw_) + b.raw_, "addition"));
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) {
    return FromRaw(fixed_detail::Narrow(FixedWide(a.raw_) - b.raw_, "subtraction"));
  }
  friend constexpr Fixed operator*(Fixed a, Fixed b) {
    const FixedWide p = FixedWide(a.raw_) * b.raw_;  // |p| < 2^126: exact
    return FromRaw(
        fixed_detail::Narrow(fixed_detail::RoundShift(p, kFractionBits), "multiplication"));
  }
  friend constexpr Fixed operator/(Fixed a, Fixed b) {
    if (b.raw_ == 0) {
      if (!std::is_constant_evaluated()) fixed_detail::RaiseOverflow("division by zero");
      return FromRaw(a.raw_ >= 0 ? kMaxRaw : -kMaxRaw);
    }
    const FixedWide n = FixedWide(a.raw_) * kOneRaw;  // |n| < 2^95
    return FromRaw(fixed_detail::Narrow(fixed_detail::RoundDivide(n, b.raw_), "division"));
  }
  constexpr Fixed& operator+=(Fixed b) { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) { return *this = *this / b; }

 private:
  // round(x 2^32), ties away from zero; every step is exact in binary floating point (scaling
  // by a power of two, truncation, and the fraction of a number below 2^63), so the result is
  // the same on every IEEE machine.
  template <typename T>
  static constexpr std::int64_t FromFloating(T x) {
    if (!(x == x)) {  // NaN
      if (!std::is_constant_evaluated()) fixed_detail::RaiseOverflow("conversion of a NaN");
      return kMaxRaw;
    }
    const T scaled = x * T(4294967296.0);
    const T limit = T(9.2e18);  // below 2^63, so the truncation below is defined
    if (!(scaled < limit && scaled > -limit)) {
      if (!std::is_constant_evaluated()) {
        fixed_detail::RaiseOverflow("conversion from floating point");
      }
      return scaled > T(0) ? kMaxRaw : -kMaxRaw;
    }
    const T magnitude = scaled < T(0) ? -scaled : scaled;
    auto whole = static_cast<std::int64_t>(magnitude);
    if (magnitude - static_cast<T>(whole) >= T(0.5)) ++whole;
    return scaled < T(0) ? -whole : whole;
  }

  std::int64_t raw_ = 0;
};

// ---- elementary functions (found by argument-dependent lookup from the templates) ----------

namespace fixed_detail {

constexpr int kQ = 62;  // fraction bits of the internal precision
constexpr std::int64_t kOne62 = std::int64_t{1} << kQ;
// ln 2 in Q100 (0.693147180559945309417232121458176568... x 2^100, rounded).
constexpr FixedWide kLn2Q100 = (FixedWide(0xb17217f7dULL) << 64) | FixedWide(0x1cf79abc9e3b3980ULL);
constexpr std::int64_t kLn2Q62 = 0x2c5c85fdf473de6bLL;
constexpr std::int64_t kSqrt2Q62 = 0x5a827999fcef3242LL;

// a b in Q62, rounded to nearest (ties up: inside the series the bias of 2^-63 is immaterial,
// and the branch-free form halves the cost of the polynomials).
constexpr std::int64_t MulQ62(std::int64_t a, std::int64_t b) {
  return static_cast<std::int64_t>((FixedWide(a) * b + (FixedWide(1) << (kQ - 1))) >> kQ);
}

// Number of significant bits of n (0 for 0).
constexpr int BitLength(FixedWideU n) {
  const auto hi = static_cast<std::uint64_t>(n >> 64), lo = static_cast<std::uint64_t>(n);
  if (hi != 0) return 128 - __builtin_clzll(hi);
  return lo != 0 ? 64 - __builtin_clzll(lo) : 0;
}

// floor(sqrt(n)) by Newton's iteration from above (monotone decreasing to the floor root).
constexpr FixedWideU IntegerSqrt(FixedWideU n) {
  if (n < 2) return n;
  const int bits = BitLength(n);
  FixedWideU r = FixedWideU(1) << ((bits + 1) / 2);  // >= sqrt(n)
  while (true) {
    const FixedWideU next = (r + n / r) / 2;
    if (next >= r) return r;
    r = next;
  }
}

// floor(cbrt(n)) the same way.
constexpr FixedWideU IntegerCbrt(FixedWideU n) {
  if (n < 2) return n;
  const int bits = BitLength(n);
  FixedWideU r = FixedWideU(1) << ((bits + 2) / 3);  // >= cbrt(n)
  while (true) {
    const FixedWideU next = (2 * r + n / (r * r)) / 3;
    if (next >= r) return r;
    r = next;
  }
}

// 1/n! in Q62, n = 0..15 (exact integer division, rounded).
constexpr std::int64_t InverseFactorialQ62(int n) {
  std::int64_t f = 1;
  for (int k = 2; k <= n; ++k)
    f *= k;
  return (kOne62 + f / 2) / f;
}

// The series coefficients, computed once at compile time: 1/n! (n = 0..15) and 1/(2k+1)
// (k = 0..12) in Q62.
struct SeriesTables {
  std::int64_t inverse_factorial[16]{};
  std::int64_t inverse_odd[13]{};
};
constexpr SeriesTables MakeSeriesTables() {
  SeriesTables t;
  for (int n = 0; n < 16; ++n)
    t.inverse_factorial[n] = InverseFactorialQ62(n);
  for (int k = 0; k < 13; ++k)
    t.inverse_odd[k] = (kOne62 + (2 * k + 1) / 2) / (2 * k + 1);
  return t;
}
inline constexpr SeriesTables kSeries = MakeSeriesTables();

// exp(r) for |r| <= 0.35 (Q62): Taylor to r^15 (truncation < 2^-70), Horner in Q62.
constexpr std::int64_t ExpSmallQ62(std::int64_t r) {
  std::int64_t p = kSeries.inverse_factorial[15];
  for (int n = 14; n >= 0; --n)
    p = kSeries.inverse_factorial[n] + MulQ62(r, p);
  return p;
}

// exp(x) = m 2^(k - 62) for x in Q62 (|x| < 2^70): k ~ round(x / ln 2), r = x - k ln 2 with
// ln 2 in Q100, m = exp(r) in Q62 (in [0.70, 1.42] 2^62).
struct ExpParts {
  std::int64_t mantissa;
  int exponent;
};
constexpr ExpParts ExpQ62(FixedWide x) {
  // k = round(x / ln 2) by a multiplication with 2^32 / ln 2 (6196328018.7) on x in Q32: off
  // from the exact quotient by < 1e-8, so |r| <= ln 2 / 2 + 1e-8, inside the series' range.
  constexpr std::int64_t kInverseLn2Q32 = 6196328019LL;
  const FixedWide k =
      RoundShift(FixedWide(static_cast<std::int64_t>(x >> 30)) * kInverseLn2Q32, 64);
  const FixedWide r100 = x * (FixedWide(1) << 38) - k * kLn2Q100;
  const auto r = static_cast<std::int64_t>(RoundShift(r100, 38));
  return {ExpSmallQ62(r), static_cast<int>(k)};
}

// m 2^(k - 62) to Q(fraction) as a wide integer, rounded; saturated far beyond int64.
constexpr FixedWide ScaleParts(ExpParts e, int fraction) {
  const int shift = e.exponent - (kQ - fraction);
  if (shift >= 0) {
    if (shift > 60) return FixedWide(kMaxRaw) * 4;  // beyond any range: Narrow saturates
    return FixedWide(e.mantissa) << shift;
  }
  if (-shift > 120) return 0;
  return RoundShift(FixedWide(e.mantissa), -shift);
}

// ln(v 2^-fraction) in Q62 for v > 0 (any 127-bit v): v = m 2^e with m in [sqrt(1/2), sqrt(2)),
// ln m = 2 atanh(z), z = (m - 1)/(m + 1), |z| <= 0.1716: the odd series to z^25 (truncation
// < 2^-64), and e ln 2 with ln 2 in Q100.
constexpr FixedWide LogQ62(FixedWideU v, int fraction) {
  const int msb = BitLength(v) - 1;
  // m in Q62: v shifted so its top bit lands on bit 62 (or 61 when m would exceed sqrt 2).
  auto place = [&](int top) {
    return top >= msb ? static_cast<std::int64_t>(v << (top - msb))
                      : static_cast<std::int64_t>(RoundShift(FixedWide(v), msb - top));
  };
  std::int64_t m = place(kQ);
  int e = msb - fraction;
  if (m >= kSqrt2Q62) {
    m = place(kQ - 1);
    e += 1;
  }
  const std::int64_t z =
      static_cast<std::int64_t>(RoundDivide(FixedWide(m - kOne62) << kQ, FixedWide(m) + kOne62));
  const std::int64_t w = MulQ62(z, z);
  std::int64_t s = kSeries.inverse_odd[12];  // 1/25
  for (int k = 11; k >= 0; --k)
    s = kSeries.inverse_odd[k] + MulQ62(w, s);
  const std::int64_t ln_m = 2 * MulQ62(z, s);
  return RoundShift(FixedWide(e) * kLn2Q100 + (FixedWide(ln_m) << 38), 38);
}

inline Fixed DomainError(const char* operation, std::int64_t raw) {
  RaiseOverflow(operation);
  return Fixed::FromRaw(raw);
}

}  // namespace fixed_detail

constexpr Fixed abs(Fixed x) {
  return x.raw() < 0 ? -x : x;
}
constexpr bool isfinite(Fixed x) {
  return !x.saturated();
}
constexpr bool isinf(Fixed x) {
  return x.saturated();
}
// The saturated value stands for Inf and NaN alike (the quiet_NaN() of the limits below).
constexpr bool isnan(Fixed x) {
  return x.saturated();
}
constexpr bool signbit(Fixed x) {
  return x.raw() < 0;
}
constexpr Fixed floor(Fixed x) {
  return Fixed::FromRaw(x.raw() & ~(Fixed::kOneRaw - 1));  // two's complement: toward -inf
}
constexpr Fixed ceil(Fixed x) {
  return -floor(-x);
}
constexpr Fixed trunc(Fixed x) {
  return x.raw() < 0 ? ceil(x) : floor(x);
}
constexpr Fixed round(Fixed x) {  // half away from zero, like std::round
  return x.raw() < 0 ? -floor(-x + Fixed::FromRaw(Fixed::kOneRaw / 2))
                     : floor(x + Fixed::FromRaw(Fixed::kOneRaw / 2));
}

// Correctly rounded square root: floor root of raw 2^32, then up when the remainder says so.
inline Fixed sqrt(Fixed x) {
  if (x.raw() < 0) return fixed_detail::DomainError("sqrt of a negative number", 0);
  const FixedWideU n = FixedWideU(static_cast<std::uint64_t>(x.raw())) << 32;
  FixedWideU r = fixed_detail::IntegerSqrt(n);
  if (n - r * r > r) ++r;  // n >= r^2 + r + 1 <=> sqrt(n) >= r + 1/2 (integers)
  return Fixed::FromRaw(static_cast<std::int64_t>(r));
}

// Correctly rounded cube root (odd: cbrt(-x) = -cbrt(x)).
inline Fixed cbrt(Fixed x) {
  const bool negative = x.raw() < 0;
  const auto magnitude = static_cast<std::uint64_t>(negative ? -x.raw() : x.raw());
  const FixedWideU n = FixedWideU(magnitude) << 64;  // raw^(1/3) needs 2^64: Q32 of the root
  FixedWideU r = fixed_detail::IntegerCbrt(n);
  // Nearest: cbrt(n) >= r + 1/2 <=> 8 (n - r^3) >= 12 r^2 + 6 r + 1 (both sides < 2^92).
  if (8 * (n - r * r * r) >= 12 * r * r + 6 * r + 1) ++r;
  const auto raw = static_cast<std::int64_t>(r);
  return Fixed::FromRaw(negative ? -raw : raw);
}

// Beyond 22 the result leaves the range (e^21.49 = 2^31); below -23 it rounds to 0.
constexpr std::int64_t kExpLimitRaw = std::int64_t{22} * Fixed::kOneRaw;

inline Fixed exp(Fixed x) {
  if (x.raw() < -kExpLimitRaw - Fixed::kOneRaw) return Fixed();
  if (x.raw() > kExpLimitRaw) return fixed_detail::DomainError("exp", Fixed::kMaxRaw);
  const auto e = fixed_detail::ExpQ62(FixedWide(x.raw()) << 30);
  return Fixed::FromRaw(fixed_detail::Narrow(fixed_detail::ScaleParts(e, 32), "exp"));
}

// exp(x) - 1, with the 1 taken off in Q62 before the one rounding.
inline Fixed expm1(Fixed x) {
  if (x.raw() < -kExpLimitRaw - Fixed::kOneRaw) return Fixed(-1);
  if (x.raw() > kExpLimitRaw) return fixed_detail::DomainError("expm1", Fixed::kMaxRaw);
  const auto e = fixed_detail::ExpQ62(FixedWide(x.raw()) << 30);
  const FixedWide v = fixed_detail::ScaleParts(e, 62) - fixed_detail::kOne62;
  return Fixed::FromRaw(fixed_detail::Narrow(fixed_detail::RoundShift(v, 30), "expm1"));
}

inline Fixed log(Fixed x) {
  if (x.raw() <= 0)
    return fixed_detail::DomainError("log of a non-positive number", -Fixed::kMaxRaw);
  const FixedWide l = fixed_detail::LogQ62(FixedWideU(static_cast<std::uint64_t>(x.raw())), 32);
  return Fixed::FromRaw(static_cast<std::int64_t>(fixed_detail::RoundShift(l, 30)));
}

// ln(1 + x): 1 + x is exact in fixed point, so this is log(1 + x) to the same absolute bound.
inline Fixed log1p(Fixed x) {
  return log(Fixed(1) + x);
}

// x^y = exp(y ln x) for x > 0 with ln x kept in Q62; 0^y = 0 (y > 0) or 1 (y = 0).
inline Fixed pow(Fixed x, Fixed y) {
  if (x.raw() == 0) {
    if (y.raw() > 0) return Fixed();
    if (y.raw() == 0) return Fixed(1);
    return fixed_detail::DomainError("pow of zero to a negative power", Fixed::kMaxRaw);
  }
  if (x.raw() < 0) return fixed_detail::DomainError("pow of a negative base", 0);
  const FixedWide l = fixed_detail::LogQ62(FixedWideU(static_cast<std::uint64_t>(x.raw())), 32);
  // |y ln x| in Q62: |l| < 2^67 and |y| < 2^63 raw, so the product is formed in two halves.
  FixedWide t = 0;
  if (__builtin_mul_overflow(l, FixedWide(y.raw()), &t)) {
    return (l > 0) == (y.raw() > 0) ? fixed_detail::DomainError("pow", Fixed::kMaxRaw) : Fixed();
  }
  t = fixed_detail::RoundShift(t, 32);
  if (t < -(FixedWide(23) << 62)) return Fixed();
  if (t > (FixedWide(23) << 62)) return fixed_detail::DomainError("pow", Fixed::kMaxRaw);
  const auto e = fixed_detail::ExpQ62(t);
  return Fixed::FromRaw(fixed_detail::Narrow(fixed_detail::ScaleParts(e, 32), "pow"));
}

// asinh(x) = ln(x + sqrt(x^2 + 1)), odd. Below 2^15 the argument of the log is formed in Q48
// (x^2 + 1 in Q96 fits 127 bits); above, asinh(x) = ln(2x) + 1/(4x^2) - O(x^-4), and the
// O(x^-4) < 2^-62 is below the rounding.
inline Fixed asinh(Fixed x) {
  if (x.raw() < 0) return -asinh(-x);
  const auto raw = static_cast<std::uint64_t>(x.raw());
  if (raw < (std::uint64_t{1} << 47)) {
    const FixedWideU square96 = (FixedWideU(raw) * raw) << 32;  // x^2 in Q96
    const FixedWideU root48 = fixed_detail::IntegerSqrt(square96 + (FixedWideU(1) << 96));
    const FixedWide l = fixed_detail::LogQ62((FixedWideU(raw) << 16) + root48, 48);
    return Fixed::FromRaw(static_cast<std::int64_t>(fixed_detail::RoundShift(l, 30)));
  }
  const FixedWide l = fixed_detail::LogQ62(FixedWideU(raw) << 1, 32);     // ln(2x)
  const FixedWide tail = (FixedWide(1) << 124) / (FixedWide(raw) * raw);  // 1/(4x^2) in Q62
  return Fixed::FromRaw(static_cast<std::int64_t>(fixed_detail::RoundShift(l + tail, 30)));
}

inline Fixed hypot(Fixed a, Fixed b) {
  return sqrt(a * a + b * b);
}

}  // namespace forgetwin::solver

// The numeric limits of the type, for Eigen and the solvers (epsilon = the resolution).
template <>
class std::numeric_limits<forgetwin::solver::Fixed> {
  using F = forgetwin::solver::Fixed;

 public:
  static constexpr bool is_specialized = true;
  static constexpr bool is_signed = true;
  static constexpr bool is_integer = false;
  static constexpr bool is_exact = true;
  static constexpr bool has_infinity = false;
  static constexpr bool has_quiet_NaN = false;
  static constexpr bool has_signaling_NaN = false;
  static constexpr bool is_bounded = true;
  static constexpr bool is_modulo = false;
  static constexpr int radix = 2;
  static constexpr int digits = 63;
  static constexpr int digits10 = 18;
  static constexpr int max_digits10 = 19;
  static constexpr int min_exponent = 0;
  static constexpr int max_exponent = 0;
  static constexpr std::float_round_style round_style = std::round_to_nearest;
  static constexpr F min() noexcept { return F::FromRaw(1); }  // the smallest positive value
  static constexpr F max() noexcept { return F::FromRaw(F::kMaxRaw - 1); }
  static constexpr F lowest() noexcept { return F::FromRaw(-(F::kMaxRaw - 1)); }
  static constexpr F epsilon() noexcept { return F::FromRaw(1); }
  static constexpr F round_error() noexcept { return F::FromRaw(F::kOneRaw / 2); }
  // No infinity or NaN: the saturated value stands for both (isfinite() is false for it).
  static constexpr F infinity() noexcept { return F::FromRaw(F::kMaxRaw); }
  static constexpr F quiet_NaN() noexcept { return F::FromRaw(F::kMaxRaw); }
  static constexpr F signaling_NaN() noexcept { return F::FromRaw(F::kMaxRaw); }
  static constexpr F denorm_min() noexcept { return F::FromRaw(1); }
};

namespace Eigen {
template <>
struct NumTraits<forgetwin::solver::Fixed> : GenericNumTraits<forgetwin::solver::Fixed> {
  using Real = forgetwin::solver::Fixed;
  using NonInteger = forgetwin::solver::Fixed;
  using Literal = forgetwin::solver::Fixed;
  using Nested = forgetwin::solver::Fixed;
  enum {
    IsInteger = 0,
    IsSigned = 1,
    IsComplex = 0,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 2,
    MulCost = 4
  };
  static inline Real epsilon() { return Real::FromRaw(1); }
  // Eigen's fuzzy comparisons: 2^-20 ~ 1e-6.
  static inline Real dummy_precision() { return Real::FromRaw(std::int64_t{1} << 12); }
  static inline Real highest() { return std::numeric_limits<Real>::max(); }
  static inline Real lowest() { return std::numeric_limits<Real>::lowest(); }
  static inline int digits10() { return 9; }
  static inline int digits() { return 63; }
  static inline Real infinity() { return std::numeric_limits<Real>::infinity(); }
  static inline Real quiet_NaN() { return std::numeric_limits<Real>::quiet_NaN(); }
};
}  // namespace Eigen
