// Heat conduction in the reference configuration (solver/heat/thermal.hpp, issue 4): the lattice
// Laplacian against closed forms, conservation, the erf solution of a slab whose face temperature
// jumps (explicit and CVODE), the pull-back of the conductivity, an axisymmetric steady state,
// the stiff case, boundary areas, path selection, and zero allocation.
#include "solver/heat/thermal.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/heap_guard.hpp"

namespace forgetwin::solver {
namespace {

// 7075 at 400 C: k 150 W/m/K, c 960 J/kg/K, rho 2810 kg/m^3 (alpha = 5.56e-5 m^2/s).
template <typename S>
ThermalMaterial<S> Aluminium() {
  return ThermalMaterial<S>{};
}

template <typename S>
S Diffusivity(const ThermalMaterial<S>& m) {
  return m.conductivity / (m.density * m.specific_heat);
}

template <typename S, int Dim>
std::vector<Mat3<S>> Uniform(std::size_t n, const Mat3<S>& f) {
  return std::vector<Mat3<S>>(n, f);
}

Mat3<double> Diag(double a, double b, double c) {
  return Vec<double, 3>(a, b, c).asDiagonal();
}

template <int Dim>
double DistanceToBox(const Vec<double, Dim>& x, const Vec<double, Dim>& lo,
                     const Vec<double, Dim>& hi) {
  return std::min((x - lo).minCoeff(), (hi - x).minCoeff());
}

// ---------------------------------------------------------------------------------------------
// The discrete operator.

// T = T0 + 1/2 (X - Xc).A(X - Xc) under a uniform F: dT/dt = K0 : A / (rho c), K0 = J C^-1 k.
// Particles two supports (4h) or more inside the box see the interior lattice, where the form is
// exact for quadratics: relative error 1e-8 (double). The F include a stretch, a shear and a 50 %
// upset whose anisotropy (ratio 8) needs the two-first-derivative part.
template <int Dim>
void ExpectExactForQuadratics(Geometry geometry, double h_over_dx) {
  const double dx = 1e-3;
  const Vec<double, Dim> lo = Vec<double, Dim>::Zero(), hi = Vec<double, Dim>::Constant(12 * dx);
  const auto particles = MakeBox<double, Dim>(geometry, lo, hi, dx);
  const auto model =
      BuildReferenceModel(particles, KernelConfig<double>{KernelType::kWendlandC2, h_over_dx});
  const auto material = Aluminium<double>();
  HeatConduction<double, Dim> heat(model, material, ThermalConfig<double>{});
  Mat<double, Dim> a;
  if constexpr (Dim == 3) {
    a << 2.0, 0.5, -0.3, 0.5, -1.0, 0.7, -0.3, 0.7, 1.5;
  } else {
    a << 2.0, 0.6, 0.6, -1.0;
  }
  a *= 1e5;  // [K/m^2]: T varies by about 2 K over the box
  Mat3<double> shear;
  shear << 1.1, 0.3, 0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0;
  if constexpr (Dim == 3) shear(2, 0) = 0.05, shear(1, 2) = 0.1, shear(2, 2) = 1.2;
  const double upset_z = Dim == 3 ? 0.5 : 1.0, upset_y = Dim == 3 ? std::sqrt(2.0) : 0.5;
  for (const Mat3<double>& f :
       {Diag(1, 1, 1), Diag(2, 1, 1), shear, Diag(std::sqrt(2.0), upset_y, upset_z)}) {
    const Vec<double, Dim> centre = Vec<double, Dim>::Constant(6 * dx);
    std::vector<double> t(model.size()), rate(model.size());
    for (std::size_t i = 0; i < model.size(); ++i) {
      const Vec<double, Dim> d = model.position[i] - centre;
      t[i] = 673.15 + 0.5 * d.dot(a * d);
    }
    const std::vector<double> source(model.size(), 0.0);
    ASSERT_EQ(heat.HeatingRate(Uniform<double, Dim>(model.size(), f), source, t, rate),
              ThermalStatus::kOk);
    const Mat<double, Dim> fp = f.template topLeftCorner<Dim, Dim>();
    const Mat<double, Dim> k0 =
        f.determinant() * (fp.transpose() * fp).inverse() * material.conductivity;
    const double expected =
        (k0.cwiseProduct(a)).sum() / (material.density * material.specific_heat);
    int checked = 0;
    for (std::size_t i = 0; i < model.size(); ++i) {
      if (DistanceToBox<Dim>(model.position[i], lo, hi) < 4 * model.smoothing_length) continue;
      ++checked;
      ASSERT_NEAR(rate[i], expected, 1e-8 * std::abs(expected))
          << "particle " << i << ", F =\n"
          << f << "\ntwo-hop part: " << heat.anisotropic_excess();
    }
    EXPECT_GT(checked, 0);
  }
}

TEST(ThermalOperator, ExactForQuadraticFieldsInTheInterior3D) {
  ExpectExactForQuadratics<3>(Geometry::kThreeD, 1.05);
}

TEST(ThermalOperator, ExactForQuadraticFieldsInTheInteriorPlaneStrain) {
  ExpectExactForQuadratics<2>(Geometry::kPlaneStrain, 1.2);
}

TEST(ThermalOperator, StrongAnisotropyUsesTheTwoDerivativePartOnlyWhenNeeded) {
  // theta = 1 (direct form only) for an isotropic or mildly anisotropic K0; the 50 % upset
  // (anisotropy 8) needs the two-first-derivative part.
  const auto model =
      BuildReferenceModel(MakeBox<double, 3>(Geometry::kThreeD, Vec<double, 3>::Zero(),
                                             Vec<double, 3>::Constant(6e-3), 1e-3),
                          KernelConfig<double>{KernelType::kWendlandC2, 1.05});
  HeatConduction<double, 3> heat(model, Aluminium<double>(), ThermalConfig<double>{});
  const std::vector<double> t(model.size(), 700.0);
  heat.DiffusionLimit(Uniform<double, 3>(model.size(), Diag(1, 1, 1)), t);
  EXPECT_FALSE(heat.anisotropic_excess());
  heat.DiffusionLimit(Uniform<double, 3>(model.size(), Diag(1.1, 1, 1)), t);
  EXPECT_FALSE(heat.anisotropic_excess());
  heat.DiffusionLimit(Uniform<double, 3>(model.size(), Diag(std::sqrt(2.0), std::sqrt(2.0), 0.5)),
                      t);
  EXPECT_TRUE(heat.anisotropic_excess());
}

TEST(ThermalOperator, AxisymmetricLaplacianOfRSquaredAndZSquared) {
  // Cylindrical Laplacian: r^2 -> 4, z^2 -> 2 (times alpha). Exact (1e-8) for rings two supports
  // from the outer surface and the ends and at least 2 supports from the axis; the first column
  // at the axis (images with the midpoint-radius weight) is within 2 % for r^2 and 0.5 % for z^2.
  const double radius = 12.7e-3, height = 25.4e-3, dx = radius / 9;
  const auto model = BuildReferenceModel(MakeAxisymmetricCylinder<double>(radius, height, dx),
                                         KernelConfig<double>{});
  const auto material = Aluminium<double>();
  HeatConduction<double, 2> heat(model, material, ThermalConfig<double>{});
  const double alpha = Diffusivity(material);
  const std::vector<double> source(model.size(), 0.0);
  const auto identity = Uniform<double, 2>(model.size(), Diag(1, 1, 1));
  for (int axis = 0; axis < 2; ++axis) {
    std::vector<double> t(model.size()), rate(model.size());
    const double scale = 1e5;  // [K/m^2]
    for (std::size_t i = 0; i < model.size(); ++i) {
      const double c = model.position[i][axis] - (axis == 1 ? height / 2 : 0.0);
      t[i] = 650.0 + scale * c * c;
    }
    ASSERT_EQ(heat.HeatingRate(identity, source, t, rate), ThermalStatus::kOk);
    const double expected = (axis == 0 ? 4.0 : 2.0) * scale * alpha;
    const double h = model.smoothing_length;
    double worst_axis = 0;
    for (std::size_t i = 0; i < model.size(); ++i) {
      const auto& x = model.position[i];
      const double err = std::abs(rate[i] - expected) / expected;
      const bool inside = x[1] > 4 * h && x[1] < height - 4 * h && x[0] < radius - 4 * h;
      if (inside && x[0] > 4 * h) {
        ASSERT_LT(err, 1e-8) << "axis " << axis << " particle at r = " << x[0] << ", z = " << x[1];
      }
      if (inside && x[0] < dx) worst_axis = std::max(worst_axis, err);
    }
    EXPECT_LT(worst_axis, axis == 0 ? 0.02 : 0.005) << (axis == 0 ? "r^2" : "z^2");
    std::printf("[ figures  ] axisymmetric Laplacian of %s, first column at the axis: %.3g %%\n",
                axis == 0 ? "r^2" : "z^2", 100 * worst_axis);
  }
}

// ---------------------------------------------------------------------------------------------
// Conservation.

template <typename S>
class ThermalTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ThermalTyped, Scalars);

// A deterministic, rough temperature field [K]: 650 K +- 40 K.
template <typename S, int Dim>
std::vector<S> RoughField(const ReferenceModel<S, Dim>& model) {
  std::vector<S> t(model.size());
  for (std::size_t i = 0; i < model.size(); ++i) {
    const double phase = 12.9898 * double(i) + 78.233 * double(i % 7);
    t[i] = S(650.0 + 40.0 * std::sin(phase));
  }
  return t;
}

// F varying over a quarter cylinder: an upset with barrelling, anisotropy 4.5 to 10.
template <typename S>
std::vector<Mat3<S>> BarrelledUpset(const ReferenceModel<S, 3>& model) {
  std::vector<Mat3<S>> f(model.size());
  for (std::size_t i = 0; i < model.size(); ++i) {
    const S z = model.position[i][2] / S(6e-3);
    const S lateral = S(1.3) + S(0.6) * z * (S(1) - z);
    f[i] = Vec<S, 3>(lateral, lateral, S(1) / (lateral * lateral)).asDiagonal();
    f[i](0, 2) = S(0.05) * z;  // a little shear
  }
  return f;
}

TYPED_TEST(ThermalTyped, InsulatedBodyConservesHeatOnBothPaths) {
  // Quarter cylinder (two symmetry planes, so image pairs), barrelled upset (the two-hop part is
  // active), rough field, no boundary exchange. The enthalpy changes by round-off on the explicit
  // path (1e-13 relative in double, 2e-6 in float: sums of O(1e3) terms of ~1e2 J). BDF keeps
  // linear invariants, but only to the tolerance of its inexact Newton-Krylov solves: 1e-7
  // relative on CVODE's path (rtol 1e-6; CVODE runs in double for both scalars).
  using S = TypeParam;
  const auto model = BuildReferenceModel(MakeCylinder3D<S>(S(5e-3), S(6e-3), S(1e-3), true),
                                         KernelConfig<S>{KernelType::kWendlandC2, S(1.05)});
  HeatConduction<S, 3> heat(model, Aluminium<S>(), ThermalConfig<S>{});
  const auto f = BarrelledUpset(model);
  auto t = RoughField(model);
  const std::vector<S> source(model.size(), S(0));
  const S limit = heat.DiffusionLimit(f, t);
  EXPECT_TRUE(heat.anisotropic_excess());
  const double h0 = double(heat.TotalHeat(t));
  const double explicit_tol = std::is_same_v<S, float> ? 2e-6 : 1e-13;
  for (int s = 0; s < 20; ++s) {
    const auto report = heat.Advance(S(0.5) * limit, f, source, t);
    ASSERT_EQ(report.status, ThermalStatus::kOk);
    ASSERT_EQ(report.path, ThermalPath::kExplicit);
  }
  const double h1 = double(heat.TotalHeat(t));
  EXPECT_NEAR(h1, h0, explicit_tol * h0);
  for (int s = 0; s < 3; ++s) {
    const auto report = heat.Advance(S(50) * limit, f, source, t);
    ASSERT_EQ(report.status, ThermalStatus::kOk);
    ASSERT_EQ(report.path, ThermalPath::kCvode);
  }
  EXPECT_NEAR(double(heat.TotalHeat(t)), h1, (std::is_same_v<S, float> ? 2e-6 : 1e-7) * h0);
  std::printf("[ figures  ] %s: heat change explicit %.2e, CVODE %.2e (relative)\n",
              std::is_same_v<S, float> ? "float" : "double", std::abs(h1 - h0) / h0,
              std::abs(double(heat.TotalHeat(t)) - h1) / h0);
  // The field has relaxed: the spread is much smaller than the initial +-40 K.
  const auto [lo, hi] = std::minmax_element(t.begin(), t.end());
  EXPECT_LT(double(*hi - *lo), 10.0);
}

TYPED_TEST(ThermalTyped, UniformTemperatureOfAnInsulatedDeformedBodyStaysExactlyUniform) {
  // The pair form has no flux through missing neighbours: a uniform field stays bit-exact at
  // free surfaces, corners and symmetry planes, under any F.
  using S = TypeParam;
  const auto model = BuildReferenceModel(MakeCylinder3D<S>(S(5e-3), S(6e-3), S(1e-3), true),
                                         KernelConfig<S>{KernelType::kWendlandC2, S(1.05)});
  ThermalConfig<S> config;
  config.path = PathChoice::kExplicit;
  HeatConduction<S, 3> heat(model, Aluminium<S>(), config);
  std::vector<S> t(model.size(), S(612.5));
  const std::vector<S> source(model.size(), S(0));
  const auto f = BarrelledUpset(model);
  for (int s = 0; s < 5; ++s)
    ASSERT_EQ(heat.Advance(S(0.01), f, source, t).status, ThermalStatus::kOk);
  for (std::size_t i = 0; i < t.size(); ++i)
    ASSERT_EQ(t[i], S(612.5)) << "particle " << i;
}

// ---------------------------------------------------------------------------------------------
// 1-D transient conduction: a long slab whose face X = 0 is held at T1 from t = 0 through the
// contact conductance with h = 1e9 W/m^2/K (in series with the half-cell depth, so that the face,
// not the first particle, is at T1); the lateral faces are insulated, one (two in 3-D) a symmetry
// plane and the opposite one a free face, and the far end is insulated, 2.4 diffusion lengths
// away.
//   T = T1 + (T0 - T1) erf(X / (2 sqrt(alpha_X t))),
// alpha_X = J k / (F_xx^2 rho0 c) in reference coordinates for F = diag(F_xx, ...).

template <typename S, int Dim>
ReferenceModel<S, Dim> SlabModel(S dx, int length_cells, int width_cells) {
  Vec<S, Dim> hi = Vec<S, Dim>::Constant(S(width_cells) * dx);
  hi[0] = S(length_cells) * dx;
  auto particles = MakeBox<S, Dim>(Dim == 3 ? Geometry::kThreeD : Geometry::kPlaneStrain,
                                   Vec<S, Dim>::Zero(), hi, dx);
  for (int a = 1; a < Dim; ++a)
    particles.mirror[static_cast<std::size_t>(a)] = true;
  return BuildReferenceModel(particles,
                             KernelConfig<S>{KernelType::kWendlandC2, Dim == 3 ? S(1.05) : S(1.2)});
}

template <typename S, int Dim>
void HoldFaceAt(HeatConduction<S, Dim>& heat, S t1) {
  const auto faces = FindSurfaceFaces(heat.model(), SurfaceShape::kBox);
  const auto face = static_cast<std::size_t>(SurfaceFaces<S, Dim>::Face(0, false));
  for (std::size_t i = 0; i < heat.size(); ++i) {
    if (faces.area[i][face] == S(0)) continue;
    heat.contact_area()[i] = faces.area[i][face];
    heat.contact_normal()[i] = -Vec<S, Dim>::Unit(0);
    heat.contact_temperature()[i] = t1;
  }
}

struct ErfResult {
  double worst = 0;  // max |T - T_erf| / |T0 - T1| over all particles
  long steps = 0;
  int cvode_advances = 0;
};

template <typename S, int Dim>
ErfResult RunSlab(PathChoice path, const Mat3<S>& f, int advances) {
  const S dx = S(1e-3);
  const auto model = SlabModel<S, Dim>(dx, 48, 4);
  auto material = Aluminium<S>();
  ThermalConfig<S> config;
  config.path = path;
  config.contact_conductance = S(1e9);
  HeatConduction<S, Dim> heat(model, material, config);
  const S t0 = S(673.15), t1 = S(473.15);
  HoldFaceAt(heat, t1);
  std::vector<S> t(model.size(), t0);
  const std::vector<S> source(model.size(), S(0));
  const auto fs = Uniform<S, Dim>(model.size(), f);
  const double alpha =
      double(f.determinant()) * double(Diffusivity(material)) / (double(f(0, 0)) * double(f(0, 0)));
  const double t_end = 100e-6 / alpha;  // diffusion length 2 sqrt(alpha t) = 20 dx
  ErfResult result;
  const S dt = S(t_end / advances);
  for (int s = 0; s < advances; ++s) {
    const auto report = heat.Advance(dt, fs, source, t);
    EXPECT_EQ(report.status, ThermalStatus::kOk);
    result.steps += report.steps;
    result.cvode_advances += report.path == ThermalPath::kCvode ? 1 : 0;
  }
  for (std::size_t i = 0; i < model.size(); ++i) {
    const double x = double(model.position[i][0]);
    const double exact =
        double(t1) + double(t0 - t1) * std::erf(x / (2 * std::sqrt(alpha * t_end)));
    result.worst = std::max(result.worst, std::abs(double(t[i]) - exact) / double(t0 - t1));
  }
  return result;
}

TYPED_TEST(ThermalTyped, SlabFaceJumpMatchesErfExplicitPlaneStrain) {
  // Explicit path forced; 1 % of the jump.
  using S = TypeParam;
  const auto r = RunSlab<S, 2>(PathChoice::kExplicit, Diag(1, 1, 1).cast<S>(), 200);
  EXPECT_EQ(r.cvode_advances, 0);
  EXPECT_LT(r.worst, 0.01);
  std::printf("[ figures  ] erf slab, plane strain, explicit (%ld steps): %.3f %% of the jump\n",
              r.steps, 100 * r.worst);
}

TYPED_TEST(ThermalTyped, SlabFaceJumpMatchesErfCvodePlaneStrain) {
  // CVODE path forced, 10 mechanical steps of 0.36 s (about 100x the explicit limit); 1 %.
  using S = TypeParam;
  const auto r = RunSlab<S, 2>(PathChoice::kCvode, Diag(1, 1, 1).cast<S>(), 10);
  EXPECT_EQ(r.cvode_advances, 10);
  EXPECT_LT(r.worst, 0.01);
  std::printf(
      "[ figures  ] erf slab, plane strain, CVODE (%ld internal steps): %.3f %% of the jump\n",
      r.steps, 100 * r.worst);
}

TEST(ThermalSlab, FaceJumpMatchesErf3DBothPaths) {
  // 3-D slab 48 x 4 x 4 cells, h = 1.05 dx; 1 % of the jump on both paths.
  const auto e = RunSlab<double, 3>(PathChoice::kExplicit, Diag(1, 1, 1), 200);
  const auto c = RunSlab<double, 3>(PathChoice::kCvode, Diag(1, 1, 1), 10);
  EXPECT_LT(e.worst, 0.01);
  EXPECT_LT(c.worst, 0.01);
  std::printf("[ figures  ] erf slab, 3-D: explicit %.3f %%, CVODE %.3f %% (%ld steps)\n",
              100 * e.worst, 100 * c.worst, c.steps);
}

TEST(ThermalSlab, StretchedSlabConductsAsThePullBackSays) {
  // F = diag(2, 1, 1): J = 2, C^-1_xx = 1/4, so alpha_X = J alpha0 / 4 = alpha0 / 2 in reference
  // coordinates (alpha / 4 with the current diffusivity alpha = J alpha0, the density having
  // halved). The isochoric stretch diag(2, 1/2, 1) gives alpha0 / 4. The slab's conduction along
  // X must follow, 1 % of the jump; the face is held through the Nanson-mapped area and depth.
  for (const Mat3<double>& f : {Diag(2, 1, 1), Diag(2, 0.5, 1)}) {
    const auto r = RunSlab<double, 2>(PathChoice::kExplicit, f, 200);
    EXPECT_LT(r.worst, 0.01) << "F =\n" << f;
    std::printf("[ figures  ] stretched slab F = diag(%g, %g, %g): %.3f %% of the jump\n", f(0, 0),
                f(1, 1), f(2, 2), 100 * r.worst);
  }
  const auto r3 = RunSlab<double, 3>(PathChoice::kCvode, Diag(2, 1, 1), 10);
  EXPECT_LT(r3.worst, 0.01) << "3-D, F = diag(2, 1, 1)";
  std::printf("[ figures  ] stretched slab 3-D F = diag(2, 1, 1), CVODE: %.3f %% of the jump\n",
              100 * r3.worst);
}

TEST(ThermalOperator, FreeFaceRowsConductAlongTheFaceLikeTheInterior) {
  // The ghost completion: on a free face of a 3-D box (h = 1.05 dx) a field varying only along
  // the face, T = T0 + 1/2 A_xx x^2 + A_xy x y, gets the interior rate K0 : A / (rho c) in the
  // face row and the row below (1e-8), away from edges. Without it the face row conducts 15 %
  // less along the face.
  const double dx = 1e-3;
  const Vec<double, 3> lo = Vec<double, 3>::Zero(), hi = Vec<double, 3>::Constant(12 * dx);
  const auto model = BuildReferenceModel(MakeBox<double, 3>(Geometry::kThreeD, lo, hi, dx),
                                         KernelConfig<double>{KernelType::kWendlandC2, 1.05});
  const auto material = Aluminium<double>();
  HeatConduction<double, 3> heat(model, material, ThermalConfig<double>{});
  for (const Mat3<double>& f : {Diag(1, 1, 1), Diag(1.2, 1, 0.9)}) {
    std::vector<double> t(model.size()), rate(model.size());
    const double axx = 2e5, axy = -0.7e5;  // [K/m^2]
    for (std::size_t i = 0; i < model.size(); ++i) {
      const double x = model.position[i][0] - 6 * dx, y = model.position[i][1] - 6 * dx;
      t[i] = 700.0 + 0.5 * axx * x * x + axy * x * y;
    }
    ASSERT_EQ(heat.HeatingRate(Uniform<double, 3>(model.size(), f),
                               std::vector<double>(model.size(), 0.0), t, rate),
              ThermalStatus::kOk);
    const Mat<double, 3> k0 =
        f.determinant() * (f.transpose() * f).inverse() * material.conductivity;
    const double expected =
        (k0(0, 0) * axx + 2 * k0(0, 1) * axy) / (material.density * material.specific_heat);
    int checked = 0;
    for (std::size_t i = 0; i < model.size(); ++i) {
      const auto& x = model.position[i];
      const double lateral = std::min({x[0], x[1], hi[0] - x[0], hi[1] - x[1]});
      if (lateral < 4 * model.smoothing_length || x[2] < hi[2] - 2 * dx) continue;
      ++checked;
      ASSERT_NEAR(rate[i], expected, 1e-8 * std::abs(expected)) << "particle at z = " << x[2];
    }
    EXPECT_EQ(checked, 2 * 4 * 4);
  }
}

// ---------------------------------------------------------------------------------------------
// Axisymmetric steady state: a cylinder with a uniform source q, its side held at T_s (contact
// conductance h = 1e9 W/m^2/K on the outer ring faces) and insulated ends:
//   T(r) = T_s + q (R^2 - r^2) / (4 k).
// CVODE takes 10 steps of 2 s (the slowest mode decays in R^2 / (5.8 alpha) = 0.5 s). 1 % of the
// centre-to-surface rise, every particle.

TEST(ThermalAxisymmetric, SteadyStateWithUniformSourceMatchesTheParabola) {
  const double radius = 12.7e-3, dx = radius / 9, height = 8 * dx;
  const auto model = BuildReferenceModel(MakeAxisymmetricCylinder<double>(radius, height, dx),
                                         KernelConfig<double>{});
  const auto material = Aluminium<double>();
  ThermalConfig<double> config;
  config.contact_conductance = 1e9;
  HeatConduction<double, 2> heat(model, material, config);
  const double ts = 673.15, rise = 20.0;
  const double q = 4 * material.conductivity * rise / (radius * radius);  // [W/m^3]
  const auto faces = FindSurfaceFaces(model, SurfaceShape::kBox);
  const auto side = static_cast<std::size_t>(SurfaceFaces<double, 2>::Face(0, true));
  for (std::size_t i = 0; i < model.size(); ++i) {
    heat.contact_area()[i] = faces.area[i][side];
    heat.contact_normal()[i] = Vec<double, 2>::Unit(0);
    heat.contact_temperature()[i] = ts;
  }
  std::vector<double> t(model.size(), ts);
  const std::vector<double> source(model.size(), q);
  const auto identity = Uniform<double, 2>(model.size(), Diag(1, 1, 1));
  for (int s = 0; s < 10; ++s) {
    const auto report = heat.Advance(2.0, identity, source, t);
    ASSERT_EQ(report.status, ThermalStatus::kOk);
    ASSERT_EQ(report.path, ThermalPath::kCvode);
  }
  double worst = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const double r = model.position[i][0];
    const double exact = ts + q * (radius * radius - r * r) / (4 * material.conductivity);
    worst = std::max(worst, std::abs(t[i] - exact) / rise);
  }
  EXPECT_LT(worst, 0.01);
  std::printf("[ figures  ] axisymmetric steady state: %.3f %% of the rise\n", 100 * worst);
}

