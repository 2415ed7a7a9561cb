// Reference model: neighbour pairs and corrected kernel gradients (seed Eqs. 12-13).
#include "solver/core/reference_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forgetwin::solver {
namespace {

template <int Dim>
Mat<double, Dim> AffineMap() {
  Mat<double, Dim> a;
  if constexpr (Dim == 3) {
    a << 1.10, 0.20, -0.05, 0.03, 0.95, 0.12, -0.07, 0.04, 1.30;
  } else {
    a << 1.10, 0.20, -0.07, 0.95;
  }
  return a;
}

// F_i = sum_p x_ij (x) g_p for the positions x = A X + c.
template <int Dim>
Mat<double, Dim> DeformationAt(const ReferenceModel<double, Dim>& m, std::size_t i,
                               const Mat<double, Dim>& a) {
  Mat<double, Dim> f = Mat<double, Dim>::Zero();
  for (auto p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p)
    f += (a * m.pair_dX[p]) * m.pair_g[p].transpose();
  return f;
}

TEST(ReferenceModel, PatchTestGivesExactAffineGradientEverywhere3D) {
  const auto particles = MakeBox<double, 3>(Geometry::kThreeD, Vec<double, 3>::Zero(),
                                            Vec<double, 3>(6e-3, 4e-3, 5e-3), 1e-3);
  const auto m =
      BuildReferenceModel(particles, KernelConfig<double>{KernelType::kWendlandC2, 1.05});
  const auto a = AffineMap<3>();
  for (std::size_t i = 0; i < m.size(); ++i) {
    // Corner, edge, face and interior particles alike: 1e-12 in double.
    ASSERT_LT((DeformationAt(m, i, a) - a).cwiseAbs().maxCoeff(), 1e-12) << "particle " << i;
  }
}

// The hexagonal-prism lattice of the seed's lateral test: 21 layers of 253, the cylinder's
// volume, and the patch test still exact on this anisotropic arrangement.
TEST(ReferenceModel, HexagonalCylinderHasTheSeedsParticleCountAndPassesThePatchTest) {
  const auto particles = MakeHexagonalCylinder3D<double>(12.7e-3, 25.4e-3, 1.49e-3, 21);
  EXPECT_EQ(particles.size(), 5313u);
  double volume = 0;
  for (double v : particles.volume)
    volume += v;
  EXPECT_NEAR(volume / (M_PI * 12.7e-3 * 12.7e-3 * 25.4e-3), 1.0, 1e-12);
  const auto m =
      BuildReferenceModel(particles, KernelConfig<double>{KernelType::kWendlandC2, 1.05});
  const auto a = AffineMap<3>();
  for (std::size_t i = 0; i < m.size(); ++i) {
    ASSERT_LT((DeformationAt(m, i, a) - a).cwiseAbs().maxCoeff(), 1e-11) << "particle " << i;
  }
}

TEST(ReferenceModel, PatchTestGivesExactAffineGradientEverywhere2DCubicSpline) {
  const auto particles = MakeBox<double, 2>(Geometry::kPlaneStrain, Vec<double, 2>::Zero(),
                                            Vec<double, 2>(7e-3, 4e-3), 1e-3);
  const auto m =
      BuildReferenceModel(particles, KernelConfig<double>{KernelType::kCubicBSpline, 1.3});
  const auto a = AffineMap<2>();
  for (std::size_t i = 0; i < m.size(); ++i) {
    ASSERT_LT((DeformationAt(m, i, a) - a).cwiseAbs().maxCoeff(), 1e-12) << "particle " << i;
  }
}

TEST(ReferenceModel, NeighbourListsAreSymmetricWithReversePairGradients) {
  const auto particles = MakeCylinder3D<double>(4e-3, 3e-3, 1e-3, /*quarter=*/true);
  const auto m = BuildReferenceModel(particles, KernelConfig<double>{});
  for (std::size_t i = 0; i < m.size(); ++i) {
    for (auto p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      const auto j = static_cast<std::size_t>(m.pair_j[p]);
      bool found = false;
      for (auto q = m.pair_begin[j]; q < m.pair_begin[j + 1]; ++q) {
        if (m.pair_j[q] == static_cast<int>(i) && m.pair_sign[q] == m.pair_sign[p]) {
          found = true;
          EXPECT_EQ(m.pair_g_rev[p], m.pair_g[q]);
          EXPECT_EQ(m.pair_dX[q], -(m.pair_sign[p].cwiseProduct(m.pair_dX[p])));
        }
      }
      EXPECT_TRUE(found) << "pair " << i << "-" << j << " has no reverse";
    }
  }
}

TEST(ReferenceModel, InteriorNeighbourCountsMatchTheLattice) {
  // Support 2h: 3-D, h = 1.05 dx -> the 26 cells around plus the 6 at distance 2 dx = 32.
  // 2-D, h = 1.2 dx -> radius 2.4 dx: 8 + 4 + 8 = 20.
  const auto box3 = MakeBox<double, 3>(Geometry::kThreeD, Vec<double, 3>::Zero(),
                                       Vec<double, 3>::Constant(9e-3), 1e-3);
  const auto m3 = BuildReferenceModel(box3, KernelConfig<double>{KernelType::kWendlandC2, 1.05});
  const std::size_t centre3 = 4 + 9 * (4 + 9 * 4);
  EXPECT_EQ(m3.pair_begin[centre3 + 1] - m3.pair_begin[centre3], 32u);
  const auto box2 = MakeBox<double, 2>(Geometry::kPlaneStrain, Vec<double, 2>::Zero(),
                                       Vec<double, 2>::Constant(9e-3), 1e-3);
  const auto m2 = BuildReferenceModel(box2, KernelConfig<double>{KernelType::kWendlandC2, 1.2});
  const std::size_t centre2 = 4 + 9 * 4;
  EXPECT_EQ(m2.pair_begin[centre2 + 1] - m2.pair_begin[centre2], 20u);
}

TEST(ReferenceModel, AxisMirrorGivesExactGradientOfAxisymmetricLinearField) {
  // u_r = a r, u_z = b z + c is consistent with the axis mirror; its in-plane gradient is exact
  // next to the axis too (1e-12).
  const auto particles = MakeAxisymmetricCylinder<double>(5e-3, 6e-3, 1e-3);
  const auto m = BuildReferenceModel(particles, KernelConfig<double>{});
  Mat<double, 2> a;
  a << 1.02, 0.0, 0.0, 0.97;
  for (std::size_t i = 0; i < m.size(); ++i) {
    ASSERT_LT((DeformationAt(m, i, a) - a).cwiseAbs().maxCoeff(), 1e-12) << "particle " << i;
  }
}

TEST(ReferenceModel, RejectsABadSmoothingLength) {
  const auto particles = MakeBox<double, 2>(Geometry::kPlaneStrain, Vec<double, 2>::Zero(),
                                            Vec<double, 2>(4e-3, 4e-3), 1e-3);
  try {
    BuildReferenceModel(particles, KernelConfig<double>{KernelType::kWendlandC2, 0.3});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("h_over_dx = 0.3"), std::string::npos) << e.what();
  }
}

