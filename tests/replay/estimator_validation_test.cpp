// The twin's estimator (twin/estimator.hpp, issue 14) on the validation logs of
// tests/data/press-logs/synthetic/ (made by this project's fine model, 32 across, penalty dies,
// heat on, known mu and dT), replayed through the twin's default case with the estimator's
// defaults, as `forge-replay --estimate` runs it.
//   - EstimatorValidation: the frictionless log at the true temperature raises no alarm and its
//     estimates lie within two sigma of 0 (verification: about 10 s).
//   - EstimatorValidationLong: the issue's targets on every log (long: about 3 minutes):
//     mu within 0.03 and dT within 10 K at 30 % height reduction; the end load forecast made at
//     20 % within 3 % of the measured one; the campaign's step in mu found within one stroke.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "replay/forge_replay/accuracy.hpp"
#include "replay/forge_replay/replay_run.hpp"
#include "solver/sim/case.hpp"
#include "twin/estimator.hpp"

namespace forgetwin::replay {
namespace {

const std::filesystem::path kSource = FORGETWIN_SOURCE_DIR;
const std::filesystem::path kSynthetic = kSource / "tests/data/press-logs/synthetic";
const std::filesystem::path kTwinCase =
    kSource / "cases/axial-673K-2.54mm_s-tabulated-implicit.toml";

std::vector<StrokeEstimate> Estimates(const std::string& log_name) {
  const sim::Case c = sim::ReadCase(kTwinCase);
  twin::TwinConfig config;
  config.estimator =
      twin::EstimatorConfigFor({.enabled = true}, c.run.end_stroke, c.press.billet.DieGap());
  const ReplayRun run =
      RunReplay(c.press, ReadMeasurements(kSynthetic / log_name), nullptr, config);
  return ComputeAccuracy(run).estimates;
}

TEST(EstimatorValidation, FrictionlessLogAtTheTrueTemperatureRaisesNoAlarm) {
  const std::vector<StrokeEstimate> e = Estimates("mu0.00-dT+0K.csv");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].alarms, 0);
  for (const auto& [mu, sigma, dT, dT_sigma] :
       {std::tuple{e[0].mu_at_30, e[0].mu_sigma_at_30, e[0].dT_at_30_K, e[0].dT_sigma_at_30_K},
        std::tuple{e[0].mu_at_end, e[0].mu_sigma_at_end, e[0].dT_at_end_K,
                   e[0].dT_sigma_at_end_K}}) {
    EXPECT_LE(std::abs(mu), 2 * sigma) << mu << " +- " << sigma;
    EXPECT_LE(std::abs(dT), 2 * dT_sigma) << dT << " +- " << dT_sigma << " K";
  }
}

struct Known {
  const char* log;
  double mu, dT_K;
};

TEST(EstimatorValidationLong, EveryLogMeetsTheIssueTargets) {
  const Known logs[] = {{"mu0.10-dT-30K.csv", 0.10, -30}, {"mu0.10-dT+0K.csv", 0.10, 0},
                        {"mu0.10-dT+20K.csv", 0.10, 20},  {"mu0.20-dT-30K.csv", 0.20, -30},
                        {"mu0.20-dT+0K.csv", 0.20, 0},    {"mu0.20-dT+20K.csv", 0.20, 20},
                        {"mu0.35-dT-30K.csv", 0.35, -30}, {"mu0.35-dT+0K.csv", 0.35, 0},
                        {"mu0.35-dT+20K.csv", 0.35, 20}};
  std::printf("log                     mu at 30 %%         dT at 30 %% [K]    forecast at 20 %%\n");
  for (const Known& k : logs) {
    const std::vector<StrokeEstimate> e = Estimates(k.log);
    ASSERT_EQ(e.size(), 1u) << k.log;
    std::printf("%-22s  %.3f +- %.3f (%.2f)  %+6.1f +- %.1f  %+6.2f %%\n", k.log, e[0].mu_at_30,
                e[0].mu_sigma_at_30, k.mu, e[0].dT_at_30_K, e[0].dT_sigma_at_30_K,
                e[0].forecast_error * 100);
    EXPECT_NEAR(e[0].mu_at_30, k.mu, 0.03) << k.log;
    EXPECT_NEAR(e[0].dT_at_30_K, k.dT_K, 10.0) << k.log;
    EXPECT_NEAR(e[0].forecast_error, 0.0, 0.03) << k.log;
  }
}

// Friction steps from 0.1 to 0.3 at stroke 6: by 30 % of stroke 7 the estimate is within 0.03
// of 0.3, and before the step within 0.03 of 0.1.
TEST(EstimatorValidationLong, CampaignStepIsFoundWithinOneStroke) {
  const std::vector<StrokeEstimate> e = Estimates("campaign-mu0.1-to-0.3-at-6.csv");
  ASSERT_EQ(e.size(), 10u);
  for (const StrokeEstimate& s : e) {
    std::printf("stroke %2d: mu at 30 %% %.3f +- %.3f, at the end %.3f +- %.3f; dT %+.1f K\n",
                static_cast<int>(s.stroke), s.mu_at_30, s.mu_sigma_at_30, s.mu_at_end,
                s.mu_sigma_at_end, s.dT_at_30_K);
  }
  for (std::size_t i = 1; i < 5; ++i)
    EXPECT_NEAR(e[i].mu_at_30, 0.1, 0.03) << "stroke " << e[i].stroke;
  for (std::size_t i = 6; i < 10; ++i)
    EXPECT_NEAR(e[i].mu_at_30, 0.3, 0.03) << "stroke " << e[i].stroke;
}

}  // namespace
}  // namespace forgetwin::replay