// ---------------------------------------------------------------------------------------------
// The stiff case: the axisymmetric billet (R = 12.7 mm, H = 25.4 mm, dx = R / 9) at 400 C, dies
// at 200 C on both ends (h = 2e4 W/m^2/K), air at 20 C on the side (h = 20), plastic heating
// 5e7 W/m^3, upset by 10 % over the run (F = diag(l, 1/l^2) in (r, z), F_tt = l). Mechanical
// steps of 100x the diffusion limit: Advance() must take CVODE by itself, stay stable and be
// within 1 % of the 200 K die-billet difference of a forced explicit run (sub-stepped at
// 0.9 dt_T). Both re-initialisation policies are run and their CVODE step counts reported.

struct StiffRun {
  std::vector<double> t;
  long steps = 0;
  int cvode = 0, reinits = 0;
};

StiffRun RunStiff(PathChoice path, ReinitPolicy reinit, int steps, double dt_factor) {
  const double radius = 12.7e-3, dx = radius / 9;
  const auto model = BuildReferenceModel(MakeAxisymmetricCylinder<double>(radius, 2 * radius, dx),
                                         KernelConfig<double>{});
  ThermalConfig<double> config;
  config.path = path;
  config.reinit = reinit;
  config.contact_conductance = 2e4;
  config.convection_coefficient = 20;
  HeatConduction<double, 2> heat(model, Aluminium<double>(), config);
  const auto faces = FindSurfaceFaces(model, SurfaceShape::kBox);
  for (std::size_t i = 0; i < model.size(); ++i) {
    const auto& a = faces.area[i];
    const double top = a[SurfaceFaces<double, 2>::Face(1, true)];
    const double bottom = a[SurfaceFaces<double, 2>::Face(1, false)];
    heat.contact_area()[i] = top + bottom;
    heat.contact_normal()[i] = Vec<double, 2>(0, top > 0 ? 1 : -1);
    heat.contact_temperature()[i] = 473.15;
    heat.convection_area()[i] = a[SurfaceFaces<double, 2>::Face(0, true)];
    heat.convection_normal()[i] = Vec<double, 2>::Unit(0);
  }
  StiffRun run;
  run.t.assign(model.size(), 673.15);
  const std::vector<double> source(model.size(), 5e7);
  std::vector<Mat3<double>> f(model.size(), Diag(1, 1, 1));
  const double dt = dt_factor * heat.DiffusionLimit(f, run.t);
  for (int s = 0; s < steps; ++s) {
    const double l = 1 + 0.1 * (s + 1) / steps;
    std::fill(f.begin(), f.end(), Diag(l, 1 / (l * l), l));
    const auto report = heat.Advance(dt, f, source, run.t);
    EXPECT_EQ(report.status, ThermalStatus::kOk) << "step " << s;
    run.steps += report.steps;
    run.cvode += report.path == ThermalPath::kCvode ? 1 : 0;
    run.reinits += report.reinitialised ? 1 : 0;
  }
  return run;
}

