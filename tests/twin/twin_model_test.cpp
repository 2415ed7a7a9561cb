// twin/twin_model: the twin's press model in the case's scalar (issue 13). The fixed-point and
// float twins follow the double twin on the 673 K log, allocate nothing per cycle and repeat
// their bytes; an overflow inside the fixed-point model is SOLVER_FAILED with the operation and
// the quantity in the status.
#include "twin/twin_model.hpp"

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/heap_guard.hpp"
#include "tests/twin/twin_test_support.hpp"
#include "twin/twin_core.hpp"

namespace forgetwin::twin {
namespace {

using M = lcmt_press_measurement;
using P = lcmt_twin_prediction;

TwinConfig In(solver::ScalarType scalar) {
  TwinConfig c;
  c.scalar = scalar;
  return c;
}

std::vector<P> Predictions(TwinCore& core, const std::vector<M>& log) {
  std::vector<P> out;
  out.reserve(log.size());
  for (const M& m : log) {
    if (core.Process(m)) out.push_back(core.prediction());
  }
  return out;
}

// The largest |load / double's load - 1| over the samples where double predicts more than 5 kN.
double LargestDeviationFromDouble(const std::vector<P>& other, const std::vector<P>& twin) {
  double worst = 0;
  for (std::size_t i = 0; i < twin.size(); ++i) {
    if (!(twin[i].predicted_load_N > 5e3)) continue;
    worst = std::max(worst, std::abs(other[i].predicted_load_N / twin[i].predicted_load_N - 1));
  }
  return worst;
}

// The 673 K log through the twin's test case (4 across, explicit, Hensel-Spittel) in each scalar:
// the same samples predicted, and the load of the stroke within 0.5 % of double's wherever it is
// above 5 kN (measured: fixed 3e-6, float 2e-4 — float's 24 bits on positions of 25 mm move
// the 1e-6 strains of the elastic start).
TEST(TwinModel, FixedAndFloatTwinsFollowTheDoubleTwinOnThe673KLog) {
  const std::vector<M> log = test::ReadLog(test::kNominalLog);
  TwinCore twin(test::TestCase().press, In(solver::ScalarType::kDouble));
  const std::vector<P> reference = Predictions(twin, log);
  for (const solver::ScalarType scalar : {solver::ScalarType::kFixed, solver::ScalarType::kFloat}) {
    TwinCore core(test::TestCase().press, In(scalar));
    EXPECT_EQ(core.model().scalar(), scalar);
    const std::vector<P> predictions = Predictions(core, log);
    ASSERT_EQ(predictions.size(), reference.size()) << solver::ScalarTypeName(scalar);
    for (std::size_t i = 0; i < predictions.size(); ++i) {
      ASSERT_EQ(predictions[i].solver_status, reference[i].solver_status)
          << solver::ScalarTypeName(scalar) << " " << i << ": "
          << std::string(reinterpret_cast<const char*>(core.status().last_error),
                         static_cast<std::size_t>(core.status().last_error_length));
    }
    const double worst = LargestDeviationFromDouble(predictions, reference);
    std::printf("%s: largest |load / double's - 1| above 5 kN: %.3g\n",
                solver::ScalarTypeName(scalar), worst);
    EXPECT_LT(worst, 0.005) << solver::ScalarTypeName(scalar);
  }
}

// After the first stroke's set-up, the fixed-point twin processes the faulty log without a heap
// allocation, and two twins give the same bytes.
TEST(TwinModel, FixedPointTwinAllocatesNothingAndRepeatsItsBytes) {
  const std::vector<M> log = test::ReadLog(test::kFaultyLog);
  auto run = [&](bool guarded) {
    TwinCore core(test::TestCase().press, In(solver::ScalarType::kFixed));
    std::vector<P> out;
    out.reserve(log.size());
    for (std::size_t i = 0; i < 60; ++i) {
      if (core.Process(log[i])) out.push_back(core.prediction());
    }
    forgetwin::test::HeapGuard guard("TwinCore::Process on the fixed-point model");
    if (!guarded) guard.Release();
    for (std::size_t i = 60; i < log.size(); ++i) {
      if (core.Process(log[i])) out.push_back(core.prediction());
    }
    return out;
  };
  const auto a = run(true), b = run(false);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a[i].predicted_load_N, &b[i].predicted_load_N, sizeof(double)), 0) << i;
  }
}

// An elastic billet of E = 9000 GPa (no flow law): pressed 50 %, its stress of some 1e7 MPa over
// the die face adds up to a die load beyond the +-2^31 N of the Q31.32 range (every value of the
// case itself is inside it): the predictions are SOLVER_FAILED (NaN values) from there on and the
// status names the fixed-point overflow with its operation and quantity.
TEST(TwinModel, FixedPointOverflowIsSolverFailedWithTheQuantity) {
  solver::PressConfig<double> press = test::TestCase().press;
  press.material.flow_law.reset();
  press.material.youngs_modulus = 9000e9;
  TwinCore core(press, In(solver::ScalarType::kFixed));
  bool failed = false;
  for (const M& m : test::ReadLog(test::kNominalLog)) {
    if (!core.Process(m)) continue;
    if (core.prediction().solver_status == P::SOLVER_FAILED) {
      failed = true;
      EXPECT_TRUE(std::isnan(core.prediction().predicted_load_N));
      break;
    }
  }
  ASSERT_TRUE(failed);
  const lcmt_twin_status& s = core.status();
  const std::string error(reinterpret_cast<const char*>(s.last_error),
                          static_cast<std::size_t>(s.last_error_length));
  EXPECT_NE(error.find("solver: fixed-point overflow ("), std::string::npos) << error;
  std::printf("%s\n", error.c_str());
}

// A case the fixed-point model does not run is refused when the twin is built.
TEST(TwinModel, FixedPointTwinRefusesHeatNamingTheKey) {
  const sim::Case c =
      sim::ReadCase(test::kSourceDir / "cases/axial-673K-2.54mm_s-tabulated-implicit.toml");
  try {
    TwinCore core(c.press, In(solver::ScalarType::kFixed));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("solver.scalar = \"fixed\""), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace forgetwin::twin
