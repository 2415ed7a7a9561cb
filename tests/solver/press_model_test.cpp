// The press model (solver/press_model.hpp): quasi-static balance of the die loads, reset to the
// next billet, zero allocation, and set-up errors.
#include "solver/press_model.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "tests/support/heap_guard.hpp"

namespace forgetwin::solver {
namespace {

PressConfig<double> PerfectlyPlasticBillet(int particles_across_radius) {
  PressConfig<double> c;
  c.billet.particles_across_radius = particles_across_radius;
  JohnsonCookParams<double> jc;  // elastic-perfectly-plastic: sigma_y = A
  jc.A = 50e6, jc.B = 0, jc.C = 0, jc.n = 1, jc.m = 1;
  jc.reference_temperature = 1000, jc.melt_temperature = 2000;
  c.material.flow_law = jc;
  c.wave_speed_over_ram_speed = 1000;
  return c;
}

constexpr double kRamSpeed = 2.54e-3, kHeight = 25.4e-3;

TEST(PressModel, TopAndBottomDieLoadsAgreeInTheQuasiStaticState) {
  // At 30 % reduction, the two dies carry the same load within 1 %, and the kinetic energy is
  // below 1 % of the internal energy.
  PressModel<double, 2> press(PerfectlyPlasticBillet(6));
  ASSERT_EQ(press.AdvanceTo(0.3 * kHeight / kRamSpeed, 0.3 * kHeight).status, StepStatus::kOk);
  const auto out = press.Outputs();
  EXPECT_NEAR(out.load_bottom / out.load_top, 1.0, 1e-2);
  EXPECT_LT(out.kinetic_energy, 1e-2 * out.internal_energy);
  EXPECT_NEAR(out.true_strain, std::log(1 / 0.7), 1e-12);
}

std::vector<unsigned char> OutputBytes(const PressOutputs<double>& o) {
  std::vector<unsigned char> b(sizeof(o));
  std::memcpy(b.data(), &o, sizeof(o));
  return b;
}

TEST(PressModel, ResetStartsTheNextBilletFromTheReferenceStateWithoutAllocating) {
  // Two strokes in a row give the same bytes as the first stroke alone; the second stroke,
  // reset included, makes no heap allocation.
  PressModel<double, 2> press(PerfectlyPlasticBillet(4));
  press.AdvanceTo(1.0, kRamSpeed * 1.0);
  const auto first = OutputBytes(press.Outputs());
  {
    test::HeapGuard guard;
    press.Reset(673.15);
    press.AdvanceTo(1.0, kRamSpeed * 1.0);
  }
  EXPECT_EQ(OutputBytes(press.Outputs()), first);
}

TEST(PressModel, RejectsAnOutOfRangeFrictionCoefficientNamingIt) {
  auto config = PerfectlyPlasticBillet(4);
  config.dies.friction_coefficient = -0.1;
  try {
    PressModel<double, 2> press(config);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("friction_coefficient = -0.1"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace forgetwin::solver