TEST(Kernel, WendlandAndSplineIntegrateToOneIn2DAnd3D) {
  // Midpoint quadrature on a fine lattice: 1e-4.
  for (auto type : {KernelType::kWendlandC2, KernelType::kCubicBSpline}) {
    const double h = 1.0, d = 0.02;
    double sum2 = 0, sum3 = 0;
    for (double x = -2 + d / 2; x < 2; x += d)
      for (double y = -2 + d / 2; y < 2; y += d) {
        sum2 += KernelW<double, 2>(type, std::hypot(x, y), h) * d * d;
        for (double z = -2 + d / 2; z < 2; z += d)
          sum3 += KernelW<double, 3>(type, std::sqrt(x * x + y * y + z * z), h) * d * d * d;
      }
    EXPECT_NEAR(sum2, 1.0, 1e-4);
    EXPECT_NEAR(sum3, 1.0, 1e-4);
  }
}

TEST(Kernel, DerivativeMatchesCentralDifference) {
  for (auto type : {KernelType::kWendlandC2, KernelType::kCubicBSpline}) {
    for (double r : {0.3, 0.9, 1.1, 1.7}) {
      const double e = 1e-6;
      const double fd =
          (KernelW<double, 3>(type, r + e, 1.0) - KernelW<double, 3>(type, r - e, 1.0)) / (2 * e);
      EXPECT_NEAR((KernelDwDr<double, 3>(type, r, 1.0)), fd, 1e-7);
    }
  }
}

}  // namespace
}  // namespace forgetwin::solver
