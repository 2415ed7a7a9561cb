#include "twin/field_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace forgetwin::twin {

namespace {

// A grid point on a cell's edge (the axis, the billet's top and bottom faces at rest) counts as
// inside: the containment test allows this relative slack on dx / 2.
constexpr double kEdgeSlack = 1e-9;

void CheckGridSize(int n, int max, const char* name) {
  if (n < 2 || n > max) {
    throw std::invalid_argument(std::string("field: ") + name + " = " + std::to_string(n) +
                                " grid points; expected 2.." + std::to_string(max) +
                                " (the arrays of lcmt_twin_field)");
  }
}

constexpr std::uint8_t kOnAxis = 1, kOnBottom = 2;

int ClampIndex(double index, int n) {
  if (!(index > 0.0)) return 0;
  if (index > static_cast<double>(n - 1)) return n - 1;
  return static_cast<int>(index);
}

}  // namespace

FieldSampler::FieldSampler(const FieldConfig& config, const TwinModel& model) : config_(config) {
  CheckGridSize(config.nr, lcmt_twin_field::MAX_NR, "nr");
  CheckGridSize(config.nz, lcmt_twin_field::MAX_NZ, "nz");
  if (!(config.radius_over_billet >= 1.0 && config.radius_over_billet <= 10.0)) {
    throw std::invalid_argument(
        "field: radius_over_billet = " + std::to_string(config.radius_over_billet) +
        "; expected a ratio in [1, 10]");
  }
  if (!(config.interval_s > 0.0)) {
    throw std::invalid_argument("field: interval_s = " + std::to_string(config.interval_s) +
                                " s; expected > 0 s");
  }
  const auto& billet = model.config().billet;
  dr_ = config.radius_over_billet * billet.radius / (config.nr - 1);
  dz_ = billet.height / (config.nz - 1);
  half_cell_ = 0.5 * model.spacing_m();
  const auto points = static_cast<std::size_t>(config.nr * config.nz);
  best_d2_.assign(points, 0.0);
  owner_.assign(points, -1);
  on_boundary_.assign(model.particle_count(), 0);
  for (std::size_t i = 0; i < model.particle_count(); ++i) {
    const Eigen::Vector2d X = model.reference_position(i);
    const double slack = kEdgeSlack * half_cell_;
    if (X[0] - half_cell_ <= slack) on_boundary_[i] |= kOnAxis;
    if (X[1] - half_cell_ <= slack) on_boundary_[i] |= kOnBottom;
  }
}

// Marks the grid points inside particle i's deformed cell. The cell's bounding box is
// |F| (dx/2, dx/2) around x_i (|F| taken element-wise); each point in it is mapped back by F^-1.
// A cell on the axis or the bottom face has no inner or lower edge: it reaches r = 0 or z = 0.
void FieldSampler::Scatter(const ParticleSample& particle, std::size_t i) {
  const Eigen::Matrix2d& F = particle.F;
  const double det = F.determinant();
  if (!(det > 0.0) || !std::isfinite(det)) return;  // an inverted cell has no inside
  const Eigen::Matrix2d Finv = F.inverse();
  const Eigen::Vector2d& x = particle.x;
  const double h = half_cell_ * (1.0 + 1e3 * kEdgeSlack);  // a little wider than the test below
  const Eigen::Vector2d reach = F.cwiseAbs() * Eigen::Vector2d(h, h);
  const bool on_axis = (on_boundary_[i] & kOnAxis) != 0;
  const bool on_bottom = (on_boundary_[i] & kOnBottom) != 0;
  const int i0 = on_axis ? 0 : ClampIndex(std::ceil((x[0] - reach[0]) / dr_), config_.nr);
  const int i1 = ClampIndex(std::floor((x[0] + reach[0]) / dr_), config_.nr);
  const int j0 = on_bottom ? 0 : ClampIndex(std::ceil((x[1] - reach[1]) / dz_), config_.nz);
  const int j1 = ClampIndex(std::floor((x[1] + reach[1]) / dz_), config_.nz);
  const double limit = half_cell_ * (1.0 + kEdgeSlack);
  const double inf = std::numeric_limits<double>::infinity();
  const double lower_r = on_axis ? -inf : -limit, lower_z = on_bottom ? -inf : -limit;
  for (int a = i0; a <= i1; ++a) {
    for (int b = j0; b <= j1; ++b) {
      const Eigen::Vector2d d(a * dr_ - x[0], b * dz_ - x[1]);
      const Eigen::Vector2d q = Finv * d;  // reference offset from the particle, m
      if (q[0] < lower_r || q[0] > limit || q[1] < lower_z || q[1] > limit) continue;
      const auto k = static_cast<std::size_t>(a * config_.nz + b);
      const double d2 = d.squaredNorm();
      if (owner_[k] < 0 || d2 < best_d2_[k]) {
        owner_[k] = static_cast<std::int32_t>(i);
        best_d2_[k] = d2;
      }
    }
  }
}

void FieldSampler::Sample(const TwinModel& model, lcmt_twin_field& out) {
  std::fill(owner_.begin(), owner_.end(), -1);
  for (std::size_t i = 0; i < model.particle_count(); ++i)
    Scatter(model.particle(i), i);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.nr = static_cast<std::int16_t>(config_.nr);
  out.nz = static_cast<std::int16_t>(config_.nz);
  out.dr_m = dr_;
  out.dz_m = dz_;
  out.origin_r_m = 0.0;
  out.origin_z_m = 0.0;
  for (int a = 0; a < config_.nr; ++a) {
    for (int b = 0; b < config_.nz; ++b) {
      const std::int32_t p = owner_[static_cast<std::size_t>(a * config_.nz + b)];
      if (p < 0) {
        out.plastic_strain[a][b] = nan;
        out.temperature_K[a][b] = nan;
        continue;
      }
      const ParticleSample owner = model.particle(static_cast<std::size_t>(p));
      out.plastic_strain[a][b] = static_cast<float>(owner.plastic_strain);
      out.temperature_K[a][b] = static_cast<float>(owner.temperature_K);
    }
  }
}

}  // namespace forgetwin::twin
