// The press model (solver/press/press_model.hpp): quasi-static balance of the die loads, reset to
// the next billet, zero allocation, and set-up errors.
#include "solver/press/press_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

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

TEST(PressModel, RejectsHeatOnTheHexagonalLattice) {
  auto config = PerfectlyPlasticBillet(4);
  config.billet.model = BilletModel::kFull3D;
  config.billet.hexagonal_spacing = 3.0e-3, config.billet.layers = 8;
  config.thermal.enabled = true;
  try {
    PressModel<double, 3> press(config);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("needs the cubic lattice"), std::string::npos) << e.what();
  }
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

// Frictionless homogeneous upsetting of an elastic-perfectly-plastic cylinder (sigma_y = 50 MPa)
// between symmetry-plane dies: the load is sigma_y A0 H0 / H. Returns the relative load errors
// at 10, 30 and 50 % height reduction.
template <int Dim>
std::vector<double> UpsettingLoadErrors(PressConfig<double> config) {
  PressModel<double, Dim> press(config);
  const double A0 = M_PI * config.billet.radius * config.billet.radius;
  std::vector<double> errors;
  for (double reduction : {0.1, 0.3, 0.5}) {
    EXPECT_EQ(press.AdvanceTo(reduction * kHeight / kRamSpeed, reduction * kHeight).status,
              StepStatus::kOk);
    const double expected = 50e6 * A0 / (1 - reduction);
    errors.push_back(press.Outputs().load_top / expected - 1);
  }
  return errors;
}

TEST(PressModel, FrictionlessUpsettingLoadWithinOnePercentAxisymmetric) {
  for (double e : UpsettingLoadErrors<2>(PerfectlyPlasticBillet(8)))
    EXPECT_LT(std::abs(e), 1e-2);
}

TEST(PressModel, FrictionlessUpsettingLoadWithinOnePercentQuarter3D) {
  auto config = PerfectlyPlasticBillet(4);
  config.billet.model = BilletModel::kQuarter3D;
  config.solver.kernel.h_over_dx = 1.05;
  for (double e : UpsettingLoadErrors<3>(config))
    EXPECT_LT(std::abs(e), 1e-2);
}

TEST(PressModelLong, FrictionlessUpsettingLoadWithinOnePercentFull3D) {
  auto config = PerfectlyPlasticBillet(5);
  config.billet.model = BilletModel::kFull3D;
  config.solver.kernel.h_over_dx = 1.05;
  for (double e : UpsettingLoadErrors<3>(config))
    EXPECT_LT(std::abs(e), 1e-2);
}

// The seed's Table 1 Johnson-Cook at 400 C, isothermal, with the test's rising strain rate v/H:
// the load against the uniform-deformation load sigma(ln(H0/H), v/H, T) A0 H0/H, within 2 %.
PressConfig<double> SeedAxialTest(int particles_across_radius) {
  PressConfig<double> c;
  c.billet.particles_across_radius = particles_across_radius;
  c.material.flow_law = SeedTable1JohnsonCook<double>();
  c.initial_temperature = 673.15;
  return c;
}

TEST(PressModel, TableOneJohnsonCookFollowsTheUniformDeformationLoad) {
  PressModel<double, 2> press(SeedAxialTest(8));
  const double A0 = M_PI * 12.7e-3 * 12.7e-3;
  const auto law = SeedTable1JohnsonCook<double>();
  for (double reduction : {0.1, 0.3, 0.5}) {
    press.AdvanceTo(reduction * kHeight / kRamSpeed, reduction * kHeight);
    const double H = kHeight * (1 - reduction);
    const double expected =
        FlowStress(law, std::log(kHeight / H), kRamSpeed / H, 673.15) * A0 * kHeight / H;
    std::printf("Table 1 at %.0f %% reduction: load %.3f kN, uniform deformation %.3f kN\n",
                100 * reduction, press.Outputs().load_top / 1e3, expected / 1e3);
    EXPECT_NEAR(press.Outputs().load_top / expected, 1.0, 2e-2) << reduction;
  }
}

