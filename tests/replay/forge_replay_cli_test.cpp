// forge-replay end to end (label integration): exit status 0 / 1 with --max-error, 2 naming the
// file, line and column of a bad CSV; the four outputs written; report.svg well-formed XML with
// an <svg> root (checked with python3's xml.etree, the standard library's parser).
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kSource = FORGETWIN_SOURCE_DIR;
const fs::path kLog673 = kSource / "tests/data/press-logs/axial-7075-673K-2.54mm_s.csv";
const fs::path kCalibrated = kSource / "cases/axial-673K-2.54mm_s-calibrated.toml";
const fs::path kTable1 = kSource / "cases/axial-673K-2.54mm_s-table1.toml";

struct Outcome {
  int status = -1;
  std::string output;  // stdout and stderr
};

fs::path Scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(FORGETWIN_BINARY_DIR) / "tests/replay/scratch" /
                       (std::string(info->test_suite_name()) + "." + info->name());
  fs::create_directories(dir);
  return dir;
}

Outcome Execute(const std::string& command) {
  const fs::path out = Scratch() / "output.txt";
  const int raw = std::system((command + " > '" + out.string() + "' 2>&1").c_str());
  Outcome r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(out);
  std::ostringstream s;
  s << in.rdbuf();
  r.output = s.str();
  return r;
}

Outcome Replay(const fs::path& case_path, const fs::path& log, const std::string& extra) {
  return Execute(std::string(FORGE_REPLAY) + " --case '" + case_path.string() + "' --log '" +
                 log.string() + "' --out '" + (Scratch() / "out").string() + "' " + extra);
}

// The exit status when --max-error is met. 10 %: the calibrated case gives about 7 % on this log
// today; the 5 % acceptance itself is asserted in test_forge_replay (ReplayAccuracy).
TEST(ForgeReplayCli, CalibratedCaseMeetsMaxErrorExitsZero) {
  const Outcome r = Replay(kCalibrated, kLog673, "--max-error 10");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("real time"));
  for (const char* name :
       {"predictions.csv", "predictions.lcmlog", "accuracy.json", "report.svg"}) {
    EXPECT_TRUE(fs::exists(Scratch() / "out" / name)) << name;
  }
}

TEST(ForgeReplayCli, Table1CaseMissesFivePercentExitsOne) {
  const Outcome r = Replay(kTable1, kLog673, "--max-error 5");
  EXPECT_EQ(r.status, 1) << r.output;
}

TEST(ForgeReplayCli, BadCsvExitsTwoNamingLineAndColumn) {
  const fs::path bad = Scratch() / "bad.csv";
  std::ofstream(bad) << "time_s,ram_position_mm,load_kN,billet_temperature_C,"
                        "top_die_temperature_C,bottom_die_temperature_C\n"
                        "0.00,-1.0,0.0,400,400,400\n"
                        "0.01,-0.9,abc,400,400,400\n";
  const Outcome r = Replay(kCalibrated, bad, "");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("bad.csv"));
  EXPECT_THAT(r.output, HasSubstr("3"));    // the line
  EXPECT_THAT(r.output, HasSubstr("abc"));  // the value
  std::printf("message: %s", r.output.c_str());
}

TEST(ForgeReplayCli, LogWithoutSamplesExitsTwoSayingSo) {
  const fs::path header_only = Scratch() / "header-only.csv";
  std::ofstream(header_only) << "time_s,ram_position_mm,load_kN,billet_temperature_C,"
                                "top_die_temperature_C,bottom_die_temperature_C\n";
  for (const fs::path& log : {fs::path("/dev/null"), header_only}) {
    const Outcome r = Replay(kCalibrated, log, "");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr(log.string() + ": no samples")) << log;
  }
}

TEST(ForgeReplayCli, EmptyCellsAreMissingValuesAndCounted) {
  // A data-acquisition export: the load left empty in one row, the billet thermocouple in
  // another; the replay runs and says how many cells it read as missing.
  const fs::path daq = Scratch() / "daq.csv";
  std::ofstream(daq) << "time_s,ram_position_mm,load_kN,billet_temperature_C,"
                        "top_die_temperature_C,bottom_die_temperature_C\n"
                        "0.00,-0.10,0.0,400,400,400\n"
                        "0.01,-0.05,,400,400,400\n"
                        "0.02,0.00,0.0,,400,400\n"
                        "0.03,0.03,5.0,400,400,400\n";
  const Outcome r = Replay(kCalibrated, daq, "");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("empty cells read as missing values: 2"));
}

TEST(ForgeReplayCli, ReportSvgIsWellFormedXmlWithSvgRoot) {
  ASSERT_EQ(Replay(kCalibrated, kLog673, "").status, 0);
  if (std::system("python3 -c 'import xml.etree.ElementTree' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3 not available";
  }
  const fs::path svg = Scratch() / "out" / "report.svg";
  const Outcome r = Execute(
      "python3 -c \"import sys, xml.etree.ElementTree as E; "
      "root = E.parse(sys.argv[1]).getroot(); "
      "assert root.tag == '{http://www.w3.org/2000/svg}svg', root.tag; "
      "assert len(root.findall('.//{http://www.w3.org/2000/svg}polyline')) == 4\" '" +
      svg.string() + "'");
  EXPECT_EQ(r.status, 0) << r.output;
}

// --estimate: the estimates in predictions.csv's extra columns, a per-stroke summary in
// accuracy.json and on stdout, and report.svg with the estimator's four curves more (the twin's
// case, its members at 4 across to stay quick).
TEST(ForgeReplayCli, EstimateWritesTheEstimatesToEveryOutput) {
  const Outcome r =
      Replay(kSource / "cases/axial-673K-2.54mm_s-tabulated-implicit.toml",
             kSource / "tests/data/press-logs/synthetic/mu0.20-dT+0K.csv",
             "--estimate --estimator-across 4 --press-capacity 90 --forecast-reduction 45");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("stroke 1 estimate at 30 %: mu "));
  std::ifstream csv(Scratch() / "out" / "predictions.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_THAT(header, HasSubstr(",friction,friction_sigma,temperature_offset_K,"));
  std::ifstream json(Scratch() / "out" / "accuracy.json");
  std::ostringstream text;
  text << json.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("\"friction_at_30_percent\""));
  EXPECT_THAT(text.str(), HasSubstr("\"forecast_at_20_percent_kN\""));
  if (std::system("python3 -c 'import xml.etree.ElementTree' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3 not available";
  }
  const Outcome svg = Execute(
      "python3 -c \"import sys, xml.etree.ElementTree as E; "
      "root = E.parse(sys.argv[1]).getroot(); "
      "n = len(root.findall('.//{http://www.w3.org/2000/svg}polyline')); "
      "assert n == 8, n\" '" +
      (Scratch() / "out" / "report.svg").string() + "'");
  EXPECT_EQ(svg.status, 0) << svg.output;
}

// --estimator-across out of its range exits 2 naming the option.
TEST(ForgeReplayCli, EstimatorAcrossOutOfRangeExitsTwo) {
  const Outcome r = Replay(kCalibrated, kLog673, "--estimate --estimator-across 1");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("--estimator-across"));
}

}  // namespace
