// The implicit quasi-static press model (solver/implicit/quasi_static.hpp, issue 12): closed
// forms, the explicit model, friction against resolution, retraction, allocation, determinism.
#include "solver/implicit/quasi_static.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "solver/press/press_model.hpp"
#include "tests/solver/implicit/perfectly_plastic_billet.hpp"
#include "tests/support/heap_guard.hpp"

namespace forgetwin::solver {
namespace {

constexpr double kRamSpeed = 2.54e-3, kHeight = 25.4e-3, kRadius = 12.7e-3;
constexpr double kArea = M_PI * kRadius * kRadius;

PressConfig<double> PerfectlyPlastic(int across, double mu,
                                     Integration integration = Integration::kImplicitQuasiStatic,
                                     DieContact contact = DieContact::kPenalty) {
  return test::PerfectlyPlasticBillet(across, mu, integration, contact);
}

PressConfig<double> MirrorDies(int across, double mu,
                               Integration integration = Integration::kImplicitQuasiStatic) {
  return PerfectlyPlastic(across, mu, integration, DieContact::kSymmetryPlane);
}

// Drives the die at the ram speed in `samples` equal steps to `reduction` and returns the load
// [N] at each of the `marks` (fractions of the height).
std::vector<double> LoadsAt(PressModel<double, 2>& press, double reduction, int samples,
                            const std::vector<double>& marks) {
  std::vector<double> loads;
  std::size_t next = 0;
  for (int k = 1; k <= samples; ++k) {
    const double s = reduction * kHeight * k / samples;
    const auto r = press.AdvanceTo(s / kRamSpeed, s);
    EXPECT_EQ(r.status, StepStatus::kOk) << ToString(press.increment_report().status);
    if (r.status != StepStatus::kOk) break;
    if (next < marks.size() && std::abs(s - marks[next] * kHeight) < 1e-12) {
      loads.push_back(press.Outputs().load_top);
      ++next;
    }
  }
  return loads;
}

void ExpectUniformDeformationLoad(const PressConfig<double>& config, const char* dies) {
  PressModel<double, 2> press(config);
  const std::vector<double> marks{0.1, 0.3, 0.5};
  const auto loads = LoadsAt(press, 0.5, 50, marks);
  ASSERT_EQ(loads.size(), marks.size());
  for (std::size_t k = 0; k < marks.size(); ++k) {
    const double uniform = 50e6 * kArea / (1 - marks[k]);
    std::printf("frictionless, %s, at %.0f %%: %.4f kN, sigma A0 H0/H %.4f kN (%+.4f %%)\n", dies,
                100 * marks[k], loads[k] / 1e3, uniform / 1e3, 100 * (loads[k] / uniform - 1));
    EXPECT_NEAR(loads[k] / uniform, 1.0, 1e-3) << marks[k];
  }
}

TEST(QuasiStaticPress, FrictionlessUpsettingIsTheUniformDeformationLoad) {
  // Elastic-perfectly-plastic 50 MPa, mirror dies: F = sigma A0 H0 / H within 0.1 %.
  ExpectUniformDeformationLoad(MirrorDies(8, 0.0), "mirror dies");
}

TEST(QuasiStaticPress, FrictionlessUpsettingOnPenaltyDieFacesIsTheUniformDeformationLoad) {
  // The same on penalty dies: the mapped cell faces of the top and bottom layers sit on the dies
  // in homogeneous upsetting, so it is still the solution, within 0.1 % (measured -0.03 %).
  ExpectUniformDeformationLoad(PerfectlyPlastic(8, 0.0), "penalty die faces");
}

TEST(QuasiStaticPress, SeedTableOneCaseFollowsTheUniformDeformationLoad) {
  // The seed's axial test (Table 1 Johnson-Cook at 673 K, 2.54 mm/s): sigma(ln(H0/H), v/H, T)
  // A0 H0/H within 0.5 %, solving every 0.1 % of the height (the twin's 10 ms samples). The rate
  // enters through the increment (rates = increment / dt) and this law is very rate sensitive
  // (C = 0.862 just above its reference rate): the load falls with the increment size, -0.2 %
  // at 0.1 %, -0.7 to -0.9 % at 0.5 %, -1.1 to -1.4 % at 1 % (measured; more than the
  // increment's mean rate explains, not yet understood).
  PressConfig<double> c;
  c.billet.particles_across_radius = 8;
  c.material.flow_law = SeedTable1JohnsonCook<double>();
  c.initial_temperature = 673.15;
  c.integration = Integration::kImplicitQuasiStatic;
  c.implicit.solve_travel_over_gap = 0;  // every sample solved, none extrapolated
  PressModel<double, 2> press(c);
  const auto law = SeedTable1JohnsonCook<double>();
  const std::vector<double> marks{0.1, 0.3, 0.5};
  const auto loads = LoadsAt(press, 0.5, 500, marks);
  ASSERT_EQ(loads.size(), marks.size());
  for (std::size_t k = 0; k < marks.size(); ++k) {
    const double H = kHeight * (1 - marks[k]);
    const double uniform =
        FlowStress(law, std::log(kHeight / H), kRamSpeed / H, 673.15) * kArea * kHeight / H;
    std::printf("Table 1 at %.0f %%: %.4f kN, uniform deformation %.4f kN (%+.3f %%)\n",
                100 * marks[k], loads[k] / 1e3, uniform / 1e3, 100 * (loads[k] / uniform - 1));
    EXPECT_NEAR(loads[k] / uniform, 1.0, 5e-3) << marks[k];
  }
}

// Implicit against explicit on the same discretisation (8 across, hourglass 0.02, mirror dies:
// the explicit model's penalty dies put the contact at the particle centres, not at the mapped
// cell faces) and the same friction law (a tangential spring returned to mu N), load history at
// every 5 % of reduction, within the 1 %. Measured: largest 0.19 % at mu = 0.1 (at 5 %),
// 0.21 % at mu = 0.3 (at 50 %). (With the explicit model's former friction, capped at the force
// that stops a particle in one step, sticking points crept and the gap at mu = 0.3 was 1.85 %.)
void ExpectImplicitFollowsExplicit(double mu, double tolerance) {
  PressModel<double, 2> implicit(MirrorDies(8, mu));
  PressModel<double, 2> explicit_model(MirrorDies(8, mu, Integration::kExplicit));
  double worst = 0;
  for (int k = 1; k <= 10; ++k) {
    const double s = 0.05 * k * kHeight;
    ASSERT_EQ(implicit.AdvanceTo(s / kRamSpeed, s).status, StepStatus::kOk);
    ASSERT_EQ(explicit_model.AdvanceTo(s / kRamSpeed, s).status, StepStatus::kOk);
    const double ratio = implicit.Outputs().load_top / explicit_model.Outputs().load_top;
    std::printf("mu %.1f at %2d %%: implicit %.4f kN, explicit %.4f kN (%+.3f %%)\n", mu, 5 * k,
                implicit.Outputs().load_top / 1e3, explicit_model.Outputs().load_top / 1e3,
                100 * (ratio - 1));
    worst = std::max(worst, std::abs(ratio - 1));
  }
  EXPECT_LT(worst, tolerance);
}

TEST(QuasiStaticPress, FollowsTheExplicitModelWithFrictionPointOne) {
  ExpectImplicitFollowsExplicit(0.1, 1e-2);
}

TEST(QuasiStaticPress, FollowsTheExplicitModelWithFrictionPointThree) {
  ExpectImplicitFollowsExplicit(0.3, 1e-2);
}

TEST(QuasiStaticPress, LoadDoesNotDependOnTheIncrementSize) {
  // Friction integrated as an elastic-plastic law has no rate in it: 50 or 500 increments to
  // 50 % give the same load within 0.1 % (mu = 0.3).
  PressModel<double, 2> coarse(PerfectlyPlastic(8, 0.3)), fine(PerfectlyPlastic(8, 0.3));
  const double a = LoadsAt(coarse, 0.5, 50, {0.5}).at(0);
  const double b = LoadsAt(fine, 0.5, 500, {0.5}).at(0);
  std::printf("mu 0.3 at 50 %%: %.4f kN (50 increments), %.4f kN (500)\n", a / 1e3, b / 1e3);
  EXPECT_NEAR(a / b, 1.0, 1e-3);
}

// The first guess of an increment (QuasiStaticConfig::predictor_order): the last three committed
// states extrapolated quadratically in the die travel start Newton nearer equilibrium than the
// last increment scaled, so it needs fewer iterations, and the converged loads are the same
// (mu = 0.3, mirror dies, 8 across, an increment every 0.8 % of the height to 49.6 %).
TEST(QuasiStaticPress, SecondOrderPredictorStartsNearerEquilibrium) {
  double first[2] = {0, 0}, load[2] = {0, 0};
  int iterations[2] = {0, 0};
  for (int order = 1; order <= 2; ++order) {
    PressConfig<double> c = MirrorDies(8, 0.3);
    c.implicit.newton.predictor_order = order;
    c.implicit.solve_travel_over_gap = 0;
    PressModel<double, 2> press(c);
    for (int k = 1; k <= 62; ++k) {
      const double s = 0.008 * k * kHeight;
      ASSERT_EQ(press.AdvanceTo(s / kRamSpeed, s).status, StepStatus::kOk);
      if (k < 3) continue;  // from the third increment on both have their history
      first[order - 1] += press.increment_report().first_residual;
      iterations[order - 1] += press.increment_report().iterations;
    }
    load[order - 1] = press.Outputs().load_top;
  }
  std::printf(
      "increments 3-62: first residual %.1f N (linear) against %.1f N (quadratic), Newton "
      "iterations %d against %d; load at 49.6 %% %.4f kN against %.4f kN\n",
      first[0], first[1], iterations[0], iterations[1], load[0] / 1e3, load[1] / 1e3);
  EXPECT_LT(first[1], 0.5 * first[0]);
  EXPECT_LT(iterations[1], iterations[0]);
  EXPECT_NEAR(load[1] / load[0], 1.0, 1e-4);
}

TEST(QuasiStaticPress, ExtrapolatingBetweenIncrementsMovesTheLoadLittle) {
  // A twin fed every 0.1 % of the height solves every 0.5 % (extrapolate_below_percent) and
  // extrapolates the loads between: against solving every sample, mu = 0.3, within 0.2 % at
  // 10/30/50 % (measured: 0.08 % at 50 %).
  auto every = PerfectlyPlastic(8, 0.3);
  every.implicit.solve_travel_over_gap = 0;
  PressModel<double, 2> solved(every), extrapolated(PerfectlyPlastic(8, 0.3));
  const std::vector<double> marks{0.1, 0.3, 0.5};
  const auto a = LoadsAt(solved, 0.5, 500, marks), b = LoadsAt(extrapolated, 0.5, 500, marks);
  ASSERT_EQ(a.size(), marks.size());
  ASSERT_EQ(b.size(), marks.size());
  for (std::size_t k = 0; k < marks.size(); ++k) {
    std::printf("mu 0.3 at %.0f %%: %.4f kN solved, %.4f kN extrapolated (%+.3f %%)\n",
                100 * marks[k], a[k] / 1e3, b[k] / 1e3, 100 * (b[k] / a[k] - 1));
    EXPECT_NEAR(b[k] / a[k], 1.0, 2e-3) << marks[k];
  }
  EXPECT_LT(extrapolated.implicit_totals().increments, solved.implicit_totals().increments / 3);
}

TEST(QuasiStaticPress, FrictionMakesABarrelAndADeadZone) {
  // mu = 0.3 at 50 %: the free surface bulges beyond the contact radius, and the plastic strain
  // under the die centre (the dead zone) is well below the billet centre's.
  PressModel<double, 2> press(PerfectlyPlastic(8, 0.3));
  LoadsAt(press, 0.5, 50, {});
  const auto& st = press.solver().state();
  const double dx = press.particles().spacing, H = 0.5 * kHeight;
  double barrel = 0, centre = 0, under_die = 1e9;
  for (std::size_t i = 0; i < st.x.size(); ++i) {
    barrel = std::max(barrel, st.x[i][0]);
    const auto& X = press.particles().position[i];
    const double eps = st.plastic[i].plastic_strain;
    if (X[0] < dx && std::abs(X[1] - 0.5 * kHeight) < dx) centre = std::max(centre, eps);
    if (X[0] < dx && X[1] > kHeight - dx) under_die = std::min(under_die, eps);
  }
  (void)H;
  std::printf("barrel %.3f mm, contact %.3f mm, centre strain %.3f, under the die %.3f\n",
              barrel * 1e3, press.Outputs().contact_radius * 1e3, centre, under_die);
  EXPECT_GT(barrel, 1.03 * press.Outputs().contact_radius);
  EXPECT_LT(under_die, 0.5 * centre);
}

// After 30 % the ram goes back 1 mm: the load falls to zero and never pulls, the billet keeps
// its plastic strain.
void ExpectDieLetsGo(const PressConfig<double>& config) {
  PressModel<double, 2> press(config);
  LoadsAt(press, 0.3, 30, {});
  const double peak = press.Outputs().load_top, strain = press.Outputs().mean_plastic_strain;
  const double t0 = 0.3 * kHeight / kRamSpeed, s0 = 0.3 * kHeight;
  double lowest = peak;
  for (int k = 1; k <= 40; ++k) {
    ASSERT_EQ(press.AdvanceTo(t0 + 0.01 * k, s0 - 2.5e-5 * k).status, StepStatus::kOk)
        << ToString(press.increment_report().status);
    lowest = std::min(lowest, press.Outputs().load_top);
  }
  const auto out = press.Outputs();
  std::printf("retraction: peak %.3f kN, lowest %.5f kN, final %.6f kN, released %d\n", peak / 1e3,
              lowest / 1e3, out.load_top / 1e3, press.increment_report().top_released);
  // Mirror dies free the top plane; penalty die faces simply stop touching.
  if (config.dies.contact == DieContact::kSymmetryPlane) {
    EXPECT_TRUE(press.increment_report().top_released);
  }
  EXPECT_GT(lowest, -1e-4 * peak);
  EXPECT_LT(std::abs(out.load_top), 1e-4 * peak);
  EXPECT_NEAR(out.mean_plastic_strain / strain, 1.0, 1e-2);
}

TEST(QuasiStaticPress, RetractingDieLetsGoOfTheBillet) {
  ExpectDieLetsGo(MirrorDies(6, 0.1));
}

TEST(QuasiStaticPress, RetractingPenaltyDieLetsGoOfTheBillet) {
  ExpectDieLetsGo(PerfectlyPlastic(6, 0.1));
}

std::vector<unsigned char> StateBytes(const PressModel<double, 2>& press) {
  const auto& st = press.solver().state();
  std::vector<unsigned char> b;
  auto add = [&b](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    b.insert(b.end(), c, c + n);
  };
  for (std::size_t i = 0; i < st.x.size(); ++i) {
    add(st.x[i].data(), sizeof(double) * 2);
    add(st.P[i].data(), sizeof(double) * 9);
    add(&st.plastic[i].plastic_strain, sizeof(double));
  }
  const auto out = press.Outputs();
  add(&out, sizeof(out));
  return b;
}

TEST(QuasiStaticPress, IncrementsAllocateNothingAndRepeatBitForBit) {
  // With friction and heat: a stroke after Reset() makes no heap allocation and gives the same
  // bytes as the first.
  auto config = PerfectlyPlastic(6, 0.3);
  config.thermal.enabled = true;
  config.thermal.material.conductivity = 150, config.thermal.material.specific_heat = 960;
  config.thermal.material.density = 2810;
  config.thermal.config.contact_conductance = 1e4;
  config.thermal.top_die_temperature = config.thermal.bottom_die_temperature = 573.15;
  PressModel<double, 2> press(config);
  LoadsAt(press, 0.2, 20, {});
  const auto first = StateBytes(press);
  {
    forgetwin::test::HeapGuard guard;
    press.Reset(673.15);
    LoadsAt(press, 0.2, 20, {});
  }
  EXPECT_EQ(StateBytes(press), first);
}

TEST(QuasiStaticPress, RejectsWhatItDoesNotSupportNamingTheKey) {
  PressConfig<double> lateral;
  lateral.billet.model = BilletModel::kLateral3D;
  lateral.billet.particles_across_radius = 3;
  lateral.dies.contact = DieContact::kPenalty;
  lateral.integration = Integration::kImplicitQuasiStatic;
  try {
    PressModel<double, 3> press(lateral);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lateral-3d"), std::string::npos) << e.what();
  }
  try {
    PressConfig<float> single;
    single.integration = Integration::kImplicitQuasiStatic;
    PressModel<float, 2> press(single);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("float"), std::string::npos) << e.what();
  }
}

TEST(QuasiStaticPress, RejectsAPredictorOrderItDoesNotHave) {
  PressConfig<double> c = MirrorDies(4, 0.0);
  c.implicit.newton.predictor_order = 3;
  try {
    PressModel<double, 2> press(c);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("predictor_order must be 1 or 2, got 3"),
              std::string::npos)
        << e.what();
  }
}

