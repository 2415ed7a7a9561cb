// Flow-law calibration (replay/calibrate): the flow-curve CSV reader, the fits on synthetic data
// from known constants, the fits of the shared 7075 curves against the project's acceptance
// figures, the TOML material block, and the forge-calibrate program's exit status.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "replay/calibrate/fit.hpp"
#include "replay/calibrate/flow_curves.hpp"
#include "solver/sim/material_toml.hpp"

namespace forgetwin::replay {
namespace {

// The material block reader and writer live with the case reader (solver/sim).
using sim::FlowLawToml;
using sim::ParseFlowLawToml;
using sim::MaterialTomlError;
using sim::ReadFlowLawToml;

namespace fs = std::filesystem;

const fs::path kSource = FORGETWIN_SOURCE_DIR;
const fs::path kCurves = kSource / "tests/data/flow-curves/as-cast-7075-hot-compression.csv";

fs::path TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(::testing::TempDir()) / (std::string("calibrate_") + info->name());
  fs::create_directories(dir);
  return dir;
}

fs::path WriteFile(const std::string& name, const std::string& text) {
  const fs::path path = TempDir() / name;
  std::ofstream(path) << text;
  return path;
}

// The message of the FlowCurveError that reading `text` throws ("" if none).
std::string CsvError(const std::string& text) {
  try {
    ReadFlowCurves(WriteFile("bad.csv", text));
  } catch (const FlowCurveError& e) {
    return e.what();
  }
  return "";
}

const std::string kHeader = "temperature_K,strain_rate_per_s,true_strain,true_stress_MPa\n";

// ---------------------------------------------------------------------------------------------
// CSV reader.

TEST(FlowCurves, ReadsTheSharedFileAs13CurvesOf100Points) {
  const std::vector<FlowCurve> curves = ReadFlowCurves(kCurves);
  ASSERT_EQ(curves.size(), 13u);
  for (const FlowCurve& c : curves) {
    EXPECT_EQ(c.true_strain.size(), 100u);
    EXPECT_EQ(c.true_stress_Pa.size(), 100u);
  }
  // Rows 2 and 1103 of the file (first and 673 K / 0.1 1/s curves), stress converted to Pa.
  EXPECT_EQ(curves[0].temperature_K, 573.0);
  EXPECT_EQ(curves[0].strain_rate_per_s, 0.01);
  EXPECT_EQ(curves[0].first_line, 2u);
  EXPECT_EQ(curves[8].temperature_K, 673.0);
  EXPECT_EQ(curves[8].strain_rate_per_s, 0.1);
  EXPECT_DOUBLE_EQ(curves[8].true_strain[10], 0.09170);
  EXPECT_DOUBLE_EQ(curves[8].true_stress_Pa[10], 68.366e6);
}

TEST(FlowCurves, NonNumberNamesFileLineColumnValueAndExpectation) {
  const std::string message = CsvError(kHeader + "573,0.01,0.0,0.0\n573, 0.01x,0.01,24.1\n");
  EXPECT_NE(message.find("bad.csv:3:6:"), std::string::npos) << message;
  EXPECT_NE(message.find("column 2 (strain_rate_per_s)"), std::string::npos) << message;
  EXPECT_NE(message.find("'0.01x' is not a number"), std::string::npos) << message;
  EXPECT_NE(message.find("expected a strain rate > 0 in 1/s"), std::string::npos) << message;
}

TEST(FlowCurves, RejectsWrongHeader) {
  const std::string message = CsvError("temperature_K,rate,true_strain,true_stress_MPa\n");
  EXPECT_NE(message.find("bad.csv:1:15: header column 2 is 'rate'; expected "
                         "'strain_rate_per_s'"),
            std::string::npos)
      << message;
}

TEST(FlowCurves, RejectsWrongColumnCount) {
  const std::string message = CsvError(kHeader + "573,0.01,0.0\n");
  EXPECT_NE(message.find("bad.csv:2:13: row has 3 columns; expected 4"), std::string::npos)
      << message;
}

TEST(FlowCurves, RejectsOutOfRangeAndNonFiniteValues) {
  EXPECT_NE(CsvError(kHeader + "573,-0.01,0.0,0.0\n").find("bad.csv:2:5: column 2"),
            std::string::npos);
  EXPECT_NE(CsvError(kHeader + "573,0.01,0.0,-3\n").find("'-3' is out of range"),
            std::string::npos);
  EXPECT_NE(CsvError(kHeader + "nan,0.01,0.0,1\n").find("'nan' is not finite"), std::string::npos);
  EXPECT_NE(CsvError(kHeader + "573,0.01,,1\n")
                .find("bad.csv:2:10: column 3 (true_strain): "
                      "'' is empty"),
            std::string::npos);
}

TEST(FlowCurves, RejectsStrainThatDoesNotIncrease) {
  const std::string message = CsvError(kHeader + "573,0.01,0.1,10\n573,0.01,0.1,11\n");
  EXPECT_NE(message.find("bad.csv:3:10: column 3 (true_strain): '0.1' does not exceed"),
            std::string::npos)
      << message;
}

TEST(FlowCurves, RejectsCurveWhosePointsAreNotConsecutive) {
  const std::string message =
      CsvError(kHeader + "573,0.01,0.1,10\n623,0.01,0.1,8\n573,0.01,0.2,11\n");
  EXPECT_NE(message.find("bad.csv:4:1: the curve at 573 K, 0.01 1/s started at line 2"),
            std::string::npos)
      << message;
}

TEST(FlowCurves, SkipsCommentsAndBlankLinesAndRejectsEmptyOrMissingFile) {
  EXPECT_EQ(ReadFlowCurves(WriteFile("ok.csv", "# note\n" + kHeader + "\n573,1,0.1,5\n")).size(),
            1u);
  EXPECT_NE(CsvError(kHeader).find("bad.csv:1:1: no data rows"), std::string::npos);
  EXPECT_THROW(ReadFlowCurves(TempDir() / "missing.csv"), FlowCurveError);
}

// ---------------------------------------------------------------------------------------------
// Fits of synthetic data: curves at the 13 (T, rate) pairs of the shared file, 47 strains from
// 0.02 to 0.94, generated from known constants. The fit must reproduce every stress to 1e-6
// relative (the constants themselves are not unique: alpha and n trade off in the sinh law).
std::vector<FlowCurve> SyntheticCurves(const solver::FlowLaw<double>& law) {
  std::vector<FlowCurve> curves;
  for (const FlowCurve& real : ReadFlowCurves(kCurves)) {
    FlowCurve c{real.temperature_K, real.strain_rate_per_s, {}, {}, 0};
    for (int i = 0; i < 47; ++i) {
      const double eps = 0.02 + 0.02 * i;
      c.true_strain.push_back(eps);
      c.true_stress_Pa.push_back(solver::Evaluate(law, eps, c.strain_rate_per_s, c.temperature_K));
    }
    curves.push_back(c);
  }
  return curves;
}

double MaxRelativeError(const FitResult& fit) {
  double worst = 0.0;
  for (const CurveError& e : fit.curves)
    worst = std::max(worst, e.max_abs_rel_error);
  return worst;
}

TEST(Fit, RecoversSyntheticZenerHollomon) {
  solver::ZenerHollomonParams<double> p;
  // Strain-compensated constants of the order published for 7075 (alpha 0.012 1/MPa, n 5,
  // Q 150 kJ/mol, ln A 25), with a softening trend in strain and an onset strain of 0.03.
  p.alpha_per_Pa = {1.2e-8, 4.0e-9, -2.0e-9, 1.0e-9, 0.0, 0.0};
  p.n = {5.0, -1.0, 0.5, 0.0, 0.0, 0.0};
  p.activation_energy_J_per_mol = {150.0e3, -20.0e3, 10.0e3, 0.0, 0.0, 0.0};
  p.ln_A = {25.0, -3.0, 1.5, 0.0, 0.0, 0.0};
  p.polynomial_strain_max = 1.0;
  p.onset_strain = 0.03;
  FitOptions options;
  options.objective = Objective::kSquares;
  const FitResult fit = FitFlowLaw(LawKind::kZenerHollomon, SyntheticCurves(p), options);
  EXPECT_LT(MaxRelativeError(fit), 1.0e-6);
}

TEST(Fit, RecoversSyntheticHenselSpittel) {
  solver::HenselSpittelParams<double> p;
  p.A = 450.0e6;
  p.m1 = -0.0035;
  p.m2 = 0.12;
  p.m3 = 0.09;
  p.m4 = -0.004;
  p.m5 = -0.0008;
  p.m7 = -0.15;
  p.m8 = 0.0002;
  p.m9 = 0.05;
  const FitResult fit = FitFlowLaw(LawKind::kHenselSpittel, SyntheticCurves(p), FitOptions{});
  EXPECT_LT(MaxRelativeError(fit), 1.0e-6);
}

TEST(Fit, RecoversSyntheticJohnsonCookWithReferenceAtCoolestAndSlowestCurve) {
  solver::JohnsonCookParams<double> p;
  p.A = 150.0e6;
  p.B = 60.0e6;
  p.n = 0.4;
  p.C = 0.12;
  p.m = 0.8;
  p.reference_rate = 0.01;          // the slowest synthetic curve, as the fit holds it
  p.reference_temperature = 573.0;  // the coolest synthetic curve, as the fit holds it
  p.melt_temperature = 860.0;
  const FitResult fit = FitFlowLaw(LawKind::kJohnsonCook, SyntheticCurves(p), FitOptions{});
  EXPECT_LT(MaxRelativeError(fit), 1.0e-6);
}

TEST(Fit, RejectsCurvesThatCannotDetermineTheLaw) {
  std::vector<FlowCurve> one = ReadFlowCurves(kCurves);
  one.resize(1);
  EXPECT_THROW(FitFlowLaw(LawKind::kHenselSpittel, one, FitOptions{}), std::invalid_argument);
  EXPECT_THROW(ParseLawName("norton-hoff"), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// The shared 7075 curves. Acceptance (project issue): "the per-curve mean absolute error for each
// law is reported; the best law is within 5 % on every 673 K curve and within 8 % over all 13
// curves" -- read as: each 673 K curve's mean |relative error| < 5 % and the mean over all
// points of the 13 curves < 8 %. The achieved figures are asserted too, to 0.05 percentage
// points, so that a change in the fit shows up here.
struct Expected {
  double temperature_K;
  double rate_per_s;
  double mean_percent;  // mean |sigma_model/sigma_measured - 1|, %, strain >= 0.02
};

void ExpectFigures(const FitResult& fit, const std::vector<Expected>& expected,
                   double overall_percent) {
  ASSERT_EQ(fit.curves.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(fit.curves[i].temperature_K, expected[i].temperature_K);
    EXPECT_EQ(fit.curves[i].strain_rate_per_s, expected[i].rate_per_s);
    EXPECT_NEAR(100.0 * fit.curves[i].mean_abs_rel_error, expected[i].mean_percent, 0.05)
        << expected[i].temperature_K << " K, " << expected[i].rate_per_s << " 1/s";
  }
  EXPECT_NEAR(100.0 * fit.mean_abs_rel_error, overall_percent, 0.05);
}

const std::vector<Expected> kHenselSpittelFigures = {
    {573, 0.01, 2.87},  {573, 0.1, 11.18}, {573, 1, 6.67},    {573, 10, 8.13},  {623, 0.01, 13.50},
    {623, 0.1, 10.96},  {623, 10, 4.00},   {673, 0.01, 2.71}, {673, 0.1, 3.96}, {673, 1, 3.14},
    {723, 0.01, 16.59}, {723, 0.1, 8.51},  {723, 10, 3.70}};
const std::vector<Expected> kZenerHollomonFigures = {
    {573, 0.01, 5.39}, {573, 0.1, 13.88}, {573, 1, 7.44},    {573, 10, 5.50},  {623, 0.01, 15.16},
    {623, 0.1, 6.54},  {623, 10, 6.08},   {673, 0.01, 2.50}, {673, 0.1, 7.02}, {673, 1, 2.59},
    {723, 0.01, 4.16}, {723, 0.1, 10.34}, {723, 10, 2.55}};
const std::vector<Expected> kJohnsonCookFigures = {
    {573, 0.01, 14.42}, {573, 0.1, 10.94}, {573, 1, 4.68},    {573, 10, 23.68}, {623, 0.01, 2.69},
    {623, 0.1, 13.66},  {623, 10, 5.35},   {673, 0.01, 2.78}, {673, 0.1, 7.89}, {673, 1, 2.51},
    {723, 0.01, 19.89}, {723, 0.1, 6.38},  {723, 10, 11.07}};

TEST(CalibrationOf7075, HenselSpittelMeetsTheAcceptanceFigures) {
  const FitResult fit = FitFlowLaw(LawKind::kHenselSpittel, ReadFlowCurves(kCurves), FitOptions{});
  for (const CurveError& e : fit.curves) {
    if (e.temperature_K == 673.0) {
      EXPECT_LT(e.mean_abs_rel_error, 0.05) << e.strain_rate_per_s << " 1/s";
    }
  }
  EXPECT_LT(fit.mean_abs_rel_error, 0.08);
  ExpectFigures(fit, kHenselSpittelFigures, 7.38);
}

// The default objective (sum of |r_i|, by reweighting) lowers the figure that is reported, the
// mean |r_i|, below what plain least squares gives.
TEST(CalibrationOf7075, AbsoluteObjectiveLowersTheReportedMeanError) {
  const std::vector<FlowCurve> curves = ReadFlowCurves(kCurves);
  FitOptions squares;
  squares.objective = Objective::kSquares;
  const FitResult l2 = FitFlowLaw(LawKind::kHenselSpittel, curves, squares);
  const FitResult l1 = FitFlowLaw(LawKind::kHenselSpittel, curves, FitOptions{});
  EXPECT_LT(l1.mean_abs_rel_error, l2.mean_abs_rel_error);
}

// Zener-Hollomon has the lowest mean over all points but misses 5 % on 673 K, 0.1 1/s: at a fixed
// strain it sees (T, rate) only through Z, and the 673 K curves' stress rises faster than a
// power of the rate between 0.1 and 1 1/s while the sinh law can only rise slower.
TEST(CalibrationOf7075, ZenerHollomonFigures) {
  const FitResult fit = FitFlowLaw(LawKind::kZenerHollomon, ReadFlowCurves(kCurves), FitOptions{});
  ExpectFigures(fit, kZenerHollomonFigures, 6.86);
}

// Johnson-Cook separates strain, rate and temperature and cannot soften: the poorest of the three.
TEST(CalibrationOf7075, JohnsonCookFigures) {
  const FitResult fit = FitFlowLaw(LawKind::kJohnsonCook, ReadFlowCurves(kCurves), FitOptions{});
  ExpectFigures(fit, kJohnsonCookFigures, 9.69);
}

// The committed material files (cases/materials/, written by forge-calibrate) give the same
// per-curve figures as a fresh fit, to 0.05 percentage points.
TEST(CalibrationOf7075, CommittedMaterialFilesReproduceTheFigures) {
  const std::vector<FlowCurve> curves = ReadFlowCurves(kCurves);
  const std::vector<std::pair<std::string, const std::vector<Expected>*>> files = {
      {"johnson-cook", &kJohnsonCookFigures},
      {"hensel-spittel", &kHenselSpittelFigures},
      {"zener-hollomon", &kZenerHollomonFigures}};
  for (const auto& [law, expected] : files) {
    const fs::path path = kSource / "cases/materials" / ("7075-as-cast-" + law + ".toml");
    const std::vector<CurveError> errors = CurveErrors(ReadFlowLawToml(path), curves, 0.02);
    ASSERT_EQ(errors.size(), expected->size());
    for (std::size_t i = 0; i < errors.size(); ++i) {
      EXPECT_NEAR(100.0 * errors[i].mean_abs_rel_error, (*expected)[i].mean_percent, 0.05)
          << path << " curve " << i;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// TOML material block.

// Stresses of a law and of the law read back from its TOML, at a few states: equal to 1e-14
// relative (17 significant digits written; MPa <-> Pa scaling costs an ulp or two).
void ExpectRoundTrip(const solver::FlowLaw<double>& law) {
  const solver::FlowLaw<double> back = ParseFlowLawToml(FlowLawToml(law, "header"), "mem.toml");
  ASSERT_EQ(back.index(), law.index());
  for (double eps : {0.05, 0.3, 0.8}) {
    for (double rate : {0.01, 1.0, 30.0}) {
      const double a = solver::Evaluate(law, eps, rate, 673.0);
      EXPECT_NEAR(solver::Evaluate(back, eps, rate, 673.0) / a, 1.0, 1.0e-14);
    }
  }
}

TEST(MaterialToml, EachLawRoundTrips) {
  const std::vector<FlowCurve> curves = ReadFlowCurves(kCurves);
  ExpectRoundTrip(solver::SeedTable1JohnsonCook<double>());
  ExpectRoundTrip(FitFlowLaw(LawKind::kHenselSpittel, curves, FitOptions{}).law);
  solver::ZenerHollomonParams<double> zh;
  zh.alpha_per_Pa = {1.2e-8, 4.0e-9, -2.0e-9, 1.0e-9, 1.0e-10, -1.0e-11};
  zh.n = {5.0, -1.0, 0.5, 0.1, 0.01, 0.001};
  zh.activation_energy_J_per_mol = {150.0e3, -20.0e3, 10.0e3, 1.0, 2.0, 3.0};
  zh.ln_A = {25.0, -3.0, 1.5, 0.1, 0.2, 0.3};
  zh.onset_strain = 0.03;
  ExpectRoundTrip(zh);
}

std::string TomlError(const std::string& body) {
  try {
    ParseFlowLawToml("[material.flow_law]\n" + body, "case.toml");
  } catch (const MaterialTomlError& e) {
    return e.what();
  }
  return "";
}

const std::string kJohnsonCookBody =
    "law = \"johnson-cook\"\nA_MPa = 420.0\nB_MPa = 465.0\nn = 0.5088\nC = 0.862\nm = 0.081\n"
    "reference_rate_per_s = 0.1\nreference_temperature_K = 298.15\n";

TEST(MaterialToml, MissingKeyIsNamed) {
  EXPECT_EQ(TomlError(kJohnsonCookBody),
            "case.toml: [material.flow_law] has no key 'melt_temperature_K'; expected a "
            "temperature in K above reference_temperature_K");
}

TEST(MaterialToml, UnknownKeyIsRejectedWithItsLine) {
  const std::string message =
      TomlError(kJohnsonCookBody + "melt_temperature_K = 914.15\nD4 = 1.0\n");
  EXPECT_NE(message.find("case.toml:11:1: [material.flow_law] key 'D4' is not a parameter"),
            std::string::npos)
      << message;
}

TEST(MaterialToml, BadValueAndUnknownLawAreNamed) {
  EXPECT_NE(TomlError(kJohnsonCookBody + "melt_temperature_K = \"hot\"\n")
                .find("case.toml:10:22: [material.flow_law] key 'melt_temperature_K' = 'hot'; "
                      "expected a temperature in K"),
            std::string::npos);
  EXPECT_NE(TomlError(kJohnsonCookBody + "melt_temperature_K = 200.0\n")
                .find("expected a temperature above reference_temperature_K"),
            std::string::npos);
  EXPECT_NE(TomlError("law = \"norton\"\n")
                .find("case.toml:2:7: [material.flow_law] law = "
                      "norton; expected \"johnson-cook\""),
            std::string::npos)
      << TomlError("law = \"norton\"\n");
}

// ---------------------------------------------------------------------------------------------
// The program: bad input exits with status 2 and a message naming line and column.
int RunCalibrate(const std::string& arguments, const fs::path& stderr_file) {
  const std::string command =
      std::string(FORGE_CALIBRATE) + " " + arguments + " >/dev/null 2>" + stderr_file.string();
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ForgeCalibrate, BadCsvExitsWithStatus2AndNamesLineAndColumn) {
  const fs::path bad = WriteFile("bad.csv", kHeader + "573,0.01,zero,1\n");
  const fs::path err = TempDir() / "stderr.txt";
  EXPECT_EQ(RunCalibrate("--curves " + bad.string() + " --law hensel-spittel --out " +
                             (TempDir() / "out.toml").string(),
                         err),
            2);
  std::ostringstream text;
  text << std::ifstream(err).rdbuf();
  EXPECT_NE(text.str().find("bad.csv:2:10: column 3 (true_strain): 'zero' is not a number"),
            std::string::npos)
      << text.str();
  EXPECT_FALSE(fs::exists(TempDir() / "out.toml"));
}

TEST(ForgeCalibrate, WritesTomlAndJsonReport) {
  const fs::path out = TempDir() / "hs.toml";
  const fs::path report = TempDir() / "hs.json";
  ASSERT_EQ(RunCalibrate("--curves " + kCurves.string() + " --law hensel-spittel --out " +
                             out.string() + " --report " + report.string(),
                         TempDir() / "stderr.txt"),
            0);
  EXPECT_EQ(ReadFlowLawToml(out).index(), 1u);  // HenselSpittelParams
  std::ostringstream json;
  json << std::ifstream(report).rdbuf();
  EXPECT_NE(json.str().find("\"mean_abs_rel_error_percent\""), std::string::npos);
  EXPECT_NE(json.str().find("\"temperature_K\": 723.0"), std::string::npos);
}

}  // namespace
}  // namespace forgetwin::replay
