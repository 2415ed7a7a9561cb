// The twin's estimator (twin/estimator.hpp, issue 14) in the twin core: refusals, the cycle
// allocates nothing and repeats bit for bit, alarms and the capacity forecast. The estimator's
// accuracy on the validation logs is tests/replay/estimator_validation_test.cpp.
#include "twin/estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/heap_guard.hpp"
#include "tests/twin/twin_test_support.hpp"
#include "twin/twin_core.hpp"

namespace forgetwin::twin {
namespace {

using M = lcmt_press_measurement;
using E = lcmt_twin_estimate;

const std::filesystem::path kSynthetic = test::kLogDir / "synthetic";

// The twin's case at 4 across, its members at 4 across: quick, also under the sanitizers.
sim::Case CoarseCase() {
  sim::Case c =
      sim::ReadCase(test::kSourceDir / "cases/axial-673K-2.54mm_s-tabulated-implicit.toml");
  c.press.billet.particles_across_radius = 4;
  return c;
}

TwinConfig WithEstimator(const sim::Case& c, int across, double capacity_N = 0) {
  TwinConfig config;
  config.estimator = EstimatorConfigFor(
      {.enabled = true, .particles_across_radius = across, .press_capacity_N = capacity_N},
      c.run.end_stroke, c.press.billet.DieGap());
  return config;
}

std::string RefusalOf(const EstimatorConfig& e) {
  const sim::Case c = CoarseCase();
  try {
    Estimator estimator(c.press, e, c.run.ram_speed);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(Estimator, RefusesFrictionNodesOutOfOrder) {
  EstimatorConfig e;
  e.forecast_stroke_m = 10e-3;
  e.mu_nodes = {0.0, 0.3, 0.2};
  EXPECT_NE(RefusalOf(e).find("mu_nodes: expected increasing"), std::string::npos) << RefusalOf(e);
}

TEST(Estimator, RefusesAForecastOutsideTheDieGap) {
  EstimatorConfig e;
  e.forecast_stroke_m = 30e-3;  // the gap is 25.4 mm
  EXPECT_NE(RefusalOf(e).find("forecast_stroke_m = 0.03"), std::string::npos) << RefusalOf(e);
  EXPECT_THROW(EstimatorConfigFor({.enabled = true, .forecast_reduction = 1.2}, 12.7e-3, 25.4e-3),
               std::invalid_argument);
}

// After the first stroke has begun, the rest of the log through the core with the estimator on
// allocates nothing; two twins give the same estimate bytes.
TEST(Estimator, CycleAllocatesNothingAndRepeatsBitForBit) {
  const sim::Case c = CoarseCase();
  const std::vector<M> log = test::ReadLog(kSynthetic / "mu0.20-dT+0K.csv");
  auto run = [&](bool guarded) {
    TwinCore core(c.press, WithEstimator(c, 4));
    std::vector<E> out;
    out.reserve(log.size());
    std::size_t i = 0;
    for (; i < log.size() && core.status().stroke == 0; ++i)
      core.Process(log[i]);
    forgetwin::test::HeapGuard guard("TwinCore::Process with the estimator");
    if (!guarded) guard.Release();
    for (; i < log.size(); ++i) {
      core.Process(log[i]);
      if (core.estimate_ready()) out.push_back(core.estimate());
    }
    return out;
  };
  const std::vector<E> a = run(true), b = run(false);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 500u);
  std::vector<std::uint8_t> ba(static_cast<std::size_t>(a[0].getEncodedSize()));
  std::vector<std::uint8_t> bb(ba.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i].encode(ba.data(), 0, static_cast<int>(ba.size()));
    b[i].encode(bb.data(), 0, static_cast<int>(bb.size()));
    ASSERT_EQ(0, std::memcmp(ba.data(), bb.data(), ba.size())) << "estimate " << i;
  }
  EXPECT_GT(a.back().updates, 50);
}

// The estimate after the last sample of the log's compression (the deepest ram position).
E EstimateAtDeepest(const sim::Case& c, const TwinConfig& config, const std::string& log_name,
                    std::int32_t* alarms_seen, std::string* error_texts) {
  const std::vector<M> log = test::ReadLog(kSynthetic / log_name);
  TwinCore core(c.press, config);
  E deepest{};
  double deepest_m = -1;
  for (const M& m : log) {
    core.Process(m);
    if (core.status_ready() &&
        std::strstr(reinterpret_cast<const char*>(core.status().last_error), "alarm") != nullptr) {
      error_texts->append(reinterpret_cast<const char*>(core.status().last_error),
                          static_cast<std::size_t>(core.status().last_error_length));
      error_texts->append("\n");
    }
    if (!core.estimate_ready()) continue;
    *alarms_seen |= core.estimate().alarms;
    if (std::isfinite(core.estimate().forecast_load_N) && m.ram_position_m > deepest_m) {
      deepest_m = m.ram_position_m;
      deepest = core.estimate();
    }
  }
  return deepest;
}

// A press capacity below the stroke's peak load is forecast before it is reached, with an alarm
// naming it in the status; a capacity above it is not.
TEST(Estimator, ForecastsTheStrokeWhereThePressCapacityIsReached) {
  const sim::Case c = CoarseCase();
  std::int32_t alarms = 0;
  std::string texts;
  const E low =
      EstimateAtDeepest(c, WithEstimator(c, 4, 70e3), "mu0.10-dT+0K.csv", &alarms, &texts);
  EXPECT_NE(alarms & E::ALARM_CAPACITY, 0);
  EXPECT_NE(texts.find("forecast reaches the capacity 70 kN"), std::string::npos) << texts;
  alarms = 0;
  texts.clear();
  const E high =
      EstimateAtDeepest(c, WithEstimator(c, 4, 200e3), "mu0.10-dT+0K.csv", &alarms, &texts);
  EXPECT_EQ(alarms & E::ALARM_CAPACITY, 0);
  EXPECT_TRUE(std::isnan(high.capacity_stroke_m));
  EXPECT_LE(low.capacity_stroke_m, low.stroke_m);  // reached by the end of the stroke
}

// The forecast stroke where 70 kN is reached, made early in the stroke, against the stroke where
// the measured load reaches it: within 1 mm (about 8 % of the stroke).
TEST(Estimator, CapacityStrokeForecastEarlyIsNearTheMeasuredOne) {
  const sim::Case c = CoarseCase();
  const std::vector<M> log = test::ReadLog(kSynthetic / "mu0.10-dT+0K.csv");
  TwinCore core(c.press, WithEstimator(c, 4, 70e3));
  double forecast_at_20 = NAN, measured = NAN;
  for (const M& m : log) {
    core.Process(m);
    if (!core.estimate_ready()) continue;
    const E& e = core.estimate();
    if (std::isnan(forecast_at_20) && e.stroke_m >= 0.2 * c.press.billet.DieGap()) {
      forecast_at_20 = e.capacity_stroke_m;
    }
    if (std::isnan(measured) && m.measured_load_N >= 70e3) measured = e.stroke_m;
  }
  ASSERT_TRUE(std::isfinite(measured));
  EXPECT_NEAR(forecast_at_20, measured, 1e-3);
}

}  // namespace
}  // namespace forgetwin::twin
