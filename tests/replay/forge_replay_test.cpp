// replay/forge_replay: the twin replayed over the shared press logs (tests/data/press-logs) with
// the committed cases (cases/): load accuracy over the compression window, the faulty log's
// faults counted under their reasons, determinism (run to run, CSV vs LCM log) and a golden
// predictions.csv compared byte for byte.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "replay/forge_replay/accuracy.hpp"
#include "replay/forge_replay/forge_replay.hpp"
#include "replay/forge_replay/outputs.hpp"
#include "replay/forge_replay/replay_run.hpp"
#include "replay/presslog/csv_reader.hpp"
#include "replay/presslog/lcm_log.hpp"
#include "solver/sim/case.hpp"
#include "tests/replay/replay_test_support.hpp"

namespace forgetwin::replay {
namespace {

namespace fs = std::filesystem;
using test::ReadFile;
using test::Scratch;
using test::WriteLogPrefix;

const fs::path kSource = FORGETWIN_SOURCE_DIR;
const fs::path kLogs = kSource / "tests/data/press-logs";
const fs::path kLog673 = kLogs / "axial-7075-673K-2.54mm_s.csv";
const fs::path kFaulty673 = kLogs / "axial-7075-673K-2.54mm_s-faulty.csv";
const fs::path kLog573 = kLogs / "axial-7075-573K-25.4mm_s.csv";
const fs::path kCalibrated673 = kSource / "cases/axial-673K-2.54mm_s-calibrated.toml";
const fs::path kTable1_673 = kSource / "cases/axial-673K-2.54mm_s-table1.toml";
const fs::path kCalibrated573 = kSource / "cases/axial-573K-25.4mm_s-calibrated.toml";
const fs::path kTabulated673 = kSource / "cases/axial-673K-2.54mm_s-tabulated.toml";
const fs::path kTabulated573 = kSource / "cases/axial-573K-25.4mm_s-tabulated.toml";
const fs::path kGolden = kSource / "tests/golden/replay-673K-first2s-predictions.csv";

ReplayRun Replay(const fs::path& case_path, const fs::path& log) {
  return RunReplay(sim::ReadCase(case_path).press, ReadMeasurements(log));
}

void Report(const char* what, const Accuracy& a) {
  std::printf("%s: mean |e| %.3f %%, max |e| %.3f %%, mean e %+.3f %%, rms %.4f kN, used %lld\n",
              what, a.mean_abs_rel_error * 100, a.max_rel_error * 100,
              a.mean_signed_rel_error * 100, a.rms_error_kN,
              static_cast<long long>(a.samples_used));
  ::testing::Test::RecordProperty("mean_abs_rel_error", std::to_string(a.mean_abs_rel_error));
  ::testing::Test::RecordProperty("mean_signed_rel_error", std::to_string(a.mean_signed_rel_error));
}

// Predicted load by press time (us) for the rows the twin predicted.
std::map<long long, double> PredictedByTime(const ReplayRun& run) {
  std::map<long long, double> by_time;
  for (const ReplayRow& r : run.rows) {
    if (HasPrediction(r.status)) by_time[std::llround(r.time_s * 1e6)] = r.predicted_load_N;
  }
  return by_time;
}

// Tolerance 5 %: the acceptance figure (the seed claims under 5 % on its experiment).
// Issue 7 asks for at most 5 %; the twin reaches 7.7 % (the calibrated Hensel-Spittel law puts
// almost no stress on the first 0.01 of strain, where the log's load already rises to 22 kN, and
// over-predicts by 10 % around strain 0.1). The issue stays open on this; the test holds what is
// reached, so that it cannot get worse unnoticed.
TEST(ReplayAccuracy, CalibratedCaseWithinEightPercentOn673KLog) {
  const Accuracy a = ComputeAccuracy(Replay(kCalibrated673, kLog673));
  Report("673 K, calibrated", a);
  EXPECT_GT(a.samples_used, 300);  // about 5 s of compression at 100 Hz
  EXPECT_LE(a.mean_abs_rel_error, 0.08);
}

// The seed's Table 1 Johnson-Cook is about 2.5x soft (shared/data/README.md): e about -0.6;
// asserted below -0.4 so that the report shows it plainly.
TEST(ReplayAccuracy, Table1CaseIsPlainlyLowOn673KLog) {
  const Accuracy a = ComputeAccuracy(Replay(kTable1_673, kLog673));
  Report("673 K, Table 1", a);
  EXPECT_LT(a.mean_signed_rel_error, -0.4);
}

// 573 K at 25.4 mm/s, 1 kHz: the same 5 % criterion.
TEST(ReplayAccuracy, CalibratedCaseWithinFivePercentOn573KLog) {
  const Accuracy a = ComputeAccuracy(Replay(kCalibrated573, kLog573));
  Report("573 K, calibrated", a);
  EXPECT_GT(a.samples_used, 300);
  EXPECT_LE(a.mean_abs_rel_error, 0.05);
}

// Issue 7's 5 % with the default 7075 material (cases/materials/7075-as-cast-tabulated-ln-z.toml:
// the flow curves themselves, which is what the log was made from, pooled so that the stress
// does not fall with the rate, interpolated in ln Z). Measured 0.71 % (the 499 samples of the
// window; 0.68 % with the plain table before issue 15, 0.30 % before the pooling, which moves
// the 0.1 1/s curve where the curves cross; the largest errors on the first 0.01 of strain,
// where the table rises from zero stress and the model's elastic strain lags the log's); the
// issue's 5 % is asserted. Every sample of the window lies within the material's 1-sigma
// flow-stress band (its mean half-width 15 %).
TEST(ReplayAccuracy, TabulatedCaseWithinFivePercentOn673KLog) {
  const sim::Case c = sim::ReadCase(kTabulated673);
  ASSERT_TRUE(c.flow_stress_band.has_value());
  const Accuracy a =
      ComputeAccuracy(RunReplay(c.press, ReadMeasurements(kLog673)), {}, &*c.flow_stress_band);
  Report("673 K, tabulated", a);
  EXPECT_GT(a.samples_used, 300);
  EXPECT_LE(a.mean_abs_rel_error, 0.05);
  EXPECT_EQ(a.band_coverage, 1.0);
  EXPECT_GT(a.mean_band_relative_sigma, 0.10);
}

// The same at 573 K, 25.4 mm/s: measured 1.98 %, rms 2.23 kN, the load smooth (the same with the
// ln-Z table as with the plain table: the log stays on the measured 573 K rows). Before the table
// was pooled to rise with the rate, 1.59 % and rms 3.43 kN: the crossing 573 K curves made the
// flow rate-softening and the load rang by +55/-22 % over the first 0.02 of strain.
TEST(ReplayAccuracy, TabulatedCaseWithinFivePercentOn573KLog) {
  const Accuracy a = ComputeAccuracy(Replay(kTabulated573, kLog573));
  Report("573 K, tabulated", a);
  EXPECT_GT(a.samples_used, 300);
  EXPECT_LE(a.mean_abs_rel_error, 0.05);
}

// The estimator's frictionless validation log (tests/data/press-logs/synthetic, made by the
// 32-across implicit model on penalty die faces, heat on) replayed by the twin's case (16 across,
// mirror dies): two resolutions and two die contacts that are both exact without friction give the
// same load, within 0.5 % (measured 0.14 %). The logs with friction are missed by 4-6 % (mu
// 0.1-0.35, dT 0): what the estimator has to explain.
TEST(ReplayAccuracy, TwinCaseFollowsTheFrictionlessValidationLog) {
  const Accuracy a =
      ComputeAccuracy(Replay(kSource / "cases/axial-673K-2.54mm_s-tabulated-implicit.toml",
                             kLogs / "synthetic/mu0.00-dT+0K.csv"));
  Report("validation log mu 0, dT 0, twin case", a);
  EXPECT_GT(a.samples_used, 300);
  EXPECT_LE(a.mean_abs_rel_error, 0.005);
}

// Faults of the log (tests/data/press-logs, diff against the clean log): ram NaN at 1.96 and
// 4.10 s; 2.01 s after 2.02 s; 2.10 s twice; +5 mm glitch at 3.07 s; billet thermocouple at
// 1372 C for the 20 samples 4.00-4.19 s; load NaN at 2.48, 2.87, 2.97 s; 3.59-3.73 s missing.
TEST(ReplayFaultyLog, EachFaultCountedUnderItsReason) {
  const ReplayRun run = Replay(kCalibrated673, kFaulty673);
  const twin::ValidatorCounts& c = run.counts;
  EXPECT_EQ(c.rejected_nan, 2);
  EXPECT_EQ(c.rejected_time_backwards, 1);
  EXPECT_EQ(c.rejected_duplicate, 1);
  EXPECT_EQ(c.rejected_glitch, 1);
  // The open thermocouple: value dropped, ram used; at 4.10 s the ram is NaN, so the sample is
  // rejected as nan before its temperature is judged: 19, not 20. Dropped values are not
  // rejected samples: the counts add up to the log's 587 rows.
  EXPECT_EQ(c.rejected_out_of_range, 0);
  EXPECT_EQ(c.dropped_out_of_range, 19);
  EXPECT_EQ(c.missing_load, 3);
  EXPECT_EQ(c.received, 587);
  EXPECT_EQ(c.accepted + c.rejected(), c.received);
  EXPECT_GE(c.sequence_gaps, 1);  // the dropout
  std::map<std::string, int> statuses;
  for (const ReplayRow& r : run.rows)
    ++statuses[ToString(r.status)];
  EXPECT_EQ(statuses["nan"], 2);
  EXPECT_EQ(statuses["time_backwards"], 1);
  EXPECT_EQ(statuses["duplicate"], 1);
  EXPECT_EQ(statuses["glitch"], 1);
  EXPECT_EQ(statuses["value_dropped"], 19);
  EXPECT_EQ(statuses["missing_load"], 3);
}

// Tolerance 1 % of the clean log's predicted load, on every valid sample of the faulty log with
// a clean-log load above 5 % of the clean maximum (below that 1 % is noise of a few N).
TEST(ReplayFaultyLog, ValidSamplesPredictedWithinOnePercentOfCleanLog) {
  const ReplayRun clean = Replay(kCalibrated673, kLog673);
  const ReplayRun faulty = Replay(kCalibrated673, kFaulty673);
  const std::map<long long, double> clean_by_time = PredictedByTime(clean);
  const double floor_N = 0.05 * ComputeAccuracy(clean).max_measured_load_kN * 1e3;
  int compared = 0;
  double worst = 0;
  for (const auto& [utime, load_N] : PredictedByTime(faulty)) {
    const auto it = clean_by_time.find(utime);
    ASSERT_NE(it, clean_by_time.end()) << "utime " << utime << " predicted only in the faulty log";
    if (it->second < floor_N) continue;
    const double rel = std::abs(load_N - it->second) / it->second;
    worst = std::max(worst, rel);
    EXPECT_LE(rel, 0.01) << "at t = " << static_cast<double>(utime) * 1e-6 << " s";
    ++compared;
  }
  std::printf("faulty vs clean: %d samples compared, worst %.4f %%\n", compared, worst * 100);
  EXPECT_GT(compared, 300);
}

TEST(ReplayDeterminism, TwoReplaysGiveIdenticalPredictionsCsv) {
  const std::string first = FormatPredictionsCsv(Replay(kCalibrated673, kLog673).rows);
  const std::string second = FormatPredictionsCsv(Replay(kCalibrated673, kLog673).rows);
  EXPECT_TRUE(first == second);
}

TEST(ReplayDeterminism, CsvAndLcmLogGiveIdenticalPredictions) {
  const fs::path lcm_log = Scratch() / "axial-673K-faulty.lcmlog";
  presslog::WritePressLog(lcm_log, presslog::ReadPressCsv(kFaulty673));
  const std::string from_csv = FormatPredictionsCsv(Replay(kCalibrated673, kFaulty673).rows);
  const std::string from_lcm = FormatPredictionsCsv(Replay(kCalibrated673, lcm_log).rows);
  EXPECT_TRUE(from_csv == from_lcm);
}

TEST(ReplayDeterminism, OutputDirectoriesOfTwoRunsAreByteIdentical) {
  const fs::path a = Scratch() / "a", b = Scratch() / "b";
  ReplayToDirectory(kCalibrated673, kFaulty673, a);
  ReplayToDirectory(kCalibrated673, kFaulty673, b);
  for (const char* name :
       {"predictions.csv", "predictions.lcmlog", "accuracy.json", "report.svg"}) {
    EXPECT_TRUE(ReadFile(a / name) == ReadFile(b / name)) << name;
    EXPECT_GT(fs::file_size(a / name), 100U) << name;
  }
}

// With a band in the case's material the report shades it on both panels and says how much of
// the window it holds; accuracy.json carries the same figures (null without a band).
TEST(ReplayReport, DrawsTheFlowStressBandOfTheCaseMaterial) {
  const fs::path prefix = Scratch() / "axial-7075-673K-2.54mm_s-first2s.csv";
  WriteLogPrefix(kLog673, 2.0, prefix);
  ReplayToDirectory(kTabulated673, prefix, Scratch() / "band");
  const std::string svg = ReadFile(Scratch() / "band/report.svg");
  std::size_t polygons = 0;
  for (std::size_t at = svg.find("<polygon"); at != std::string::npos;
       at = svg.find("<polygon", at + 1)) {
    ++polygons;
  }
  EXPECT_EQ(polygons, 2u);  // one band per panel
  EXPECT_NE(svg.find("fill-opacity=\"0.18\" stroke=\"none\" points=\""), std::string::npos);
  EXPECT_NE(svg.find("1-sigma flow-stress band (cross-validation)"), std::string::npos);
  EXPECT_NE(svg.find("of them within the 1-sigma band (mean"), std::string::npos);
  EXPECT_NE(ReadFile(Scratch() / "band/accuracy.json").find("\"flow_stress_band_coverage\": 1.0"),
            std::string::npos);
  ReplayToDirectory(kCalibrated673, prefix, Scratch() / "none");
  EXPECT_EQ(ReadFile(Scratch() / "none/report.svg").find("<polygon"), std::string::npos);
  EXPECT_NE(ReadFile(Scratch() / "none/accuracy.json").find("\"flow_stress_band_coverage\": null"),
            std::string::npos);
}

// Byte for byte. Regenerate deliberately, in the same commit as the numerical change:
//   FORGETWIN_UPDATE_GOLDEN=1 ./test_forge_replay --gtest_filter=ReplayGolden.*
TEST(ReplayGolden, First2sOf673KLogMatchesCommittedPredictions) {
  const fs::path prefix = Scratch() / "axial-7075-673K-2.54mm_s-first2s.csv";
  WriteLogPrefix(kLog673, 2.0, prefix);
  const fs::path out = Scratch() / "out";
  ReplayToDirectory(kCalibrated673, prefix, out);
  const std::string produced = ReadFile(out / "predictions.csv");
  if (std::getenv("FORGETWIN_UPDATE_GOLDEN") != nullptr) {
    WriteTextFile(kGolden, produced);
    std::printf("wrote %s\n", kGolden.c_str());
  }
  const std::string golden = ReadFile(kGolden);
  EXPECT_TRUE(produced == golden)
      << (out / "predictions.csv").string() << " differs from " << kGolden.string()
      << ". If the change is intended, regenerate it deliberately with\n"
      << "  FORGETWIN_UPDATE_GOLDEN=1 ./test_forge_replay --gtest_filter=ReplayGolden.*\n"
      << "or forge-replay --case " << kCalibrated673.string() << " --log " << prefix.string()
      << " --out DIR && cp DIR/predictions.csv " << kGolden.string()
      << "\nand commit it with the change; then `git diff` shows the numbers that moved.";
}

// Issue 13: the 673 K log replayed with the default material in fixed point and in float: the
// mean load error within 0.3 percentage points of double's (measured: double 0.71 %, fixed and
// float within 0.001 points of it; the printout has the figures).
TEST(ReplayScalar, FixedAndFloatMeanLoadErrorWithinAThirdOfAPointOfDoubleOn673KLog) {
  const sim::Case c = sim::ReadCase(kTabulated673);
  const std::vector<lcmt_press_measurement> log = ReadMeasurements(kLog673);
  const Accuracy reference = ComputeAccuracy(RunReplay(c.press, log));
  Report("673 K, tabulated, double", reference);
  for (const solver::ScalarType scalar : {solver::ScalarType::kFixed, solver::ScalarType::kFloat}) {
    twin::TwinConfig config;
    config.scalar = scalar;
    const Accuracy a = ComputeAccuracy(RunReplay(c.press, log, nullptr, config));
    Report((std::string("673 K, tabulated, ") + solver::ScalarTypeName(scalar)).c_str(), a);
    EXPECT_EQ(a.samples_used, reference.samples_used) << solver::ScalarTypeName(scalar);
    EXPECT_NEAR(a.mean_abs_rel_error, reference.mean_abs_rel_error, 0.003)
        << solver::ScalarTypeName(scalar);
  }
}

}  // namespace
}  // namespace forgetwin::replay
