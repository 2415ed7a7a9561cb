// twin/twin_core: the press model in step with the press. A log of two strokes gives each stroke
// the predictions of that stroke alone; sensor noise leaves the predicted load within 1 %; bad
// samples never reach the solver; status and field messages come when they are due; a cycle
// allocates nothing.
#include "twin/twin_core.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/heap_guard.hpp"
#include "tests/twin/twin_test_support.hpp"

namespace forgetwin::twin {
namespace {

using M = lcmt_press_measurement;
using P = lcmt_twin_prediction;
using S = lcmt_twin_status;

std::unique_ptr<TwinCore> MakeCore(const TwinConfig& config = {}) {
  return std::make_unique<TwinCore>(test::TestCase().press, config);
}

std::vector<P> Predictions(TwinCore& core, const std::vector<M>& log) {
  std::vector<P> out;
  for (const M& m : log) {
    if (core.Process(m)) out.push_back(core.prediction());
  }
  return out;
}

// Same bits, NaN included (a NaN residual must be the same NaN).
bool Same(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Every field of a prediction that does not depend on where the stroke sits in the log.
void ExpectSameStrokePrediction(const P& a, const P& b, std::size_t i) {
  EXPECT_EQ(a.sequence + 10'000, b.sequence) << i;
  EXPECT_TRUE(Same(a.predicted_load_N, b.predicted_load_N)) << i;
  EXPECT_TRUE(Same(a.measured_load_N, b.measured_load_N)) << i;
  EXPECT_TRUE(Same(a.load_residual_N, b.load_residual_N)) << i;
  EXPECT_TRUE(Same(a.stroke_m, b.stroke_m)) << i;
  EXPECT_TRUE(Same(a.true_strain, b.true_strain)) << i;
  EXPECT_TRUE(Same(a.mean_plastic_strain, b.mean_plastic_strain)) << i;
  EXPECT_TRUE(Same(a.max_plastic_strain, b.max_plastic_strain)) << i;
  EXPECT_TRUE(Same(a.predicted_billet_temperature_K, b.predicted_billet_temperature_K)) << i;
  EXPECT_TRUE(Same(a.kinetic_to_internal_energy_ratio, b.kinetic_to_internal_energy_ratio)) << i;
  EXPECT_EQ(a.solver_status, b.solver_status) << i;
  EXPECT_TRUE(Same(a.lag_s, b.lag_s)) << i;
  EXPECT_EQ(a.solver_steps, b.solver_steps) << i;
}

// The 673 K log, then the same log again 10 s later (a 4 s pause with the ram up: the input goes
// stale, then the second copy starts with an approach). Each stroke's predictions must equal,
// bit for bit, those of a fresh twin fed that stroke alone; the strokes are numbered 1 and 2.
TEST(TwinCore, TwoStrokesInARowGiveEachTheSinglePredictions) {
  const std::vector<M> one = test::ReadLog(test::kNominalLog);
  std::vector<M> two = one;
  for (M m : one) {
    m.utime += 10'000'000;
    m.sequence += 10'000;
    two.push_back(m);
  }
  const auto single = MakeCore();
  const std::vector<P> alone = Predictions(*single, one);
  const auto twin = MakeCore();
  const std::vector<P> both = Predictions(*twin, two);
  ASSERT_EQ(alone.size(), one.size());
  ASSERT_EQ(both.size(), 2 * one.size());
  for (std::size_t i = 0; i < alone.size(); ++i) {
    ASSERT_EQ(both[i].stroke, alone[i].stroke) << i;
    EXPECT_TRUE(Same(both[i].predicted_load_N, alone[i].predicted_load_N)) << i;
  }
  for (std::size_t i = 0; i < alone.size(); ++i) {
    ExpectSameStrokePrediction(alone[i], both[alone.size() + i], i);
    EXPECT_EQ(both[alone.size() + i].stroke, alone[i].stroke == 0 ? 1 : 2) << i;
    EXPECT_EQ(both[alone.size() + i].utime, alone[i].utime + 10'000'000) << i;
  }
  EXPECT_EQ(twin->counts().stale_events, 1);
  EXPECT_EQ(twin->status().stroke, 2);
}

// A ramp at the log's 2.54 mm/s plus 1 um Gaussian position noise (seed 1) against the same ramp
// without noise: over the forming (stroke 1.5-12.5 mm), every predicted load within 1 % of the
// noise-free one. (Unfiltered, the same noise moves it by up to about 15 %.)
TEST(TwinCore, MicrometreRamNoiseMovesThePredictedLoadByLessThanOnePercent) {
  const double v = test::TestCase().press.max_ram_speed;
  const std::vector<M> clean = test::Ramp(-1.27e-3, v, 12.7e-3, 10'000, 5.6, 0.0);
  const std::vector<M> noisy = test::Ramp(-1.27e-3, v, 12.7e-3, 10'000, 5.6, 1e-6);
  const auto a = MakeCore();
  const auto b = MakeCore();
  double worst = 0;
  int compared = 0;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    ASSERT_TRUE(a->Process(clean[i]));
    ASSERT_TRUE(b->Process(noisy[i]));
    const P& pa = a->prediction();
    const P& pb = b->prediction();
    if (pa.stroke_m < 1.5e-3 || pa.stroke_m > 12.5e-3) continue;
    worst = std::max(worst, std::abs(pb.predicted_load_N / pa.predicted_load_N - 1.0));
    ++compared;
  }
  EXPECT_GT(compared, 400);
  EXPECT_LT(worst, 0.01);
  RecordProperty("worst_relative_load_difference", std::to_string(worst));
}

// The predictions of the faulty log stay on those of the clean log: the faults are rejected or
// dropped, not fed to the model. Within 2 % over the forming (stroke 1.5-12.5 mm), every sample
// of the faulty log that has a twin in the clean one.
TEST(TwinCore, FaultyLogPredictsTheCleanLogsLoads) {
  const auto clean = MakeCore();
  const auto faulty = MakeCore();
  std::vector<P> reference(700);
  double peak = 0;
  for (const P& p : Predictions(*clean, test::ReadLog(test::kNominalLog))) {
    reference[static_cast<std::size_t>(p.utime / 10'000)] = p;
    peak = std::max(peak, p.predicted_load_N);
  }
  double worst = 0;
  for (const P& p : Predictions(*faulty, test::ReadLog(test::kFaultyLog))) {
    EXPECT_NE(p.solver_status, P::SOLVER_FAILED) << p.utime;
    const P& r = reference[static_cast<std::size_t>(p.utime / 10'000)];
    // Forming only: after the ram reverses, the die lets go and the load is about zero.
    if (r.stroke_m < 1.5e-3 || r.predicted_load_N < 0.05 * peak) continue;
    worst = std::max(worst, std::abs(p.predicted_load_N / r.predicted_load_N - 1.0));
  }
  EXPECT_LT(worst, 0.02);
  RecordProperty("worst_relative_load_difference", std::to_string(worst));
}

// When the ram reverses, the top die lets go of the billet (solver/press/press_model.hpp): the
// predicted load falls to about zero within 0.2 s and does not turn into tension: one 10 ms
// sample of the release transient dips to -0.89 kN (1.2 % of the 75 kN peak), then it settles;
// the bilateral die it replaces held -68 kN.
TEST(TwinCore, RetractionLetsThePredictedLoadFallToZeroNotIntoTension) {
  const auto core = MakeCore();
  double peak = 0, lowest = 0, last = 0;
  std::int64_t peak_utime = 0;
  for (const P& p : Predictions(*core, test::ReadLog(test::kNominalLog))) {
    if (p.predicted_load_N > peak) peak = p.predicted_load_N, peak_utime = p.utime;
    lowest = std::min(lowest, p.predicted_load_N);
    if (p.utime > peak_utime + 200'000) last = std::max(last, std::abs(p.predicted_load_N));
  }
  EXPECT_GT(lowest, -2e-2 * peak);
  EXPECT_LT(last, 1e-3 * peak);
}

TEST(TwinCore, RejectedSampleDoesNotTouchTheModel) {
  const auto core = MakeCore();
  const std::vector<M> log = test::ReadLog(test::kNominalLog);
  for (std::size_t i = 0; i < 100; ++i)
    core->Process(log[i]);  // into forming
  ASSERT_EQ(core->phase(), Phase::kForming);
  const double time = core->model().time_s();
  const std::int64_t steps = core->model().steps();
  M glitch = log[100];
  glitch.ram_position_m += 5e-3;
  EXPECT_FALSE(core->Process(glitch));
  EXPECT_FALSE(core->prediction_ready());
  EXPECT_EQ(core->model().time_s(), time);
  EXPECT_EQ(core->model().steps(), steps);
  EXPECT_EQ(core->counts().rejected_glitch, 1);
}

TEST(TwinCore, PredictionEchoesTheMeasurementAndItsResidual) {
  const auto core = MakeCore();
  const std::vector<M> log = test::ReadLog(test::kNominalLog);
  for (std::size_t i = 0; i < 200; ++i)
    core->Process(log[i]);
  const P& p = core->prediction();
  EXPECT_EQ(p.utime, log[199].utime);
  EXPECT_EQ(p.sequence, log[199].sequence);
  EXPECT_EQ(p.stroke, 1);
  EXPECT_EQ(p.measured_load_N, log[199].measured_load_N);
  EXPECT_EQ(p.load_residual_N, p.measured_load_N - p.predicted_load_N);
  EXPECT_GT(p.predicted_load_N, 10e3);
  EXPECT_GT(p.solver_steps, 0);
  EXPECT_EQ(p.lag_s, 0.0);
  EXPECT_NEAR(p.stroke_m, log[199].ram_position_m, 5e-6);  // filtered: within 5 um
  EXPECT_NEAR(p.true_strain, std::log(25.4e-3 / (25.4e-3 - p.stroke_m)), 1e-12);
}

TEST(TwinCore, InvalidLoadGivesAPredictionWithoutResidual) {
  const auto core = MakeCore();
  std::vector<M> log = test::ReadLog(test::kNominalLog);
  log[150].validity = static_cast<std::int16_t>(M::VALID_ALL & ~M::VALID_LOAD);
  for (std::size_t i = 0; i <= 150; ++i)
    core->Process(log[i]);
  EXPECT_TRUE(core->prediction_ready());
  EXPECT_TRUE(std::isnan(core->prediction().measured_load_N));
  EXPECT_TRUE(std::isnan(core->prediction().load_residual_N));
  EXPECT_TRUE(std::isfinite(core->prediction().predicted_load_N));
}

// The 6 s log: a status on each change of state (approach, contact, forming, retraction) and
// every 1 s of press time, the first at the first sample; a field every 0.1 s.
TEST(TwinCore, StatusOnEveryChangeAndOncePerSecondFieldsAtTheirRate) {
  const auto core = MakeCore();
  std::vector<std::int8_t> states;
  std::vector<std::int64_t> times;
  int fields = 0;
  for (const M& m : test::ReadLog(test::kNominalLog)) {
    core->Process(m);
    if (core->field_ready()) ++fields;
    if (!core->status_ready()) continue;
    states.push_back(core->status().state);
    times.push_back(core->status().utime);
  }
  const std::vector<std::int8_t> changes = {S::APPROACH, S::CONTACT, S::FORMING, S::RETRACTION};
  std::vector<std::int8_t> distinct;
  for (const std::int8_t s : states) {
    if (distinct.empty() || distinct.back() != s) distinct.push_back(s);
  }
  EXPECT_EQ(distinct, changes);
  for (std::size_t i = 1; i < times.size(); ++i)
    EXPECT_LE(times[i] - times[i - 1], 1'000'000);
  EXPECT_GE(states.size(), 6u + 3u);  // 6 s of press time plus three changes
  EXPECT_LE(states.size(), 6u + 4u + 1u);
  EXPECT_EQ(fields, 61);  // 0, 0.1, ..., 6.0 s
}

// The status's counts add up (issue 17): over the faulty log and one undecodable message,
// received = accepted + the six rejected counts, and the values dropped from accepted samples
// (the open thermocouple) and those flagged missing (three loads) have fields of their own.
TEST(TwinCore, StatusCountsAddUpWithDroppedValuesApart) {
  const auto core = MakeCore();
  for (const M& m : test::ReadLog(test::kFaultyLog))
    core->Process(m);
  core->ProcessUndecodable(12, "FORGE_PRESS_MEASUREMENT");
  const S& s = core->status();
  EXPECT_EQ(s.received, 588);
  EXPECT_EQ(s.accepted, 582);
  EXPECT_EQ(s.accepted + s.rejected_nan + s.rejected_out_of_range + s.rejected_time_backwards +
                s.rejected_duplicate + s.rejected_glitch + s.rejected_bad_fingerprint,
            s.received);
  EXPECT_EQ(s.rejected_out_of_range, 0);
  EXPECT_EQ(s.dropped_out_of_range, 19);
  EXPECT_EQ(s.dropped_nan, 0);
  EXPECT_EQ(s.missing_values, 3);
}

TEST(TwinCore, StopPublishesAStoppedStatusWithTheReason) {
  const auto core = MakeCore();
  core->Stop("SIGTERM");
  EXPECT_TRUE(core->status_ready());
  EXPECT_EQ(core->status().state, S::STOPPED);
  const std::string text(reinterpret_cast<const char*>(core->status().last_error),
                         static_cast<std::size_t>(core->status().last_error_length));
  EXPECT_EQ(text, "stopped: SIGTERM");
  EXPECT_FALSE(core->Process(test::Sample(0, -1e-3, 0)));
}

TEST(TwinCore, StepBudgetLetsTheModelTrailAndCatchUp) {
  TwinConfig config;
  config.max_steps_per_sample = 10;  // the 100 Hz log needs about 22 per sample
  const auto core = MakeCore(config);
  const std::vector<M> log = test::ReadLog(test::kNominalLog);
  bool behind = false;
  for (std::size_t i = 0; i < 150; ++i) {
    core->Process(log[i]);
    behind = behind || core->prediction().solver_status == P::SOLVER_BEHIND;
  }
  EXPECT_TRUE(behind);
  EXPECT_GT(core->prediction().lag_s, 0.0);
}

TEST(TwinCore, JoiningMidStrokeGivesNoPredictedValuesUntilTheNextApproach) {
  const auto core = MakeCore();
  const std::vector<M> log = test::ReadLog(test::kNominalLog);
  for (std::size_t i = 300; i < 320; ++i)
    ASSERT_TRUE(core->Process(log[i]));
  EXPECT_EQ(core->prediction().solver_status, P::SOLVER_FAILED);
  EXPECT_TRUE(std::isnan(core->prediction().predicted_load_N));
  EXPECT_EQ(core->prediction().stroke, 0);
}

// The nominal log with its clock jumping `jump_us` forward from row `from` on (a DAQ pause).
std::vector<M> JumpedLog(std::size_t from, std::int64_t jump_us) {
  std::vector<M> log = test::ReadLog(test::kNominalLog);
  for (std::size_t i = from; i < log.size(); ++i)
    log[i].utime += jump_us;
  return log;
}

std::string ErrorText(const S& status) {
  return std::string(reinterpret_cast<const char*>(status.last_error),
                     static_cast<std::size_t>(status.last_error_length));
}

// A 100 s forward clock jump at 3.0 s, mid-forming: a dwell. The jump's cycle takes no more solver
// steps than a regular one (it used to step through the 100 s: 8 s of wall time) and allocates
// nothing; its status says STALE and the next one FORMING; the stroke goes on with the loads of
// the log without the jump (this case is isothermal, so the dwell itself changes nothing): the
// ram filter starts afresh after the gap, so for its window (0.2 s) the loads differ by up to
// 5 % (measured 3.8 %), then by less than 0.5 % (0.14 %).
TEST(TwinCore, ForwardClockJumpMidStrokeIsADwellThenTheStrokeResumes) {
  const auto plain = MakeCore();
  const std::vector<P> reference = Predictions(*plain, test::ReadLog(test::kNominalLog));
  const auto core = MakeCore();
  const std::vector<M> log = JumpedLog(300, 100'000'000);
  std::vector<P> out;
  std::int64_t steps_before_jump = 0, steps_regular = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (i == 300) {
      forgetwin::test::HeapGuard guard("TwinCore::Process over a dwell");
      ASSERT_TRUE(core->Process(log[i]));
    } else {
      ASSERT_TRUE(core->Process(log[i])) << i;
    }
    out.push_back(core->prediction());
    if (i == 299) steps_regular = out[299].solver_steps - out[298].solver_steps;
    if (i == 299) steps_before_jump = core->prediction().solver_steps;
    if (i == 300) {
      EXPECT_LE(core->prediction().solver_steps - steps_before_jump, steps_regular + 1);
      ASSERT_TRUE(core->status_ready());
      EXPECT_EQ(core->status().state, S::STALE);
      EXPECT_NE(ErrorText(core->status()).find("held as a dwell, stroke 1 resumes"),
                std::string::npos)
          << ErrorText(core->status());
    }
    if (i == 301) {
      ASSERT_TRUE(core->status_ready());
      EXPECT_EQ(core->status().state, S::FORMING);
    }
  }
  ASSERT_EQ(out.size(), reference.size());
  double peak = 0, first = 0, settled = 0;  // worst relative differences, 1
  for (const P& p : reference)
    peak = std::max(peak, p.predicted_load_N);
  for (std::size_t i = 300; i < out.size(); ++i) {
    EXPECT_EQ(out[i].stroke, 1) << i;
    EXPECT_EQ(out[i].solver_status, reference[i].solver_status) << i;
    if (reference[i].predicted_load_N < 0.05 * peak) continue;  // released in the retraction
    const double d = std::abs(out[i].predicted_load_N / reference[i].predicted_load_N - 1.0);
    (i < 330 ? first : settled) = std::max(i < 330 ? first : settled, d);
  }
  std::printf("after the jump: worst %.4f %% in the first 0.3 s, %.4f %% after\n", 100 * first,
              100 * settled);
  EXPECT_LT(first, 0.05);
  EXPECT_LT(settled, 0.005);
  EXPECT_EQ(core->counts().stale_events, 1);
}

// A day-long jump mid-stroke is beyond a plausible dwell (max_dwell_s): the stroke is abandoned
// at no cost (no solver step), with no predicted values until the next approach; the next stroke
// (the log again, 10 s later) predicts what a fresh twin predicts for it alone, bit for bit.
TEST(TwinCore, GapBeyondAPlausibleDwellAbandonsTheStrokeUntilTheNextApproach) {
  constexpr std::int64_t kDay_us = 86'400'000'000;
  std::vector<M> log = JumpedLog(300, kDay_us);
  const std::vector<M> one = test::ReadLog(test::kNominalLog);
  for (M m : one) {
    m.utime += kDay_us + 10'000'000;
    m.sequence += 10'000;
    log.push_back(m);
  }
  const auto single = MakeCore();
  const std::vector<P> alone = Predictions(*single, one);
  const auto core = MakeCore();
  std::vector<P> second;
  std::int64_t steps_before = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    ASSERT_TRUE(core->Process(log[i])) << i;
    const P& p = core->prediction();
    if (i == 299) steps_before = p.solver_steps;
    if (i == 300) {
      EXPECT_EQ(p.solver_steps, steps_before);
      EXPECT_NE(ErrorText(core->status()).find("beyond a plausible dwell"), std::string::npos)
          << ErrorText(core->status());
    }
    if (i >= 300 && i < one.size()) {
      EXPECT_EQ(p.solver_status, P::SOLVER_FAILED) << i;
      EXPECT_TRUE(std::isnan(p.predicted_load_N)) << i;
    }
    if (i >= one.size()) second.push_back(p);
  }
  ASSERT_EQ(second.size(), alone.size());
  for (std::size_t i = 0; i < alone.size(); ++i)
    ExpectSameStrokePrediction(alone[i], second[i], i);
  EXPECT_EQ(core->status().stroke, 2);
}

// A gap after which the ram stands 1 mm further than it could have gone in one sample interval
// at the glitch rate limit: what happened to the billet in between is unknown, so the stroke is
// abandoned rather than squeezed 1 mm in 10 ms.
TEST(TwinCore, RamThatMovedDuringAGapAbandonsTheStroke) {
  std::vector<M> log = JumpedLog(300, 1'000'000);
  for (std::size_t i = 300; i < log.size(); ++i)
    log[i].ram_position_m += 1e-3;
  const auto core = MakeCore();
  for (std::size_t i = 0; i <= 300; ++i)
    ASSERT_TRUE(core->Process(log[i])) << i;
  EXPECT_EQ(core->prediction().solver_status, P::SOLVER_FAILED);
  EXPECT_NE(ErrorText(core->status()).find("the ram moved"), std::string::npos)
      << ErrorText(core->status());
}

TEST(TwinCore, NonAxisymmetricCaseIsRejected) {
  auto press = test::TestCase().press;
  press.billet.model = solver::BilletModel::kFull3D;
  EXPECT_THROW(TwinCore{press}, std::invalid_argument);
}

// After the first stroke has started (set-up done), processing the rest of the faulty log
// (rejections, dropped values, dropout, fields, statuses included) allocates nothing.
TEST(TwinCore, ProcessingAllocatesNothing) {
  const auto core = MakeCore();
  const std::vector<M> log = test::ReadLog(test::kFaultyLog);
  for (std::size_t i = 0; i < 60; ++i)
    core->Process(log[i]);
  forgetwin::test::HeapGuard guard("TwinCore::Process over the faulty log");
  for (std::size_t i = 60; i < log.size(); ++i)
    core->Process(log[i]);
  core->ProcessUndecodable(12, "FORGE_PRESS_MEASUREMENT");
  core->Stop("test");
}

// The twin on the implicit quasi-static model with heat on (issue 12; the main job's case at 6
// across to stay quick under the sanitizers): after set-up, processing the faulty log allocates
// nothing, two twins give the same bytes, and the solver never fails.
TEST(TwinCore, ImplicitModelProcessesTheLogWithoutAllocatingAndRepeats) {
  sim::Case c =
      sim::ReadCase(test::kSourceDir / "cases/axial-673K-2.54mm_s-tabulated-implicit.toml");
  c.press.billet.particles_across_radius = 6;
  const std::vector<M> log = test::ReadLog(test::kFaultyLog);
  auto run = [&](bool guarded) {
    TwinCore core(c.press);
    std::vector<P> out;
    out.reserve(log.size());
    for (std::size_t i = 0; i < 60; ++i) {
      if (core.Process(log[i])) out.push_back(core.prediction());
    }
    forgetwin::test::HeapGuard guard("TwinCore::Process on the implicit model");
    if (!guarded) guard.Release();
    for (std::size_t i = 60; i < log.size(); ++i) {
      if (core.Process(log[i])) out.push_back(core.prediction());
    }
    return out;
  };
  const auto a = run(true), b = run(false);
  ASSERT_EQ(a.size(), b.size());
  int forming = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(Same(a[i].predicted_load_N, b[i].predicted_load_N)) << i;
    EXPECT_NE(a[i].solver_status, P::SOLVER_FAILED) << i;
    if (a[i].predicted_load_N > 1e4) ++forming;
  }
  EXPECT_GT(forming, 300);  // the stroke was predicted, not skipped
}

}  // namespace
}  // namespace forgetwin::twin
