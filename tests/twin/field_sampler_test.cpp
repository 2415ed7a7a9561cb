// twin/field_sampler: the r-z grid of lcmt_twin_field shows the billet's outline (finite values
// inside, NaN outside) and the particles' values; sampling allocates nothing.
#include "twin/field_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/heap_guard.hpp"
#include "tests/twin/twin_test_support.hpp"
#include "twin/twin_core.hpp"

namespace forgetwin::twin {
namespace {

// The twin's double model, as TwinCore builds it by default.
std::unique_ptr<TwinModel> DoubleModel(const solver::PressConfig<double>& press) {
  return MakeTwinModel(press, solver::ScalarType::kDouble);
}

// At rest the billet fills r <= R0, 0 <= z <= H0: with the default grid (r to 2 R0) the points
// with r <= R0 (within 1e-9 m) are finite, at the billet's temperature, with no plastic strain;
// the others are NaN.
TEST(FieldSampler, ReferenceBilletFillsItsCylinderAndNothingElse) {
  const auto& press = test::TestCase().press;
  const auto model = DoubleModel(press);
  FieldSampler sampler(FieldConfig{}, *model);
  auto field = std::make_unique<lcmt_twin_field>();
  sampler.Sample(*model, *field);
  ASSERT_EQ(field->nr, 32);
  ASSERT_EQ(field->nz, 64);
  EXPECT_DOUBLE_EQ(field->dr_m, 2 * press.billet.radius / 31);
  EXPECT_DOUBLE_EQ(field->dz_m, press.billet.height / 63);
  int inside = 0;
  for (int i = 0; i < field->nr; ++i) {
    for (int j = 0; j < field->nz; ++j) {
      const double r = i * field->dr_m;
      const bool in = r <= press.billet.radius + 1e-9;
      EXPECT_EQ(std::isfinite(field->temperature_K[i][j]), in) << i << "," << j;
      if (!in) continue;
      ++inside;
      EXPECT_FLOAT_EQ(field->temperature_K[i][j], static_cast<float>(press.initial_temperature));
      EXPECT_EQ(field->plastic_strain[i][j], 0.0f);
    }
  }
  EXPECT_EQ(inside, 16 * 64);  // r = 0 .. R0 in 16 of the 32 columns (R0 = 15.5 dr)
}

// Compressed to half height (the 673 K test's end), no grid point above the top die (z above
// H0 / 2 + one grid spacing) is inside the billet, and the bulged billet reaches beyond R0.
TEST(FieldSampler, CompressedBilletShowsItsNewOutline) {
  const auto& press = test::TestCase().press;
  const auto model = DoubleModel(press);
  const double H0 = press.billet.height;
  const double speed = press.max_ram_speed;
  for (int k = 1; k <= 50; ++k)
    model->AdvanceTo(0.1 * k * (0.5 * H0 / speed) / 5.0, 0.01 * k * H0);
  FieldSampler sampler(FieldConfig{}, *model);
  auto field = std::make_unique<lcmt_twin_field>();
  sampler.Sample(*model, *field);
  bool above = false, beyond = false;
  for (int i = 0; i < field->nr; ++i) {
    for (int j = 0; j < field->nz; ++j) {
      if (!std::isfinite(field->plastic_strain[i][j])) continue;
      above = above || j * field->dz_m > 0.5 * H0 + field->dz_m;
      beyond = beyond || i * field->dr_m > press.billet.radius * 1.05;
    }
  }
  EXPECT_FALSE(above);
  EXPECT_TRUE(beyond);
}

// Rows of every field message of a replayed stroke that lie inside the billet (z below its top
// face by at least half a grid spacing; the top face is at H0 minus the deepest stroke so far,
// also once the die has let go in the retraction): the points with a value form one run from the
// axis outwards, with no NaN on the axis and no hole. `rows`: the number of rows checked.
void ExpectRowsFilledFromTheAxis(TwinCore& core, const std::vector<lcmt_press_measurement>& log,
                                 int& rows) {
  rows = 0;
  const double H0 = core.model().config().billet.height;
  double deepest = 0.0;  // m
  for (const lcmt_press_measurement& m : log) {
    core.Process(m);
    deepest = std::max(deepest, core.model().Outputs().stroke);
    if (!core.field_ready()) continue;
    const lcmt_twin_field& f = core.field();
    const double top = H0 - deepest;
    for (int j = 0; j < f.nz && j * f.dz_m < top - 0.5 * f.dz_m; ++j, ++rows) {
      int filled = 0;
      while (filled < f.nr && std::isfinite(f.plastic_strain[filled][j]))
        ++filled;
      ASSERT_GT(filled, 0) << "no value on the axis at z = " << j * f.dz_m << " m, t = " << f.utime
                           << " us";
      for (int i = filled; i < f.nr; ++i) {
        ASSERT_FALSE(std::isfinite(f.plastic_strain[i][j]))
            << "hole at r = " << (filled)*f.dr_m << " m, z = " << j * f.dz_m
            << " m, t = " << f.utime << " us";
      }
      ASSERT_TRUE(std::isfinite(f.temperature_K[0][j]));
    }
  }
}

// The 673 K log replayed through the twin (4 across, explicit): in every field message the points
// inside the billet all hold values, the axis included (before, the cell test's slack was below
// the model's departure from exact kinematics at r = 0 and most axis points were NaN).
TEST(FieldSampler, EveryPointInsideTheBilletHoldsAValueThroughoutAStroke) {
  TwinCore core(test::TestCase().press);
  int rows = 0;
  ExpectRowsFilledFromTheAxis(core, test::ReadLog(test::kNominalLog), rows);
  EXPECT_GT(rows, 61 * 30);
}

// The same on the implicit model with heat (the twin's case of the README, at 6 across to stay
// quick).
TEST(FieldSampler, EveryPointInsideTheBilletHoldsAValueOnTheImplicitModel) {
  sim::Case c =
      sim::ReadCase(test::kSourceDir / "cases/axial-673K-2.54mm_s-tabulated-implicit.toml");
  c.press.billet.particles_across_radius = 6;
  TwinCore core(c.press);
  int rows = 0;
  ExpectRowsFilledFromTheAxis(core, test::ReadLog(test::kNominalLog), rows);
  EXPECT_GT(rows, 61 * 30);
}

TEST(FieldSampler, SamplingAllocatesNothing) {
  const auto model = DoubleModel(test::TestCase().press);
  FieldSampler sampler(FieldConfig{}, *model);
  auto field = std::make_unique<lcmt_twin_field>();
  EXPECT_NO_HEAP_ALLOCATION(sampler.Sample(*model, *field));
}

TEST(FieldSampler, GridLargerThanTheMessageIsRejected) {
  const auto model = DoubleModel(test::TestCase().press);
  FieldConfig c;
  c.nz = 65;
  EXPECT_THROW(FieldSampler(c, *model), std::invalid_argument);
}

}  // namespace
}  // namespace forgetwin::twin