// Resolution with friction (mu = 0.3): the load at 50 % against particles across the radius.
// The target is a change of at most 1 % from 16 to 32 across. On penalty die faces:
// 64.29 / 60.98 / 56.01 / 56.61 kN at 4 / 8 / 16 / 32 across, +1.08 % from 16 to 32 (MISSED by
// 0.08 %; CalculiX 57.16 kN). Mid-stroke the resolutions differ more (30 %: 38.61 and 37.19 kN,
// -3.7 %): the side folds onto the die in steps of one contact point, and the steps come at
// other strokes at other resolutions. (On mirror dies: 75.26 / 70.86 / 62.46 / 49.86 kN, the
// last below the frictionless load.) Kept with the target.
TEST(QuasiStaticPressLong, FrictionLoadConvergesWithResolution) {
  std::vector<double> loads;
  for (int n : {4, 8, 16, 32}) {
    PressModel<double, 2> press(PerfectlyPlastic(n, 0.3));
    loads.push_back(LoadsAt(press, 0.5, 100, {0.5}).at(0));
    const auto& t = press.implicit_totals();
    std::printf(
        "n = %2d: load at 50 %% %.4f kN, contact radius %.3f mm, %lld increments, %lld "
        "iterations, %lld tangents\n",
        n, loads.back() / 1e3, press.Outputs().contact_radius * 1e3,
        static_cast<long long>(t.increments), static_cast<long long>(t.iterations),
        static_cast<long long>(t.tangents));
  }
  const double frictionless = 50e6 * kArea / 0.5;
  for (double load : loads)
    EXPECT_GT(load, frictionless);
  EXPECT_NEAR(loads[3] / loads[2], 1.0, 1e-2);
}

}  // namespace
}  // namespace forgetwin::solver
