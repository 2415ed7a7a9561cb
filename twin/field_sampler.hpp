// Samples the axisymmetric press model's particle fields onto the fixed r-z grid of
// lcmt_twin_field (issue 6).
//
// Each particle stands for its reference lattice cell (a square of side dx around X), carried
// into the current configuration by its in-plane deformation gradient: the deformed cell is the
// parallelogram x + F (X' - X), |X' - X|_inf <= dx / 2. A grid point inside a deformed cell takes
// that particle's value (the nearest such particle if cells overlap); a point inside no cell is
// outside the billet and holds NaN. So the grid shows the billet's current outline to within the
// grid spacing, with no smoothing across the free surface. The cells of the particles next to the
// axis and to the bottom die reach that line: material on the axis stays on it and the bottom
// face stays on the die, but the particles' F is a smoothed (SPH) gradient, so their deformed
// cells miss r = 0 and z = 0 by more than round-off and the grid points there would read NaN.
// Allocation-free after construction; the cost is O(particles x grid points per cell), a few
// microseconds for the default model.
#pragma once

#include <cstdint>
#include <vector>

#include "forgetwin/lcmt_twin_field.hpp"
#include "twin/twin_model.hpp"

namespace forgetwin::twin {

struct FieldConfig {
  int nr = 32;                      // radial grid points, 1 (2..lcmt_twin_field::MAX_NR)
  int nz = 64;                      // axial grid points, 1 (2..lcmt_twin_field::MAX_NZ)
  double radius_over_billet = 2.0;  // grid radius / billet radius R0: 2 holds 75 % reduction, 1
  double interval_s = 0.1;          // press time between field messages, s
};

class FieldSampler {
 public:
  // The grid spans r in [0, radius_over_billet R0] and z in [0, H0] of the model's billet.
  // Throws std::invalid_argument on a grid size outside the message's arrays or a bad ratio.
  FieldSampler(const FieldConfig& config, const TwinModel& model);

  // Fills the grid fields of `out` (not utime or stroke) from the model's current state.
  void Sample(const TwinModel& model, lcmt_twin_field& out);

  double dr_m() const { return dr_; }  // radial spacing, m
  double dz_m() const { return dz_; }  // axial spacing, m

 private:
  void Scatter(const ParticleSample& particle, std::size_t i);

  FieldConfig config_;
  double dr_ = 0, dz_ = 0;  // grid spacings, m
  double half_cell_ = 0;    // dx / 2 of the reference lattice, m
  // Per particle: its reference cell touches the axis (bit 0) or the bottom die face (bit 1).
  std::vector<std::uint8_t> on_boundary_;
  std::vector<double> best_d2_;      // per grid point: squared distance to the owning particle, m^2
  std::vector<std::int32_t> owner_;  // per grid point: owning particle, -1 if outside
};

}  // namespace forgetwin::twin