double WorstDifference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}

TEST(ThermalStiff, HundredTimesTheDiffusionLimitTakesCvodeAndMatchesExplicit) {
  const int steps = 20;
  const auto keep = RunStiff(PathChoice::kAuto, ReinitPolicy::kWhenStateChanged, steps, 100);
  const auto every = RunStiff(PathChoice::kAuto, ReinitPolicy::kEveryAdvance, steps, 100);
  const auto reference =
      RunStiff(PathChoice::kExplicit, ReinitPolicy::kWhenStateChanged, steps, 100);
  EXPECT_EQ(keep.cvode, steps);
  EXPECT_EQ(every.cvode, steps);
  EXPECT_EQ(reference.cvode, 0);
  EXPECT_EQ(keep.reinits, 1);  // only the first step
  EXPECT_EQ(every.reinits, steps);
  const double range = 200.0;  // die-billet difference [K]
  EXPECT_LT(WorstDifference(keep.t, reference.t), 0.01 * range);
  EXPECT_LT(WorstDifference(every.t, reference.t), 0.01 * range);
  const auto [lo, hi] = std::minmax_element(keep.t.begin(), keep.t.end());
  EXPECT_GT(*lo, 473.15);  // stable and bounded by the die and the heated core
  EXPECT_LT(*hi, 800.0);
  std::printf(
      "[ figures  ] stiff billet, %d steps of 100 dt_T: explicit %ld sub-steps; CVODE %ld steps "
      "(reinit when changed, %.4f K off) vs %ld (reinit every step, %.4f K off)\n",
      steps, reference.steps, keep.steps, WorstDifference(keep.t, reference.t), every.steps,
      WorstDifference(every.t, reference.t));
}

