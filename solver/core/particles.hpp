// The reference configuration: particles on a lattice filling the body (issue 3). Positions X,
// the cell measure that weights SPH sums, and the volume V0 that carries mass and energy.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/core/types.hpp"

namespace forgetwin::solver {

template <typename S, int Dim>
struct ReferenceParticles {
  Geometry geometry = Dim == 3 ? Geometry::kThreeD : Geometry::kPlaneStrain;
  S spacing = S(0);                   // lattice spacing dx [m]
  std::vector<Vec<S, Dim>> position;  // X [m]; (r, z) in the axisymmetric half plane
  // Weight of a particle in SPH sums over the (r, z) or (x, y) plane, or in space: the cell area
  // [m^2] in 2-D, the cell volume [m^3] in 3-D.
  std::vector<S> measure;
  // V0 [m^3]: cell volume in 3-D; area x 1 m in plane strain; 2 pi R x area in axisymmetry.
  std::vector<S> volume;
  // Symmetry planes through the origin, one flag per coordinate: mirror[a] means the plane
  // X_a = 0 is a plane of symmetry (in axisymmetry mirror[0] is the axis r = 0).
  std::array<bool, Dim> mirror{};
  // A second symmetry plane across the last coordinate at X_z = top_plane (the top die of a
  // frictionless press: its images move with the die, see TlsphSolver::SetTopPlane).
  bool top_mirror = false;
  S top_plane = S(0);  // [m]

  std::size_t size() const { return position.size(); }

  void Add(const Vec<S, Dim>& x, S cell_measure) {
    position.push_back(x);
    measure.push_back(cell_measure);
    volume.push_back(VolumeOf(x, cell_measure));
  }

  S VolumeOf(const Vec<S, Dim>& x, S cell_measure) const {
    if (geometry == Geometry::kAxisymmetric) return S(2) * Pi<S>() * x[0] * cell_measure;
    return cell_measure;  // 3-D volume, or plane-strain area times a unit thickness
  }
};

// Number of lattice cells of spacing dx across a length [m], rejecting lengths that are not a
// whole number of cells (within 1e-6) so that a body's size is what its case file says.
template <typename S>
int CellsAcross(S length, S dx, const char* what) {
  const S cells = length / dx;
  const S rounded = round(cells);
  if (!(dx > S(0)) || rounded < S(1) || abs(cells - rounded) > S(1e-4) * rounded) {
    throw std::invalid_argument(
        std::string(what) + " = " + std::to_string(double(length)) +
        " m is not a whole number of lattice spacings dx = " + std::to_string(double(dx)) + " m");
  }
  return static_cast<int>(rounded);
}

// A box [lo, hi] filled with particles at cell centres of a lattice of spacing dx. For the
// axisymmetric geometry X = (r, z) with lo[0] >= 0.
template <typename S, int Dim>
ReferenceParticles<S, Dim> MakeBox(Geometry geometry, const Vec<S, Dim>& lo, const Vec<S, Dim>& hi,
                                   S dx) {
  if (DimensionOf(geometry) != Dim)
    throw std::invalid_argument("MakeBox: geometry/dimension mismatch");
  ReferenceParticles<S, Dim> p;
  p.geometry = geometry;
  p.spacing = dx;
  std::array<int, 3> n{1, 1, 1};
  for (int a = 0; a < Dim; ++a)
    n[a] = CellsAcross<S>(hi[a] - lo[a], dx, "box edge");
  const S cell = Dim == 2 ? dx * dx : dx * dx * dx;
  for (int k = 0; k < n[2]; ++k) {
    for (int j = 0; j < n[1]; ++j) {
      for (int i = 0; i < n[0]; ++i) {
        const std::array<int, 3> idx{i, j, k};
        Vec<S, Dim> x;
        for (int a = 0; a < Dim; ++a)
          x[a] = lo[a] + (S(idx[a]) + S(0.5)) * dx;
        p.Add(x, cell);
      }
    }
  }
  return p;
}

// A 3-D cylinder of radius R and height H, axis along z, base at z = z0: the cells of a cubic
// lattice whose centres lie inside the circle. With quarter = true only x > 0, y > 0 is kept and
// the planes x = 0 and y = 0 become symmetry planes.
template <typename S>
ReferenceParticles<S, 3> MakeCylinder3D(S radius, S height, S dx, bool quarter = false,
                                        S z0 = S(0)) {
  ReferenceParticles<S, 3> p;
  p.geometry = Geometry::kThreeD;
  p.spacing = dx;
  const int nr = CellsAcross<S>(radius, dx, "cylinder radius");
  const int nz = CellsAcross<S>(height, dx, "cylinder height");
  const S cell = dx * dx * dx;
  const int lo = quarter ? 0 : -nr;
  for (int k = 0; k < nz; ++k) {
    for (int j = lo; j < nr; ++j) {
      for (int i = lo; i < nr; ++i) {
        const Vec<S, 3> x((S(i) + S(0.5)) * dx, (S(j) + S(0.5)) * dx, z0 + (S(k) + S(0.5)) * dx);
        if (x[0] * x[0] + x[1] * x[1] < radius * radius) p.Add(x, cell);
      }
    }
  }
  if (quarter) p.mirror = {true, true, false};
  // The lattice's staircase section differs from the circle by a few per cent at coarse
  // resolution: scale the cells so that the body has the cylinder's volume (and so its mass and,
  // under a uniform stress, its load).
  S lattice_volume = S(0);
  for (S v : p.volume)
    lattice_volume += v;
  const S exact = Pi<S>() * radius * radius * height / (quarter ? S(4) : S(1));
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.measure[i] *= exact / lattice_volume;
    p.volume[i] *= exact / lattice_volume;
  }
  return p;
}