TEST(PressModel, MassScalingChangesTheLoadByLessThanOnePercentAgainstTenTimesLess) {
  // Default scaling (wave speed 1000 x ram speed) against ten times less mass scaling (wave
  // speed sqrt(10) x higher): load at 50 % within 1 %.
  auto load_at_half = [](double ratio) {
    auto config = SeedAxialTest(6);
    config.wave_speed_over_ram_speed = ratio;
    PressModel<double, 2> press(config);
    press.AdvanceTo(0.5 * kHeight / kRamSpeed, 0.5 * kHeight);
    return press.Outputs().load_top;
  };
  const double chosen = PressConfig<double>{}.wave_speed_over_ram_speed;
  const double scaled = load_at_half(chosen), less = load_at_half(chosen * std::sqrt(10.0));
  std::printf("load at 50 %%: %.4f kN (chosen scaling), %.4f kN (ten times less)\n", scaled / 1e3,
              less / 1e3);
  EXPECT_NEAR(scaled / less, 1.0, 1e-2);
}

TEST(PressModel, AxisymmetricAndQuarter3DAgreeWithinTwoPercentAtHalfHeight) {
  PressModel<double, 2> axi(SeedAxialTest(5));
  axi.AdvanceTo(0.5 * kHeight / kRamSpeed, 0.5 * kHeight);
  auto config = SeedAxialTest(5);
  config.billet.model = BilletModel::kQuarter3D;
  config.solver.kernel.h_over_dx = 1.05;
  PressModel<double, 3> quarter(config);
  quarter.AdvanceTo(0.5 * kHeight / kRamSpeed, 0.5 * kHeight);
  EXPECT_NEAR(quarter.Outputs().load_top / axi.Outputs().load_top, 1.0, 2e-2);
}

TEST(PressModelLong, AxisymmetricAndFull3DAgreeWithinTwoPercentAtHalfHeight) {
  PressModel<double, 2> axi(SeedAxialTest(5));
  axi.AdvanceTo(0.5 * kHeight / kRamSpeed, 0.5 * kHeight);
  auto config = SeedAxialTest(5);
  config.billet.model = BilletModel::kFull3D;
  config.solver.kernel.h_over_dx = 1.05;
  PressModel<double, 3> full(config);
  full.AdvanceTo(0.5 * kHeight / kRamSpeed, 0.5 * kHeight);
  std::printf("load at 50 %%: axisymmetric %.4f kN, full 3-D %.4f kN\n",
              axi.Outputs().load_top / 1e3, full.Outputs().load_top / 1e3);
  EXPECT_NEAR(full.Outputs().load_top / axi.Outputs().load_top, 1.0, 2e-2);
}

TEST(PressModelLong, LoadConvergesWithResolutionAxisymmetric) {
  // 4, 6, 8 and 12 particles across the radius: the load at 50 % converges; the coarsest within
  // 2 % of the finest is the twin's default resolution.
  std::vector<double> loads;
  for (int n : {4, 6, 8, 12}) {
    PressModel<double, 2> press(SeedAxialTest(n));
    press.AdvanceTo(0.5 * kHeight / kRamSpeed, 0.5 * kHeight);
    loads.push_back(press.Outputs().load_top);
    std::printf("n = %2d: load at 50 %% %.4f kN\n", n, loads.back() / 1e3);
  }
  EXPECT_LT(std::abs(loads[2] - loads[3]), std::abs(loads[0] - loads[3]) + 1e-9);
  EXPECT_NEAR(loads[2] / loads[3], 1.0, 2e-2);  // the default, 8 across, within 2 % of 12
}

// Friction mu = 0.1 against Siebel's F = sigma_y A (1 + mu D / (3 H)) at 50 % height reduction,
// within 5 %, and the barrel it makes: the free surface at mid-height stands out beyond the
// radius in contact with the die. Hourglass coefficient 0.02: the hourglass stiffness is elastic
// (alpha E) and in plastic flow resists the genuine non-affine flow that friction makes near the
// dies; at the default 0.1 the load is 5.1 % above Siebel at 8 across (3.7 % at 0.02), while the
// frictionless load is the same at both to 0.01 %. Figures at 10/30/50 %: see the closing note.
template <int Dim>
void ExpectSiebelLoadAndBarrel(PressConfig<double> config) {
  config.dies.friction_coefficient = 0.1;
  config.solver.hourglass_coefficient = 0.02;
  PressModel<double, Dim> press(config);
  ASSERT_EQ(press.AdvanceTo(0.5 * kHeight / kRamSpeed, 0.5 * kHeight).status, StepStatus::kOk);
  const double R0 = config.billet.radius, H = 0.5 * kHeight;
  const double D = 2 * R0 * std::sqrt(kHeight / H);  // diameter of the uniform cylinder
  const double siebel = 50e6 * M_PI * D * D / 4 * (1 + 0.1 * D / (3 * H));
  const auto out = press.Outputs();
  std::printf("mu 0.1 at 50 %%: load %.3f kN, Siebel %.3f kN (%+.2f %%)\n", out.load_top / 1e3,
              siebel / 1e3, 100 * (out.load_top / siebel - 1));
  EXPECT_NEAR(out.load_top / siebel, 1.0, 5e-2);
  double mid_radius = 0;  // the bulge: the largest radius in the middle layers
  const auto& x = press.solver().state().x;
  for (const auto& xi : x) {
    Eigen::Matrix<double, Dim, 1> radial = xi;
    radial[Dim - 1] = 0;
    if (std::abs(xi[Dim - 1] - H / 2) < press.particles().spacing) {
      mid_radius = std::max(mid_radius, radial.norm());
    }
  }
  EXPECT_GT(mid_radius, 1.05 * out.contact_radius) << "no barrel: mid-height radius " << mid_radius
                                                   << " m, contact radius " << out.contact_radius;
}