TEST(ThermalStiff, SuddenDieContactAndDieTemperatureChangeNeedNoReinit) {
  // 30 steps of 100 dt_T; plastic heating starts at step 5, the dies (h = 5e4 W/m^2/K) touch at
  // step 10 at 200 C and drop to 100 C at step 20. Without re-initialisation CVODE's error control
  // follows the jumps: within 1 % of the 300 K range of an explicit run, like re-initialising.
  auto run = [](PathChoice path, ReinitPolicy reinit, long* steps) {
    const double radius = 12.7e-3, dx = radius / 9;
    const auto model = BuildReferenceModel(MakeAxisymmetricCylinder<double>(radius, 2 * radius, dx),
                                           KernelConfig<double>{});
    ThermalConfig<double> config;
    config.path = path;
    config.reinit = reinit;
    config.contact_conductance = 5e4;
    HeatConduction<double, 2> heat(model, Aluminium<double>(), config);
    const auto faces = FindSurfaceFaces(model, SurfaceShape::kBox);
    std::vector<double> t(model.size(), 673.15), source(model.size(), 0.0);
    const auto f = Uniform<double, 2>(model.size(), Diag(1, 1, 1));
    const double dt = 100 * heat.DiffusionLimit(f, t);
    *steps = 0;
    for (int s = 0; s < 30; ++s) {
      for (std::size_t i = 0; i < model.size() && s == 10; ++i) {
        const double top = faces.area[i][SurfaceFaces<double, 2>::Face(1, true)];
        heat.contact_area()[i] = top + faces.area[i][SurfaceFaces<double, 2>::Face(1, false)];
        heat.contact_normal()[i] = Vec<double, 2>(0, top > 0 ? 1 : -1);
        heat.contact_temperature()[i] = 473.15;
      }
      if (s == 20)
        std::fill(heat.contact_temperature().begin(), heat.contact_temperature().end(), 373.15);
      if (s == 5) std::fill(source.begin(), source.end(), 5e7);
      const auto report = heat.Advance(dt, f, source, t);
      EXPECT_EQ(report.status, ThermalStatus::kOk);
      *steps += report.steps;
    }
    return t;
  };
  long explicit_steps = 0, keep_steps = 0, every_steps = 0;
  const auto reference =
      run(PathChoice::kExplicit, ReinitPolicy::kWhenStateChanged, &explicit_steps);
  const auto keep = run(PathChoice::kAuto, ReinitPolicy::kWhenStateChanged, &keep_steps);
  const auto every = run(PathChoice::kAuto, ReinitPolicy::kEveryAdvance, &every_steps);
  EXPECT_LT(WorstDifference(keep, reference), 0.01 * 300.0);
  EXPECT_LT(WorstDifference(every, reference), 0.01 * 300.0);
  std::printf(
      "[ figures  ] jumps: explicit %ld sub-steps; CVODE %ld steps (%.4f K off) without reinit, "
      "%ld (%.4f K off) with\n",
      explicit_steps, keep_steps, WorstDifference(keep, reference), every_steps,
      WorstDifference(every, reference));
}

