// The flow laws in fixed point (issue 13): the committed 7075 laws and the seed's Table 1,
// converted to the mm-ms-g units by solver/scalar/model_units.hpp, give the double stress and
// slopes over the hot-forging range.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "solver/materials/flow_stress.hpp"
#include "solver/scalar/model_units.hpp"
#include "solver/sim/material_toml.hpp"

namespace forgetwin::solver {
namespace {

constexpr double kRate = model_units::UnitsOf<Fixed>::kRate;
constexpr double kStress = model_units::UnitsOf<Fixed>::kStress;

struct Worst {
  double stress = 0, strain_slope = 0;
};

// Largest stress difference and strain-slope difference between the double law and its
// fixed-point conversion, relative to the stress or 1 MPa if larger (near zero strain some laws
// give a vanishing stress: Hensel-Spittel's e^{m4/eps} is 1e-3 Pa at its strain floor), over
// strains 0.01..1.2, rates 0.01..10 /s (the press cases run at 0.1 and 1 /s; slower rates are
// resolved more coarsely in 1/ms: 2.3e-10 /ms is 2e-5 of 0.01 /s) and 573..773 K.
Worst CompareOverTheForgingRange(const FlowLaw<double>& law) {
  const FlowLaw<Fixed> fixed = model_units::ToModelUnits<Fixed>(law);
  Worst w;
  // Strains between the tables' nodes (on a node the slope is that of the cell above, and a
  // strain rounded to the other side of it takes the other cell's).
  for (double eps = 0.0123; eps <= 1.2; eps += 0.05) {
    for (double rate : {1e-2, 3e-2, 0.1, 0.3, 1.0, 3.0, 10.0}) {
      for (double kelvin = 573.15; kelvin <= 773.15; kelvin += 25) {
        const auto d = EvaluateWithSlopes(law, eps, rate, kelvin);
        const auto f = EvaluateWithSlopes(fixed, Fixed(eps), Fixed(rate * kRate), Fixed(kelvin));
        const double stress = static_cast<double>(f.stress) / kStress;
        const double slope = static_cast<double>(f.d_stress_d_strain) / kStress;
        const double scale = std::max(d.stress, 1e6);
        w.stress = std::max(w.stress, std::abs(stress - d.stress) / scale);
        w.strain_slope = std::max(w.strain_slope, std::abs(slope - d.d_stress_d_strain) / scale);
      }
    }
  }
  return w;
}

class FixedFlowLaw : public ::testing::TestWithParam<std::string> {};

TEST_P(FixedFlowLaw, GivesTheDoubleStressWithinFivePartsInOneHundredThousand) {
  const auto law = sim::ReadFlowLawToml(std::string(FORGETWIN_SOURCE_DIR) +
                                        "/cases/materials/7075-as-cast-" + GetParam() + ".toml");
  const Worst w = CompareOverTheForgingRange(law);
  std::printf("%s: stress within %.2e, strain slope within %.2e of the stress\n",
              GetParam().c_str(), w.stress, w.strain_slope);
  // The largest differences: the ln-Z table's (2.3e-5: its rates shifted to equal Z at a cooler
  // node fall to 1e-8 /ms, a few dozen resolution steps) and Zener-Hollomon's (4e-6: alpha's
  // higher polynomial coefficients are ~1e-4 /MPa, resolved to 2e-6).
  EXPECT_LT(w.stress, 5e-5);
  EXPECT_LT(w.strain_slope, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Committed7075, FixedFlowLaw,
                         ::testing::Values("johnson-cook", "hensel-spittel", "zener-hollomon",
                                           "sellars-tegart", "tabulated", "tabulated-ln-z"));

TEST(FixedFlowLaws, SeedTableOneJohnsonCookGivesTheDoubleStress) {
  const Worst w = CompareOverTheForgingRange(SeedTable1JohnsonCook<double>());
  EXPECT_LT(w.stress, 1e-6);
  EXPECT_LT(w.strain_slope, 1e-4);
}

TEST(FixedFlowLaws, ConversionRejectsAValueOutOfRangeNamingIt) {
  JohnsonCookParams<double> p = SeedTable1JohnsonCook<double>();
  p.A = 5e15;  // Pa: 5e9 MPa
  try {
    (void)model_units::ToModelUnits<Fixed>(FlowLaw<double>(p));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("flow_law.A_MPa (Johnson-Cook)"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace forgetwin::solver
