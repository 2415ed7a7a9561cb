// Scalar-generic small types shared by the solver. Everything is templated on the scalar S (float
// or double; a fixed-point type later), so no raw `double` appears inside the kernels.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()
#include <Eigen/LU>        // determinant(), inverse() of the small fixed-size matrices
#include <cstdint>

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

// pi in the scalar type, without going through a double literal at the use site.
template <typename S>
constexpr S Pi() {
  return static_cast<S>(3.14159265358979323846264338327950288L);
}

}  // namespace forgetwin::solver