// ---------------------------------------------------------------------------------------------
// Zero allocation: after construction (which warms CVODE up), Advance() allocates nothing on
// either path, whatever changes between calls (F, source, boundary arrays, temperatures).

TYPED_TEST(ThermalTyped, AdvanceAllocatesNothingOnEitherPath) {
  using S = TypeParam;
  const S radius = S(12.7e-3), dx = radius / S(9);
  const auto model = BuildReferenceModel(MakeAxisymmetricCylinder<S>(radius, S(2) * radius, dx),
                                         KernelConfig<S>{});
  for (const ReinitPolicy policy : {ReinitPolicy::kWhenStateChanged, ReinitPolicy::kEveryAdvance}) {
    ThermalConfig<S> config;
    config.reinit = policy;
    config.contact_conductance = S(2e4);
    HeatConduction<S, 2> heat(model, Aluminium<S>(), config);
    std::vector<S> t(model.size(), S(673.15)), rate(model.size());
    std::vector<S> source(model.size(), S(1e7));
    std::vector<Mat3<S>> f(model.size(), Mat3<S>::Identity());
    const S limit = heat.DiffusionLimit(f, t);
    forgetwin::test::HeapGuard guard("HeatConduction::Advance");
    for (int s = 0; s < 6; ++s) {
      heat.contact_area()[0] = S(1e-5) * S(s);
      heat.contact_temperature()[0] = S(473.15);
      f[3](0, 0) = S(1) + S(0.01) * S(s);
      source[5] = S(2e7);
      EXPECT_EQ(heat.Advance(S(0.5) * limit, f, source, t).path, ThermalPath::kExplicit);
      EXPECT_EQ(heat.Advance(S(100) * limit, f, source, t).path, ThermalPath::kCvode);
      EXPECT_EQ(heat.Advance(S(100) * limit, f, source, t).status, ThermalStatus::kOk);
      t[7] += S(1);  // changed from outside: re-initialises
      EXPECT_EQ(heat.Advance(S(100) * limit, f, source, t).status, ThermalStatus::kOk);
    }
    EXPECT_GT(heat.TotalHeat(t) + heat.DiffusionLimit(f, t), S(0));
    EXPECT_EQ(heat.HeatingRate(f, source, t, rate), ThermalStatus::kOk);
    EXPECT_EQ(guard.Allocations(), 0);
  }
}

