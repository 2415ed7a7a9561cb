// Scalar-generic small types shared by the solver. Everything is templated on the scalar S (float,
// double, or the fixed-point Fixed of solver/scalar/fixed_point.hpp), so no raw `double` appears
// inside the kernels, and the elementary functions are called unqualified after `using std::...`
// so that Fixed's own (found by argument-dependent lookup) take over.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()
#include <Eigen/LU>        // determinant(), inverse() of the small fixed-size matrices
#include <cmath>
#include <cstdint>

#include "solver/scalar/fixed_point.hpp"

namespace forgetwin::solver {

// The three geometries of one code (issue 3):
//  - kThreeD: particles in (x, y, z).
//  - kPlaneStrain: particles in (x, y), F_zz = 1, a unit thickness [1 m] out of plane.
//  - kAxisymmetric: particles in the (r, z) half plane, hoop stretch F_tt = r / R.
enum class Geometry : std::uint8_t { kThreeD, kPlaneStrain, kAxisymmetric };

// Number of in-plane (particle) coordinates of a geometry.
constexpr int DimensionOf(Geometry g) {
  return g == Geometry::kThreeD ? 3 : 2;
}

template <typename S, int Dim>
using Vec = Eigen::Matrix<S, Dim, 1>;
template <typename S, int Dim>
using Mat = Eigen::Matrix<S, Dim, Dim>;
template <typename S>
using Mat3 = Eigen::Matrix<S, 3, 3>;

// The elementary functions, called unqualified in the templates: std's for float and double
// (the very overloads std::sqrt(x) would pick, so their results do not change), Fixed's own
// (declared in this namespace) for the fixed-point scalar.
using std::abs;
using std::asinh;
using std::cbrt;
using std::ceil;
using std::exp;
using std::expm1;
using std::floor;
using std::isfinite;
using std::isnan;
using std::log;
using std::log1p;
using std::pow;
using std::round;
using std::sqrt;

// The scalar a press model computes in, as a case chooses it ([solver] scalar): double and float
// in SI, the fixed-point Fixed in the mm-ms-g units of solver/scalar/model_units.hpp.
enum class ScalarType : std::uint8_t { kDouble, kFloat, kFixed };

inline const char* ScalarTypeName(ScalarType s) {
  switch (s) {
    case ScalarType::kDouble:
      return "double";
    case ScalarType::kFloat:
      return "float";
    case ScalarType::kFixed:
      return "fixed";
  }
  return "double";
}

// What a solver needs to know of its scalar beyond arithmetic: whether it is fixed point, and
// then its sticky overflow status (float and double signal failure by NaN and Inf instead, which
// the solvers check where they appear). SetQuantity names the phase that is running, so that an
// overflow is reported with the quantity it hit; for float and double all of it compiles away.
template <typename S>
struct ScalarTraits {
  static constexpr bool kFixedPoint = false;
  static bool Overflowed() { return false; }
  static const FixedPointStatus* Status() { return nullptr; }
  static void Clear() {}
  static void SetQuantity(const char*) {}
};

template <>
struct ScalarTraits<Fixed> {
  static constexpr bool kFixedPoint = true;
  static bool Overflowed() { return FixedStatus().overflow; }
  static const FixedPointStatus* Status() { return &FixedStatus(); }
  static void Clear() { ClearFixedStatus(); }
  static void SetQuantity(const char* quantity) { SetFixedQuantity(quantity); }
};

// pi in the scalar type, without going through a double literal at the use site.
template <typename S>
constexpr S Pi() {
  return static_cast<S>(3.14159265358979323846264338327950288L);
}

}  // namespace forgetwin::solver