// A 3-D cylinder (axis along z, base at z = z0) on a hexagonal-prism lattice: in each of `layers`
// equal layers along the axis, the points of a triangular lattice of spacing a (rows a sqrt(3)/2
// apart, one point on the axis) inside the circle. It makes particle counts that a cubic lattice
// cannot: a = 1.49 mm and 21 layers give the seed's 5313 particles of its lateral test (253 per
// layer), which no cubic lattice of the 25.4 mm cylinder gives (the nearest are 5244 and 4608).
// The spacing reported is the mean (V / N)^(1/3); the volumes are equal and sum to the cylinder.
template <typename S>
ReferenceParticles<S, 3> MakeHexagonalCylinder3D(S radius, S height, S a, int layers, S z0 = S(0)) {
  if (!(a > S(0) && a < radius) || layers < 2) {
    throw std::invalid_argument("hexagonal cylinder: spacing " + std::to_string(double(a)) +
                                " m and " + std::to_string(layers) +
                                " layers; expected 0 < spacing < radius and at least 2 layers");
  }
  ReferenceParticles<S, 3> p;
  p.geometry = Geometry::kThreeD;
  const S row = a * sqrt(S(3)) / S(2);
  const S dz = height / S(layers);
  const int nj = static_cast<int>(radius / row) + 1, ni = static_cast<int>(radius / a) + 2;
  for (int k = 0; k < layers; ++k) {
    for (int j = -nj; j <= nj; ++j) {
      const S shift = (j % 2 != 0) ? S(0.5) : S(0);
      for (int i = -ni; i <= ni; ++i) {
        const Vec<S, 3> x((S(i) + shift) * a, S(j) * row, z0 + (S(k) + S(0.5)) * dz);
        if (x[0] * x[0] + x[1] * x[1] < radius * radius) p.Add(x, S(0));
      }
    }
  }
  const S cell = Pi<S>() * radius * radius * height / S(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    p.measure[i] = p.volume[i] = cell;
  p.spacing = cbrt(cell);
  return p;
}

// The axisymmetric half plane r in [0, R], z in [z0, z0 + H]; the axis r = 0 is a mirror for the
// in-plane gradients (u_r is odd and u_z even in r for an axisymmetric field).
template <typename S>
ReferenceParticles<S, 2> MakeAxisymmetricCylinder(S radius, S height, S dx, S z0 = S(0)) {
  auto p = MakeBox<S, 2>(Geometry::kAxisymmetric, Vec<S, 2>(S(0), z0),
                         Vec<S, 2>(radius, z0 + height), dx);
  p.mirror = {true, false};
  return p;
}

}  // namespace forgetwin::solver