// ---------------------------------------------------------------------------------------------
// Path selection, sub-steps and the explicit limit.

TEST(ThermalPathChoice, AutoTakesExplicitUpToTheSubStepBudgetThenCvode) {
  const auto model = SlabModel<double, 2>(1e-3, 20, 3);
  std::vector<double> t(model.size(), 650.0);
  for (std::size_t i = 0; i < t.size(); i += 2)
    t[i] = 700.0;
  const std::vector<double> source(model.size(), 0.0);
  const auto f = Uniform<double, 2>(model.size(), Diag(1, 1, 1));
  ThermalConfig<double> config;  // safety 0.9, max_explicit_substeps 1
  HeatConduction<double, 2> one(model, Aluminium<double>(), config);
  const double limit = one.DiffusionLimit(f, t);
  auto t1 = t;
  auto r = one.Advance(0.8 * limit, f, source, t1);
  EXPECT_EQ(r.path, ThermalPath::kExplicit);
  EXPECT_EQ(r.steps, 1);
  EXPECT_DOUBLE_EQ(r.diffusion_limit, limit);
  r = one.Advance(2.5 * limit, f, source, t1);
  EXPECT_EQ(r.path, ThermalPath::kCvode);
  config.max_explicit_substeps = 4;
  HeatConduction<double, 2> four(model, Aluminium<double>(), config);
  auto t4 = t;
  r = four.Advance(2.5 * limit, f, source, t4);
  EXPECT_EQ(r.path, ThermalPath::kExplicit);
  EXPECT_EQ(r.steps, 3);  // ceil(2.5 / 0.9)
  r = four.Advance(4.0 * limit, f, source, t4);
  EXPECT_EQ(r.path, ThermalPath::kCvode);  // 5 sub-steps > 4
}

TEST(ThermalPathChoice, OperatorBoundIsTheBindingLimitAndIsStable) {
  // Eq. 25 alone (dx^2 / 2 alpha) is too long for this operator (1.5x on the 2-D lattice with
  // h = 1.2 dx); the Gershgorin bound is the smaller and stable: forward Euler at 0.9 of it keeps
  // a checkerboard (the operator's fastest mode) within its initial bounds over 100 steps (no
  // overshoot, 1e-9 K); one step flips and damps it (amplification in (-0.9, 0)).
  const auto model = SlabModel<double, 2>(1e-3, 16, 16);
  const auto material = Aluminium<double>();
  ThermalConfig<double> config;
  config.path = PathChoice::kExplicit;
  HeatConduction<double, 2> heat(model, material, config);
  std::vector<double> t(model.size()), sign(model.size());
  for (std::size_t i = 0; i < model.size(); ++i) {
    const auto& x = model.position[i];
    const int parity = (static_cast<int>(x[0] / 1e-3) + static_cast<int>(x[1] / 1e-3)) % 2;
    sign[i] = parity == 0 ? 1.0 : -1.0;
    t[i] = 650.0 + 10.0 * sign[i];
  }
  auto checkerboard = [&] {
    double c = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      c += sign[i] * (t[i] - 650.0);
    return c / double(t.size());
  };
  const auto f = Uniform<double, 2>(model.size(), Diag(1, 1, 1));
  const std::vector<double> source(model.size(), 0.0);
  const double limit = heat.DiffusionLimit(f, t);
  const double fourier = 1e-6 / (2 * Diffusivity(material));
  EXPECT_LT(limit, fourier);
  std::printf("[ figures  ] explicit limit: operator bound %.3g s, Eq. 25 %.3g s\n", limit,
              fourier);
  const double c0 = checkerboard();
  for (int s = 0; s < 100; ++s) {
    ASSERT_EQ(heat.Advance(0.9 * limit, f, source, t).steps, 1);
    if (s == 0) {
      const double g = checkerboard() / c0;
      EXPECT_TRUE(g > -0.9 && g < 0.0) << "amplification " << g;
      std::printf("[ figures  ] checkerboard amplification per step at 0.9 dt_T: %.3f\n", g);
    }
    for (const double v : t)
      ASSERT_TRUE(v >= 640.0 - 1e-9 && v <= 660.0 + 1e-9) << "step " << s;
  }
}

TEST(ThermalPathChoice, CoefficientsRefreshWhenTheStrainExceedsTheTolerance) {
  // refresh_strain = 1e-4: a change of F by 0.5e-4 reuses the coefficients (rate bit-identical
  // to the previous F's), by 2e-4 recomputes them (bit-identical to a fresh object at that F);
  // refresh_strain = 0 recomputes whenever F changes.
  const auto model = SlabModel<double, 2>(1e-3, 8, 4);
  std::vector<double> t(model.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    t[i] = 650.0 + 5.0 * double(i % 5);
  const std::vector<double> source(model.size(), 0.0);
  auto rate_at = [&](HeatConduction<double, 2>& heat, double stretch) {
    std::vector<double> rate(model.size());
    EXPECT_EQ(heat.HeatingRate(Uniform<double, 2>(model.size(), Diag(1.2 + stretch, 0.9, 1)),
                               source, t, rate),
              ThermalStatus::kOk);
    return rate;
  };
  for (const double tolerance : {1e-4, 0.0}) {
    ThermalConfig<double> config;
    config.refresh_strain = tolerance;
    HeatConduction<double, 2> heat(model, Aluminium<double>(), config);
    HeatConduction<double, 2> fresh_small(model, Aluminium<double>(), config);
    HeatConduction<double, 2> fresh_large(model, Aluminium<double>(), config);
    const auto base = rate_at(heat, 0.0);
    const auto small = rate_at(heat, 0.5e-4);
    const auto large = rate_at(heat, 2.5e-4);  // 2.5e-4 from the last refresh at 0
    EXPECT_EQ(small == base, tolerance > 0) << "tolerance " << tolerance;
    EXPECT_EQ(small == rate_at(fresh_small, 0.5e-4), tolerance == 0) << "tolerance " << tolerance;
    EXPECT_EQ(large, rate_at(fresh_large, 2.5e-4)) << "tolerance " << tolerance;
  }
}

// ---------------------------------------------------------------------------------------------
// Boundary exchange.

TEST(ThermalBoundary, ContactHeatFlowFollowsTheCurrentAreaAndDepth) {
  // A box upset by F = diag(l, l, 1/l^2): a top face of reference area A0 now has l^2 A0
  // (Nanson) and the half-cell depth dx/2 is now dx / (2 l^2). Heat into the body at a uniform
  // temperature = sum h_eff A (T_die - T), h_eff = h / (1 + h depth / k); 1e-12 relative.
  const double dx = 1e-3;
  const auto model =
      BuildReferenceModel(MakeBox<double, 3>(Geometry::kThreeD, Vec<double, 3>::Zero(),
                                             Vec<double, 3>(5e-3, 4e-3, 3e-3), dx),
                          KernelConfig<double>{KernelType::kWendlandC2, 1.05});
  const auto material = Aluminium<double>();
  ThermalConfig<double> config;
  config.contact_conductance = 5e4;
  HeatConduction<double, 3> heat(model, material, config);
  const auto faces = FindSurfaceFaces(model, SurfaceShape::kBox);
  const auto top = static_cast<std::size_t>(SurfaceFaces<double, 3>::Face(2, true));
  double a0 = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    heat.contact_area()[i] = faces.area[i][top];
    heat.contact_normal()[i] = Vec<double, 3>::Unit(2);
    heat.contact_temperature()[i] = 473.15;
    a0 += faces.area[i][top];
  }
  EXPECT_NEAR(a0, 5e-3 * 4e-3, 1e-15);
  const double l = 1.3, t0 = 673.15;
  const std::vector<double> t(model.size(), t0), source(model.size(), 0.0);
  std::vector<double> rate(model.size());
  ASSERT_EQ(
      heat.HeatingRate(Uniform<double, 3>(model.size(), Diag(l, l, 1 / (l * l))), source, t, rate),
      ThermalStatus::kOk);
  double flow = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    flow += rate[i] * material.density * material.specific_heat * model.volume[i];
  }
  const double depth = 0.5 * dx / (l * l);
  const double h_eff = 5e4 / (1 + 5e4 * depth / material.conductivity);
  EXPECT_NEAR(flow, h_eff * l * l * a0 * (473.15 - t0), 1e-12 * std::abs(flow));
  // Nanson directly: F = diag(2, 1, 1) keeps the x face, doubles the y face.
  EXPECT_DOUBLE_EQ((CurrentArea<double, 3>(Diag(2, 1, 1), Vec<double, 3>::Unit(0), 1.0)), 1.0);
  EXPECT_DOUBLE_EQ((CurrentArea<double, 3>(Diag(2, 1, 1), Vec<double, 3>::Unit(1), 1.0)), 2.0);
}

