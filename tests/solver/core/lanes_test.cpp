// The lanes of the pair loops (issue 18): widths, the fixed order of the lane sum, the padded
// pair slots, and the step's deformation gradient and forces against a plain pair-by-pair sum.
#include "solver/core/lanes.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "solver/explicit/pair_slots.hpp"
#include "solver/explicit/tlsph.hpp"

namespace forgetwin::solver {
namespace {

TEST(Lanes, WidthIsFixedPerScalarNotPerInstructionSet) {
  EXPECT_EQ(kLaneWidth<double>, 2);
  EXPECT_EQ(kLaneWidth<float>, 4);
  EXPECT_EQ(kLaneWidth<Fixed>, 1);
  EXPECT_EQ(sizeof(Lane<double>), 16u);
  EXPECT_EQ(sizeof(Lane<float>), 16u);
}

TEST(Lanes, LaneSumAddsInOnePairwiseTree) {
  // Values whose sum depends on the order: only ((l0 + l1) + (l2 + l3)) gives this result.
  const Lane<float> v{1e8f, 1.0f, -1e8f, 1.0f};
  const float tree = (1e8f + 1.0f) + (-1e8f + 1.0f);
  const float in_order = ((1e8f + 1.0f) + -1e8f) + 1.0f;
  ASSERT_NE(tree, in_order);
  EXPECT_EQ(LaneSum<float>(v), tree);
  const Lane<double> w{0.1, 0.2};
  EXPECT_EQ(LaneSum<double>(w), 0.1 + 0.2);
}

TEST(Lanes, GatherAndSelectWorkLaneByLane) {
  const float values[] = {10, 11, 12, 13, 14, 15};
  const std::int32_t index[] = {5, 0, 3, 3};
  const Lane<float> g = GatherLane<float>(index, [&](std::int32_t j) { return values[j]; });
  EXPECT_EQ(g[0], 15);
  EXPECT_EQ(g[1], 10);
  EXPECT_EQ(g[2], 13);
  EXPECT_EQ(g[3], 13);
  const Lane<float> a{-1, 2, -3, 0}, value{7, 8, 9, 10};
  const Lane<float> w = WhereLess<float>(a, ZeroLane<float>(), value);
  EXPECT_EQ(w[0], 7);
  EXPECT_EQ(w[1], 0);
  EXPECT_EQ(w[2], 9);
  EXPECT_EQ(w[3], 0);
}

TEST(PairSlots, EachParticlesPairsComeInOrderThenEmptySlotsThatAddNothing) {
  const auto model = BuildReferenceModel(MakeAxisymmetricCylinder<double>(4e-3, 4e-3, 1e-3),
                                         KernelConfig<double>{});
  const auto slots = BuildPairSlots(model);
  ASSERT_EQ(slots.begin.size(), model.size() + 1);
  for (std::size_t i = 0; i < model.size(); ++i) {
    const std::uint32_t pairs = model.pair_begin[i + 1] - model.pair_begin[i];
    const std::uint32_t count = slots.begin[i + 1] - slots.begin[i];
    EXPECT_EQ(count % 2, 0u);  // double: two lanes
    EXPECT_GE(count, pairs);
    EXPECT_LT(count, pairs + 2);
    for (std::uint32_t k = 0; k < count; ++k) {
      const std::uint32_t s = slots.begin[i] + k;
      if (k < pairs) {
        const std::uint32_t p = model.pair_begin[i] + k;
        EXPECT_EQ(slots.j[s], model.pair_j[p]);
        EXPECT_EQ(slots.g[1][s], model.pair_g[p][1]);
        EXPECT_EQ(slots.empty[s], 0.0);
        // The reverse slot holds the reverse pair: its reverse is this slot again.
        EXPECT_EQ(slots.reverse[slots.reverse[s]], s);
        EXPECT_EQ(slots.j[slots.reverse[s]], static_cast<std::int32_t>(i));
      } else {
        EXPECT_EQ(slots.j[s], static_cast<std::int32_t>(i));
        EXPECT_EQ(slots.reverse[s], s);
        EXPECT_EQ(slots.g[0][s], 0.0);
        EXPECT_EQ(slots.hourglass_weight[s], 0.0);
        EXPECT_EQ(slots.empty[s], 1.0);
      }
    }
  }
}

// The lane loops give F_i = sum_p x_ij (x) g_p (Eq. 12), x_ij = sign .* x_j + z_top offset - x_i,
// as a plain loop over the reference model's pairs does, to round-off (1e-14 of |F|), on a
// deformed billet: 3-D (no images) and axisymmetric (images across the axis).
template <int Dim>
void ExpectDeformationGradientOfPlainPairSum(const ReferenceParticles<double, Dim>& particles) {
  SolverConfig<double> config;
  if (Dim == 3) config.kernel.h_over_dx = 1.05;
  TlsphSolver<double, Dim> solver(particles, Material<double>{}, config);
  solver.SetInitialState(
      [](const Vec<double, Dim>& X) {
        Vec<double, Dim> u = 0.01 * X;
        u[0] += 0.03 * X[Dim - 1] * X[Dim - 1] / 4e-3;
        u[Dim - 1] -= 0.06 * X[Dim - 1];
        return u;
      },
      [](const Vec<double, Dim>&) { return Vec<double, Dim>::Zero(); });
  const auto& m = solver.model();
  const auto& x = solver.state().x;
  const double z_top = particles.top_plane;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    Mat<double, Dim> f = Mat<double, Dim>::Zero();
    for (std::uint32_t p = m.pair_begin[i]; p < m.pair_begin[i + 1]; ++p) {
      Vec<double, Dim> xj = x[static_cast<std::size_t>(m.pair_j[p])];
      if (m.has_images) xj = m.pair_sign[p].cwiseProduct(xj) + z_top * m.pair_offset_unit[p];
      f += (xj - x[i]) * m.pair_g[p].transpose();
    }
    const Mat<double, Dim> F = solver.state().F[i].template topLeftCorner<Dim, Dim>();
    EXPECT_LT((F - f).norm(), 1e-14 * f.norm()) << "particle " << i;
  }
}

TEST(Lanes, DeformationGradientMatchesAPlainPairSum3D) {
  ExpectDeformationGradientOfPlainPairSum<3>(MakeCylinder3D<double>(4e-3, 6e-3, 1e-3));
}

TEST(Lanes, DeformationGradientMatchesAPlainPairSumWithImages) {
  const auto particles = MakeAxisymmetricCylinder<double>(4e-3, 6e-3, 1e-3);
  ExpectDeformationGradientOfPlainPairSum<2>(particles);
}

}  // namespace
}  // namespace forgetwin::solver