TEST(PressModel, FrictionFollowsSiebelAndBarrelsAxisymmetric) {
  ExpectSiebelLoadAndBarrel<2>(PerfectlyPlasticBillet(8));
}

TEST(PressModel, FrictionFollowsSiebelAndBarrelsQuarter3D) {
  auto config = PerfectlyPlasticBillet(4);
  config.billet.model = BilletModel::kQuarter3D;
  config.solver.kernel.h_over_dx = 1.05;
  ExpectSiebelLoadAndBarrel<3>(config);
}

// The dies are unilateral: a ram that retracts lets go of the billet, the load falls to zero and
// never turns into tension, and the plastic strain stays as formed.
TEST(PressModel, RetractingDieLetsGoOfTheBillet) {
  PressModel<double, 2> press(SeedAxialTest(4));
  ASSERT_EQ(press.AdvanceTo(3.0, 3.0 * kRamSpeed).status, StepStatus::kOk);
  const double peak = press.Outputs().load_top;
  const double strain = press.Outputs().mean_plastic_strain;
  double lowest = peak;
  for (int k = 1; k <= 40; ++k) {  // 1 mm up at 2.5 mm/s, 10 ms samples
    ASSERT_EQ(press.AdvanceTo(3.0 + 0.01 * k, 3.0 * kRamSpeed - 2.5e-5 * k).status,
              StepStatus::kOk);
    lowest = std::min(lowest, press.Outputs().load_top);
  }
  const auto out = press.Outputs();
  std::printf("retraction: peak %.3f kN, lowest %.4f kN, final top %.5f kN, bottom %.5f kN\n",
              peak / 1e3, lowest / 1e3, out.load_top / 1e3, out.load_bottom / 1e3);
  EXPECT_GT(lowest, -1e-2 * peak);
  EXPECT_LT(std::abs(out.load_top), 1e-3 * peak);
  EXPECT_LT(std::abs(out.load_bottom), 1e-2 * peak);
  EXPECT_NEAR(out.mean_plastic_strain / strain, 1.0, 1e-2);
}

// Heat in the press (issue 4): plastic heating, die chill, CVODE without allocation.
PressConfig<double> HotAxialTest(int n) {
  auto c = SeedAxialTest(n);
  c.thermal.enabled = true;
  c.thermal.material.conductivity = 150, c.thermal.material.specific_heat = 960;
  c.thermal.material.density = 2810;
  return c;
}

TEST(PressModelHeat, InsulatedBilletWarmsByTheTaylorQuinneyShareOfPlasticWork) {
  // No die conductance, no convection: sum rho c V0 dT = beta W_p within 1 %.
  PressModel<double, 2> press(HotAxialTest(4));
  const double T0 = 673.15;
  ASSERT_EQ(press.AdvanceTo(0.5 * kHeight / kRamSpeed, 0.5 * kHeight).status, StepStatus::kOk);
  const auto out = press.Outputs();
  double volume = 0;
  for (double v : press.solver().model().volume)
    volume += v;
  const double heat = 2810.0 * 960.0 * volume * (out.mean_temperature - T0);
  std::printf("plastic work %.2f J, heat %.2f J, mean rise %.3f K\n", out.plastic_work, heat,
              out.mean_temperature - T0);
  EXPECT_GT(out.mean_temperature - T0, 1.0);
  EXPECT_NEAR(heat / (0.9 * out.plastic_work), 1.0, 1e-2);
}