TEST(ThermalBoundary, ConvectionCoolsAtTheAmbientRateAndSurfaceDepthMatters) {
  // A thin plate whose every particle exposes its top face: heat flow = h_eff A (T_air - T),
  // and surface_depth_over_dx = 0 gives the plain h A (T_air - T); 1e-12 relative.
  const auto model = SlabModel<double, 2>(1e-3, 6, 2);
  const auto material = Aluminium<double>();
  for (const double depth : {0.5, 0.0}) {
    ThermalConfig<double> config;
    config.convection_coefficient = 3e4;
    config.ambient_temperature = 300.0;
    config.surface_depth_over_dx = depth;
    HeatConduction<double, 2> heat(model, material, config);
    const auto faces = FindSurfaceFaces(model, SurfaceShape::kBox);
    double area = 0;
    for (std::size_t i = 0; i < model.size(); ++i) {
      heat.convection_area()[i] = faces.area[i][SurfaceFaces<double, 2>::Face(1, true)];
      area += heat.convection_area()[i];
    }
    const std::vector<double> t(model.size(), 700.0), source(model.size(), 0.0);
    std::vector<double> rate(model.size());
    ASSERT_EQ(heat.HeatingRate(Uniform<double, 2>(model.size(), Diag(1, 1, 1)), source, t, rate),
              ThermalStatus::kOk);
    double flow = 0;
    for (std::size_t i = 0; i < model.size(); ++i) {
      flow += rate[i] * material.density * material.specific_heat * model.volume[i];
    }
    const double h_eff = 3e4 / (1 + 3e4 * depth * 1e-3 / material.conductivity);
    EXPECT_NEAR(flow, h_eff * area * (300.0 - 700.0), 1e-12 * std::abs(flow)) << "depth " << depth;
  }
}

TEST(ThermalBoundary, SurfaceFacesGiveTheBodyAreas) {
  // Box: free faces add up to its surface exactly (1e-12). Axisymmetric cylinder: side 2 pi R H,
  // ends pi R^2 each, exactly. 3-D quarter cylinder: the two symmetry planes are plane faces,
  // the side is within 2 % of pi R H / 2 (the projected-area rule on the staircase) and the ends
  // within 3 % of pi R^2 / 4 (the lattice disc).
  const double dx = 1e-3;
  {
    const auto model =
        BuildReferenceModel(MakeBox<double, 3>(Geometry::kThreeD, Vec<double, 3>::Zero(),
                                               Vec<double, 3>(6e-3, 4e-3, 5e-3), dx),
                            KernelConfig<double>{KernelType::kWendlandC2, 1.05});
    const auto faces = FindSurfaceFaces(model, SurfaceShape::kBox);
    double total = 0;
    for (const auto& a : faces.area)
      for (const double v : a)
        total += v;
    EXPECT_NEAR(total, 2 * (24e-6 + 20e-6 + 30e-6), 1e-18);
  }
  {
    const double radius = 12.7e-3, d = radius / 9, height = 2 * radius;
    const auto model = BuildReferenceModel(MakeAxisymmetricCylinder<double>(radius, height, d),
                                           KernelConfig<double>{});
    const auto faces = FindSurfaceFaces(model, SurfaceShape::kBox);
    double side = 0, top = 0, bottom = 0, axis = 0;
    for (std::size_t i = 0; i < model.size(); ++i) {
      side += faces.area[i][SurfaceFaces<double, 2>::Face(0, true)];
      top += faces.area[i][SurfaceFaces<double, 2>::Face(1, true)];
      bottom += faces.area[i][SurfaceFaces<double, 2>::Face(1, false)];
      axis += faces.area[i][SurfaceFaces<double, 2>::Face(0, false)];
    }
    EXPECT_NEAR(side, 2 * Pi<double>() * radius * height, 1e-15);
    EXPECT_NEAR(top, Pi<double>() * radius * radius, 1e-15);
    EXPECT_NEAR(bottom, Pi<double>() * radius * radius, 1e-15);
    EXPECT_EQ(axis, 0.0);  // the axis is no surface
  }
  {
    const double radius = 10e-3, height = 6e-3;
    const auto model = BuildReferenceModel(MakeCylinder3D<double>(radius, height, dx, true),
                                           KernelConfig<double>{KernelType::kWendlandC2, 1.05});
    const auto faces = FindSurfaceFaces(model, SurfaceShape::kCylinder);
    double side = 0, ends = 0, planes = 0;
    for (std::size_t i = 0; i < model.size(); ++i) {
      for (int f = 0; f < 4; ++f)
        side += faces.area[i][static_cast<std::size_t>(f)];
      ends += faces.area[i][4] + faces.area[i][5];
      for (const double v : faces.plane_area[i])
        planes += v;
    }
    EXPECT_NEAR(side, Pi<double>() * radius * height / 2,
                0.02 * Pi<double>() * radius * height / 2);
    EXPECT_NEAR(ends, Pi<double>() * radius * radius / 2,
                0.03 * Pi<double>() * radius * radius / 2);
    EXPECT_NEAR(planes, 2 * radius * height, 1e-15);
  }
}

// ---------------------------------------------------------------------------------------------
// Material laws, inputs, determinism.

