// The explicit press model on the fixed-point scalar (issue 13): the seed's Table 1 load against
// the double model at 10, 30 and 50 % reduction, the die-load balance, zero allocation,
// identical bytes, and what the fixed-point model refuses at set-up.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "solver/press/press_model.hpp"
#include "solver/scalar/model_units.hpp"
#include "tests/support/heap_guard.hpp"

namespace forgetwin::solver {
namespace {

namespace u = model_units;

constexpr double kRamSpeed = 2.54e-3, kHeight = 25.4e-3;  // m/s, m

// The seed's axial test of press_model_test.cpp: Table 1 Johnson-Cook at 400 C, isothermal.
PressConfig<double> SeedAxialTest(int particles_across_radius) {
  PressConfig<double> c;
  c.billet.particles_across_radius = particles_across_radius;
  c.material.flow_law = SeedTable1JohnsonCook<double>();
  c.initial_temperature = 673.15;
  return c;
}

// Advances a fixed-point model to press time t [s] and stroke [m], given in SI.
StepReport AdvanceSi(PressModel<Fixed, 2>& press, double t, double stroke) {
  return press.AdvanceTo(Fixed(t * u::UnitsOf<Fixed>::kTime),
                         Fixed(stroke * u::UnitsOf<Fixed>::kLength));
}

TEST(PressModelFixed, TableOneLoadWithinHalfAPercentOfDoubleAt10And30And50Percent) {
  const auto config = SeedAxialTest(4);
  PressModel<double, 2> reference(config);
  PressModel<Fixed, 2> fixed(u::ToModelUnits<Fixed>(config));
  for (double reduction : {0.1, 0.3, 0.5}) {
    const double t = reduction * kHeight / kRamSpeed, stroke = reduction * kHeight;
    ASSERT_EQ(reference.AdvanceTo(t, stroke).status, StepStatus::kOk);
    const StepReport r = AdvanceSi(fixed, t, stroke);
    ASSERT_EQ(r.status, StepStatus::kOk)
        << ToString(r.status) << " " << (r.quantity ? r.quantity : "");
    const double load_fixed = u::ToSiUnits(fixed.Outputs()).load_top;
    const double load_double = reference.Outputs().load_top;
    std::printf("Table 1 at %.0f %%: fixed %.4f kN, double %.4f kN (%+.4f %%)\n", 100 * reduction,
                load_fixed / 1e3, load_double / 1e3, 100 * (load_fixed / load_double - 1));
    EXPECT_NEAR(load_fixed / load_double, 1.0, 5e-3) << reduction;
  }
}

TEST(PressModelFixed, OutputsComeBackInSiAndTheDiesBalance) {
  PressModel<Fixed, 2> press(u::ToModelUnits<Fixed>(SeedAxialTest(4)));
  ASSERT_EQ(AdvanceSi(press, 0.3 * kHeight / kRamSpeed, 0.3 * kHeight).status, StepStatus::kOk);
  const auto out = u::ToSiUnits(press.Outputs());
  EXPECT_NEAR(out.time, 0.3 * kHeight / kRamSpeed, 1e-9);
  EXPECT_NEAR(out.stroke, 0.3 * kHeight, 1e-12);
  EXPECT_NEAR(out.load_bottom / out.load_top, 1.0, 1e-2);
  EXPECT_LT(out.kinetic_energy, 1e-2 * out.internal_energy);
  EXPECT_NEAR(out.true_strain, std::log(1 / 0.7), 1e-8);
  EXPECT_NEAR(out.mean_temperature, 673.15, 1e-6);
}

std::vector<unsigned char> Bytes(const PressOutputs<Fixed>& o) {
  std::vector<unsigned char> b(sizeof(o));
  std::memcpy(b.data(), &o, sizeof(o));
  return b;
}

TEST(PressModelFixed, TwoStrokesGiveIdenticalBytesAndTheSecondAllocatesNothing) {
  PressModel<Fixed, 2> press(u::ToModelUnits<Fixed>(SeedAxialTest(4)));
  AdvanceSi(press, 1.0, kRamSpeed * 1.0);
  const auto first = Bytes(press.Outputs());
  {
    test::HeapGuard guard;
    press.Reset(Fixed(673.15));
    AdvanceSi(press, 1.0, kRamSpeed * 1.0);
  }
  EXPECT_EQ(Bytes(press.Outputs()), first);
}

TEST(PressModelFixed, RejectsWhatTheFixedPointModelDoesNotRunNamingTheKey) {
  auto expect_rejected = [](PressConfig<double> c, const std::string& key) {
    try {
      (void)u::ToModelUnits<Fixed>(c);
      FAIL() << "expected std::invalid_argument for " << key;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  auto heat = SeedAxialTest(4);
  heat.thermal.enabled = true;
  expect_rejected(heat, "[thermal]");
  auto implicit = SeedAxialTest(4);
  implicit.integration = Integration::kImplicitQuasiStatic;
  expect_rejected(implicit, "implicit-quasi-static");
  auto big = SeedAxialTest(4);
  big.billet.radius = 3e6;  // m
  expect_rejected(big, "billet.radius_mm");
}

}  // namespace
}  // namespace forgetwin::solver