TEST(PressModelHeat, ColdDiesChillTheBilletFaces) {
  // Dies at 200 C with h = 3000 W/m^2/K: the particles on the die faces end colder than the
  // centre, and the billet loses heat.
  auto config = HotAxialTest(4);
  config.thermal.config.contact_conductance = 3000;
  config.thermal.top_die_temperature = config.thermal.bottom_die_temperature = 473.15;
  PressModel<double, 2> press(config);
  press.AdvanceTo(2.0, 2.0 * kRamSpeed);
  const auto& T = press.solver().state().temperature;
  const auto& X = press.solver().model().position;
  double face = 1e9, centre = 0;
  for (std::size_t i = 0; i < T.size(); ++i) {
    if (X[i][1] < 3.2e-3) face = std::min(face, T[i]);
    if (std::abs(X[i][1] - kHeight / 2) < 3.2e-3) centre = std::max(centre, T[i]);
  }
  EXPECT_LT(face, centre - 5.0);
  EXPECT_LT(press.Outputs().mean_temperature, 673.15);
}

TEST(PressModelHeat, CoupledStepWithCvodeMakesNoHeapAllocation) {
  // One AdvanceTo over 0.5 s: the thermal step is 5x the diffusion limit, so CVODE takes it.
  auto config = HotAxialTest(4);
  config.thermal.config.contact_conductance = 3000;
  config.thermal.top_die_temperature = config.thermal.bottom_die_temperature = 473.15;
  PressModel<double, 2> press(config);
  press.AdvanceTo(0.5, 0.5 * kRamSpeed);  // the first CVode call allocates
  {
    test::HeapGuard guard;
    press.AdvanceTo(1.0, 1.0 * kRamSpeed);
  }
  EXPECT_EQ(press.thermal_report().path, ThermalPath::kCvode);
  EXPECT_EQ(press.thermal_report().status, ThermalStatus::kOk);
}

// A dwell (the twin's rule for a long gap in the input): the mechanics hold bit for bit, the
// clock moves on by the dwell, and the temperatures advance as the same 10 s held under 200 C
// dies stepped mechanically (22,223 explicit steps, the die standing still) within 0.05 K
// (measured 0.002 K) of a 109 K fall, in four thermal steps and without allocating.
TEST(PressModelHeat, DwellHoldsTheMechanicsAndAdvancesTheHeatInAFewThermalSteps) {
  auto config = HotAxialTest(4);
  config.thermal.config.contact_conductance = 3000;
  config.thermal.top_die_temperature = config.thermal.bottom_die_temperature = 473.15;
  PressModel<double, 2> dwell(config), stepped(config);
  dwell.AdvanceTo(1.0, 1.0 * kRamSpeed);
  stepped.AdvanceTo(1.0, 1.0 * kRamSpeed);
  const auto x = dwell.solver().state().x;
  const auto v = dwell.solver().state().v;
  const auto F = dwell.solver().state().F;
  const std::int64_t steps = dwell.solver().state().steps;
  const double before = dwell.Outputs().mean_temperature;
  const double t0 = dwell.solver().state().time;
  {
    test::HeapGuard guard;
    ASSERT_EQ(dwell.Dwell(10.0, 4).status, StepStatus::kOk);
  }
  ASSERT_EQ(stepped.AdvanceTo(t0 + 10.0, 1.0 * kRamSpeed).status, StepStatus::kOk);
  EXPECT_EQ(dwell.solver().state().x, x);
  EXPECT_EQ(dwell.solver().state().v, v);
  EXPECT_EQ(dwell.solver().state().F, F);
  EXPECT_EQ(dwell.solver().state().steps, steps);
  EXPECT_EQ(dwell.solver().state().time, t0 + 10.0);
  const double after = dwell.Outputs().mean_temperature;
  std::printf(
      "dwell 10 s: mean %.3f -> %.3f K (stepped %.3f K in %lld steps), %ld CVODE steps in the "
      "last\n",
      before, after, stepped.Outputs().mean_temperature,
      static_cast<long long>(stepped.solver().state().steps - steps), dwell.thermal_report().steps);
  EXPECT_LT(after, before - 20.0);
  EXPECT_NEAR(after, stepped.Outputs().mean_temperature, 0.05);
  EXPECT_EQ(dwell.thermal_report().path, ThermalPath::kCvode);
}

}  // namespace
}  // namespace forgetwin::solver

// ---- the updated-Lagrangian press model (issue 8) ----

