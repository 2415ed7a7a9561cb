// Nearest-neighbour metrics of numerical fracture and clustering
// (solver/core/neighbour_metrics.hpp).
#include "solver/core/neighbour_metrics.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "tests/support/heap_guard.hpp"

namespace forgetwin::solver {
namespace {

constexpr double kDx = 1e-3;

ReferenceParticles<double, 2> Plate() {  // 20 x 10 particles
  return MakeBox<double, 2>(Geometry::kPlaneStrain, Vec<double, 2>::Zero(),
                            Vec<double, 2>(20 * kDx, 10 * kDx), kDx);
}

template <typename Map>
std::vector<Vec<double, 2>> Mapped(const ReferenceParticles<double, 2>& p, Map&& map) {
  std::vector<Vec<double, 2>> x;
  for (const auto& X : p.position)
    x.push_back(map(X));
  return x;
}

TEST(NeighbourMetrics, RigidMotionKeepsEveryNeighbourAtItsDistance) {
  const auto p = Plate();
  const double support = 2.4 * kDx;
  const auto nb = FindInitialNeighbours<double, 2>(p.position, support);
  Eigen::Rotation2D<double> rot(0.7);
  const auto x = Mapped(p, [&](const Vec<double, 2>& X) -> Vec<double, 2> {
    return rot.toRotationMatrix() * X + Vec<double, 2>(0.3, -0.1);
  });
  const auto m = MeasureNeighbourhood<double, 2>(p.position, x, nb, support);
  EXPECT_NEAR(m.max_nearest_ratio, 1.0, 1e-12);
  EXPECT_NEAR(m.min_nearest_ratio, 1.0, 1e-12);
  EXPECT_NEAR(m.max_bond_stretch, 1.0, 1e-12);
  EXPECT_EQ(m.particles_lost_half, 0);
  EXPECT_EQ(m.lost_pairs, 0);
}

TEST(NeighbourMetrics, SmoothStretchShowsInTheBondsButLosesNoParticle) {
  // x stretched by 1.3: the bonds along x stretch by 1.3, the nearest neighbour of every particle
  // is still the one along y (ratio 1), some far pairs leave the support, no particle loses half.
  const auto p = Plate();
  const double support = 2.4 * kDx;
  const auto nb = FindInitialNeighbours<double, 2>(p.position, support);
  const auto x = Mapped(p, [](const Vec<double, 2>& X) -> Vec<double, 2> {
    return {1.3 * X[0], X[1]};
  });
  const auto m = MeasureNeighbourhood<double, 2>(p.position, x, nb, support);
  EXPECT_NEAR(m.max_nearest_ratio, 1.0, 1e-12);
  EXPECT_NEAR(m.max_bond_stretch, 1.3, 1e-12);
  EXPECT_GT(m.lost_pairs, 0);
  EXPECT_EQ(m.particles_lost_half, 0);
}

TEST(NeighbourMetrics, ACrackShowsInTheBondStretchAndATornParticleInAllThree) {
  const auto p = Plate();
  const double support = 2.4 * kDx;
  const auto nb = FindInitialNeighbours<double, 2>(p.position, support);
  // A straight crack opened by 5 dx across x = 10 dx: the face particles keep their neighbours
  // on their own side (nearest ratio 1, fewer than half lost); the bonds across it read 6.
  const auto cracked = Mapped(p, [](const Vec<double, 2>& X) -> Vec<double, 2> {
    return {X[0] > 10 * kDx ? X[0] + 5 * kDx : X[0], X[1]};
  });
  const auto c = MeasureNeighbourhood<double, 2>(p.position, cracked, nb, support);
  EXPECT_NEAR(c.max_nearest_ratio, 1.0, 1e-12);
  EXPECT_NEAR(c.max_bond_stretch, 6.0, 1e-12);
  EXPECT_EQ(c.particles_lost_half, 0);
  // One particle torn 10 dx away across the plate's top face: its nearest initial neighbour is
  // now 8 dx away (ratio 8), and it lost all its neighbours (they each lost one).
  auto torn = p.position;
  torn[105] += Vec<double, 2>(0, 10 * kDx);
  const auto t = MeasureNeighbourhood<double, 2>(p.position, torn, nb, support);
  EXPECT_NEAR(t.max_nearest_ratio, 8.0, 1e-9);
  EXPECT_EQ(t.worst_particle, 105);
  EXPECT_EQ(t.particles_lost_half, 1);
}

TEST(NeighbourMetrics, TotalLagrangianReferencePairsWithoutImagesAreTheInitialNeighbours) {
  // The reference model of a quarter cylinder has mirror-image pairs; without them its lists
  // are those of a plain search at the support radius 2h.
  const auto p = MakeCylinder3D<double>(4e-3, 3e-3, 1e-3, true);
  KernelConfig<double> kernel;
  kernel.h_over_dx = 1.05;
  const auto model = BuildReferenceModel(p, kernel);
  ASSERT_TRUE(model.has_images);
  const auto from_model = InitialNeighboursOf(model);
  const auto searched = FindInitialNeighbours<double, 3>(p.position, 2 * model.smoothing_length);
  EXPECT_EQ(from_model.begin, searched.begin);
  EXPECT_EQ(from_model.j, searched.j);
  EXPECT_LT(from_model.j.size(), model.pair_count());
}

TEST(NeighbourMetrics, MeasuringAllocatesNothing) {
  const auto p = Plate();
  const auto nb = FindInitialNeighbours<double, 2>(p.position, 2.4 * kDx);
  const auto x = p.position;
  EXPECT_NO_HEAP_ALLOCATION(MeasureNeighbourhood<double, 2>(p.position, x, nb, 2.4 * kDx));
}

}  // namespace
}  // namespace forgetwin::solver