TEST(ThermalMaterialLaws, EachSlopeChangesTheRateAsItsLawSays) {
  // Near the centre of a box (|grad T| small), dT/dt = k(T) K0:A/k0 / (rho(T) c(T)) plus the
  // physical k'(T) |grad T|^2 term; with T ~ 800 K and slopes 5e-4/K every property differs by
  // 6 % from its value at T_ref = 673 K, and the rate matches each law to 1e-4 relative.
  const double dx = 1e-3;
  const auto model =
      BuildReferenceModel(MakeBox<double, 3>(Geometry::kThreeD, Vec<double, 3>::Zero(),
                                             Vec<double, 3>::Constant(11e-3), dx),
                          KernelConfig<double>{KernelType::kWendlandC2, 1.05});
  const std::size_t centre = 5 + 11 * (5 + 11 * 5);
  ASSERT_LT((model.position[centre] - Vec<double, 3>::Constant(5.5e-3)).norm(), 1e-12);
  std::vector<double> t(model.size()), rate(model.size());
  const double a = 1e5;  // T = 800 + a |X - Xc|^2 / 2: Laplacian 3 a
  for (std::size_t i = 0; i < model.size(); ++i) {
    t[i] = 800.0 + 0.5 * a * (model.position[i] - model.position[centre]).squaredNorm();
  }
  const std::vector<double> source(model.size(), 0.0);
  const auto f = Uniform<double, 3>(model.size(), Diag(1, 1, 1));
  for (int law = 0; law < 4; ++law) {
    ThermalMaterial<double> m;
    if (law == 1) m.conductivity_slope = 5e-4;
    if (law == 2) m.specific_heat_slope = 5e-4;
    if (law == 3) m.density_slope = 5e-4;
    HeatConduction<double, 3> heat(model, m, ThermalConfig<double>{});
    ASSERT_EQ(heat.HeatingRate(f, source, t, rate), ThermalStatus::kOk);
    const double expected =
        m.Conductivity(800.0) * 3 * a / (m.Density(800.0) * m.SpecificHeat(800.0));
    EXPECT_NEAR(rate[centre], expected, 1e-4 * expected) << "law " << law;
    if (law > 0) {
      const double base =
          ThermalMaterial<double>{}.conductivity * 3 * a /
          (ThermalMaterial<double>{}.density * ThermalMaterial<double>{}.specific_heat);
      EXPECT_GT(std::abs(rate[centre] / base - 1), 0.05) << "law " << law << " has no effect";
    }
  }
}

TEST(ThermalMaterialLaws, TotalHeatIsTheEnthalpyIntegral) {
  // sum V0 int_0^T rho(T') c(T') dT' against Simpson's rule with 2000 intervals: 1e-10 relative.
  const auto model = SlabModel<double, 2>(1e-3, 4, 2);
  ThermalMaterial<double> m;
  m.density_slope = -3e-5;
  m.specific_heat_slope = 4e-4;
  m.min_temperature = 1.0;
  HeatConduction<double, 2> heat(model, m, ThermalConfig<double>{});
  std::vector<double> t(model.size());
  double expected = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    t[i] = 500.0 + 10.0 * double(i);
    const int n = 2000;
    const double step = t[i] / n;
    double integral = 0;
    for (int k = 0; k <= n; ++k) {
      const double w = (k == 0 || k == n) ? 1 : (k % 2 == 1 ? 4 : 2);
      integral += w * m.Density(k * step) * m.SpecificHeat(k * step);
    }
    expected += model.volume[i] * integral * step / 3;
  }
  EXPECT_NEAR(heat.TotalHeat(t), expected, 1e-10 * expected);
}

TEST(ThermalInputs, BadConfigurationThrowsNamingTheValue) {
  const auto model = SlabModel<double, 2>(1e-3, 4, 2);
  auto expect_throw = [&](const ThermalMaterial<double>& m, const ThermalConfig<double>& c,
                          const std::string& words) {
    try {
      HeatConduction<double, 2> heat(model, m, c);
      ADD_FAILURE() << "no exception; expected one naming " << words;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  ThermalMaterial<double> m;
  m.conductivity = -1;
  expect_throw(m, {}, "conductivity = -1");
  m = {};
  m.conductivity_slope = -2e-3;  // k(1500 K) = 150 (1 - 1.65) < 0
  expect_throw(m, {}, "conductivity at the range end");
  m = {};
  m.density = 0;
  expect_throw(m, {}, "density = 0");
  ThermalConfig<double> c;
  c.safety = 1.5;
  expect_throw({}, c, "safety = 1.5");
  c = {};
  c.max_explicit_substeps = 0;
  expect_throw({}, c, "max_explicit_substeps = 0");
  c = {};
  c.contact_conductance = -5;
  expect_throw({}, c, "contact_conductance = -5");
  c = {};
  c.absolute_tolerance = 0;
  expect_throw({}, c, "absolute_tolerance = 0");
  c = {};
  c.refresh_strain = -1e-4;
  expect_throw({}, c, "refresh_strain = -0.0001");
}

TEST(ThermalInputs, BadInputsReturnAStatusAndLeaveTheTemperatures) {
  const auto model = SlabModel<double, 2>(1e-3, 4, 2);
  HeatConduction<double, 2> heat(model, Aluminium<double>(), ThermalConfig<double>{});
  const std::size_t n = model.size();
  const auto f = Uniform<double, 2>(n, Diag(1, 1, 1));
  const std::vector<double> source(n, 0.0);
  std::vector<double> t(n, 650.0);
  EXPECT_EQ(heat.Advance(-1.0, f, source, t).status, ThermalStatus::kBadInput);
  EXPECT_EQ(heat.Advance(0.1, f, std::vector<double>(n - 1, 0.0), t).status,
            ThermalStatus::kBadInput);
  t[2] = std::nan("");
  EXPECT_EQ(heat.Advance(0.1, f, source, t).status, ThermalStatus::kNonFinite);
  t[2] = 100.0;  // below the material's 200 K
  EXPECT_EQ(heat.Advance(0.1, f, source, t).status, ThermalStatus::kTemperatureOutOfRange);
  EXPECT_EQ(t[2], 100.0);
  t[2] = 650.0;
  auto singular = f;
  singular[1](1, 1) = 0.0;
  EXPECT_EQ(heat.Advance(0.1, singular, source, t).status, ThermalStatus::kNonFinite);
  for (const double v : t)
    EXPECT_EQ(v, 650.0);
  EXPECT_STREQ(ToString(ThermalStatus::kCvodeFailure), "CVODE failed");
}

TEST(ThermalDeterminism, TwoRunsGiveIdenticalBits) {
  // CVODE and the explicit path are serial and clock-free: bit-identical results.
  const auto a = RunStiff(PathChoice::kAuto, ReinitPolicy::kWhenStateChanged, 5, 100);
  const auto b = RunStiff(PathChoice::kAuto, ReinitPolicy::kWhenStateChanged, 5, 100);
  ASSERT_EQ(a.t.size(), b.t.size());
  EXPECT_EQ(std::memcmp(a.t.data(), b.t.data(), a.t.size() * sizeof(double)), 0);
  EXPECT_EQ(a.steps, b.steps);
}

}  // namespace
}  // namespace forgetwin::solver
