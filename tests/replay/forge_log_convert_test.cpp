// The forge-log-convert program, run as a user would: its output, its exit status (0 done, 2 bad
// input, 1 output not writable) and its messages.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "replay/presslog/lcm_log.hpp"

namespace forgetwin::presslog {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::filesystem::path kLogDir =
    std::filesystem::path(FORGETWIN_SOURCE_DIR) / "tests/data/press-logs";

std::filesystem::path ScratchDir() {
  const std::filesystem::path dir =
      std::filesystem::path(FORGETWIN_BINARY_DIR) / "tests/replay/scratch";
  std::filesystem::create_directories(dir);
  return dir;
}

struct ProgramRun {
  int status = -1;     // exit status of the program
  std::string output;  // its stdout and stderr
};

// Runs forge-log-convert with `arguments` (already shell-quoted).
ProgramRun Convert(const std::string& arguments) {
  // Appended piecewise: `"'" + std::string(...)` trips GCC 12's -Wrestrict false positive at -O3.
  std::string command = "'";
  command += FORGE_LOG_CONVERT;
  command += "' ";
  command += arguments;
  command += " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ProgramRun run;
  if (pipe == nullptr) return run;
  std::array<char, 512> chunk{};
  while (fgets(chunk.data(), static_cast<int>(chunk.size()), pipe) != nullptr) {
    run.output += chunk.data();
  }
  const int wait_status = pclose(pipe);
  run.status = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
  return run;
}

std::string Quoted(const std::filesystem::path& path) {
  std::string quoted = "'";
  quoted += path.string();
  quoted += "'";
  return quoted;
}

TEST(ForgeLogConvert, ConvertsTheFaultyLogAndSaysHowManySamples) {
  const std::filesystem::path out = ScratchDir() / "convert-faulty.lcmlog";
  const ProgramRun run = Convert(Quoted(kLogDir / "axial-7075-673K-2.54mm_s-faulty.csv") + " " +
                                 Quoted(out) + " --channel PRESS_7");
  EXPECT_EQ(run.status, 0) << run.output;
  EXPECT_THAT(run.output, AllOf(HasSubstr("wrote 587 samples"), HasSubstr("PRESS_7")));
  EXPECT_EQ(ReadPressLog(out, "PRESS_7").size(), 587u);
}

TEST(ForgeLogConvert, MalformedCsvExitsWith2NamingTheLineAndColumn) {
  const std::filesystem::path csv = ScratchDir() / "convert-bad.csv";
  {
    FILE* f = std::fopen(csv.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(
        "time_s,ram_position_mm,load_kN,billet_temperature_C,top_die_temperature_C,"
        "bottom_die_temperature_C\n0.0,-1.0,0.1,400,400,400\n0.01,-0.9,x,400,400,400\n",
        f);
    std::fclose(f);
  }
  const ProgramRun run = Convert(Quoted(csv) + " " + Quoted(ScratchDir() / "convert-bad.lcmlog"));
  EXPECT_EQ(run.status, 2);
  EXPECT_THAT(run.output, AllOf(HasSubstr("convert-bad.csv:3:"), HasSubstr("column 'load_kN'"),
                                HasSubstr("value 'x'")));
}

TEST(ForgeLogConvert, MissingArgumentExitsWith2) {
  const ProgramRun run = Convert(Quoted(kLogDir / "axial-7075-573K-25.4mm_s.csv"));
  EXPECT_EQ(run.status, 2);
  EXPECT_THAT(run.output, HasSubstr("OUT.lcmlog is required"));
}

TEST(ForgeLogConvert, MissingInputFileExitsWith2NamingIt) {
  const ProgramRun run =
      Convert(Quoted(kLogDir / "no-such.csv") + " " + Quoted(ScratchDir() / "x.lcmlog"));
  EXPECT_EQ(run.status, 2);
  EXPECT_THAT(run.output, HasSubstr("no-such.csv: cannot open"));
}

TEST(ForgeLogConvert, UnwritableOutputExitsWith1) {
  const ProgramRun run = Convert(Quoted(kLogDir / "axial-7075-573K-25.4mm_s.csv") + " " +
                                 Quoted(ScratchDir() / "no-such-dir" / "out.lcmlog"));
  EXPECT_EQ(run.status, 1);
  EXPECT_THAT(run.output, HasSubstr("cannot create the LCM log"));
}

}  // namespace
}  // namespace forgetwin::presslog