namespace forgetwin::solver {
namespace {

PressConfig<double> UpdatedLagrangian(PressConfig<double> c) {
  c.formulation = Formulation::kUpdatedLagrangian;
  c.billet.model = BilletModel::kFull3D;
  c.dies.contact = DieContact::kPenalty;
  c.solver.kernel.h_over_dx = 1.05;
  return c;
}

TEST(PressModelUpdatedLagrangian, RejectsWhatItDoesNotSupportNamingTheCaseKey) {
  auto expect_throw = [](auto make, const std::string& text) {
    try {
      make();
      ADD_FAILURE() << "expected std::invalid_argument mentioning '" << text << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  const auto good = UpdatedLagrangian(PerfectlyPlasticBillet(3));
  auto planes = good;
  planes.dies.contact = DieContact::kSymmetryPlane;
  expect_throw([&] { UlsphPressModel<double> p(planes); },
               "dies.contact = \"symmetry-plane\" is not supported with solver.formulation = "
               "\"updated-lagrangian\"");
  auto heat = good;
  heat.thermal.enabled = true;
  expect_throw([&] { UlsphPressModel<double> p(heat); }, "heat (the [thermal] table)");
  auto quarter = good;
  quarter.billet.model = BilletModel::kQuarter3D;
  expect_throw([&] { UlsphPressModel<double> p(quarter); }, "billet.model = \"quarter-3d\"");
  expect_throw([&] { PressModel<double, 3> p(good); },
               "solver.formulation = \"updated-lagrangian\" given to the total-lagrangian press "
               "model");
  auto tl = good;
  tl.formulation = Formulation::kTotalLagrangian;
  expect_throw([&] { UlsphPressModel<double> p(tl); },
               "solver.formulation = \"total-lagrangian\" given to the updated-lagrangian press "
               "model");
}

// Frictionless upsetting between penalty dies of a full 3-D billet (4 across the radius),
// elastic-perfectly plastic at 50 MPa, in both formulations: the load against sigma_y A0 H0 / H
// at 10 and 30 % height reduction [relative errors].
template <typename Model>
std::vector<double> PenaltyUpsettingErrors() {
  auto config = UpdatedLagrangian(PerfectlyPlasticBillet(4));
  if (Model::kTotalLagrangian) config.formulation = Formulation::kTotalLagrangian;
  Model press(config);
  std::vector<double> errors;
  for (double reduction : {0.1, 0.3}) {
    EXPECT_EQ(press.AdvanceTo(reduction * kHeight / kRamSpeed, reduction * kHeight).status,
              StepStatus::kOk);
    const double expected = 50e6 * M_PI * 12.7e-3 * 12.7e-3 / (1 - reduction);
    errors.push_back(press.Outputs().load_top / expected - 1);
  }
  return errors;
}

TEST(PressModelUpdatedLagrangian, PenaltyUpsettingFollowsTheFlowStress) {
  // The updated-Lagrangian model reads the same flow law through its own return mapping: its
  // load is sigma_y A0 H0 / H within 12 % at this coarse resolution. Measured at 10 / 30 %:
  // UL -10.4 / -5.6 %, TL +14.6 / +19.9 % (penalty dies, unlike the exact symmetry planes, are
  // a first-layer error in both, of opposite signs); at 6 across UL -4.4 / +0.4 %,
  // TL +9.2 / +12.6 %.
  const auto tl = PenaltyUpsettingErrors<PressModel<double, 3>>();
  const auto ul = PenaltyUpsettingErrors<UlsphPressModel<double>>();
  for (std::size_t k = 0; k < tl.size(); ++k) {
    std::printf("penalty upsetting at %s %%: load error TL %+.2f %%, UL %+.2f %%\n",
                k == 0 ? "10" : "30", 100 * tl[k], 100 * ul[k]);
    EXPECT_LT(std::abs(ul[k]), 0.12);
  }
}

TEST(PressModelUpdatedLagrangian, ResetRepeatsTheStrokeWithoutAllocating) {
  UlsphPressModel<double> press(UpdatedLagrangian(PerfectlyPlasticBillet(3)));
  press.AdvanceTo(1.0, kRamSpeed * 1.0);
  const auto first = OutputBytes(press.Outputs());
  {
    test::HeapGuard guard;
    press.Reset(673.15);
    press.AdvanceTo(1.0, kRamSpeed * 1.0);
  }
  EXPECT_EQ(OutputBytes(press.Outputs()), first);
}

}  // namespace
}  // namespace forgetwin::solver
