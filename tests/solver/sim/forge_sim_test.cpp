// forge-sim end to end (solver/sim/forge_sim_main.cpp): a tiny axisymmetric case (3 particles
// across the radius, 10 % height reduction) writes history.csv and the snapshot series and exits
// 0; a bad case exits 2 naming the key.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "solver/sim/simulation.hpp"

namespace forgetwin::sim {
namespace {

namespace fs = std::filesystem;

const std::string kTinyCase =
    "[billet]\n"
    "model = \"axisymmetric\"\n"
    "radius_mm = 12.7\n"
    "height_mm = 25.4\n"
    "particles_across_radius = 3\n"
    "initial_temperature_C = 400.0\n"
    "[material]\n"
    "density_kg_per_m3 = 2810.0\n"
    "youngs_modulus_GPa = 70.0\n"
    "poisson_ratio = 0.33\n"
    "[material.flow_law]\n"
    "law = \"johnson-cook\"\n"
    "A_MPa = 420.0\nB_MPa = 465.0\nn = 0.5088\nC = 0.862\nm = 0.081\n"
    "reference_rate_per_s = 0.1\nreference_temperature_K = 298.15\nmelt_temperature_K = 914.15\n"
    "[run]\n"
    "ram_speed_mm_per_s = 2.54\n"
    "end_reduction_percent = 10.0\n"
    "output_interval_s = 0.1\n"
    "snapshot_interval_s = 0.5\n";

fs::path TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(::testing::TempDir()) / (std::string("forge_sim_") + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string Read(const fs::path& path) {
  std::ostringstream text;
  text << std::ifstream(path).rdbuf();
  return text.str();
}

// Runs forge-sim with `arguments`, stdout and stderr into files of `dir`; the exit status.
int RunForgeSim(const std::string& arguments, const fs::path& dir) {
  const std::string command = std::string(FORGE_SIM) + " " + arguments + " >" +
                              (dir / "stdout.txt").string() + " 2>" + (dir / "stderr.txt").string();
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::vector<double>> Rows(const std::string& csv, std::string& header) {
  std::istringstream in(csv);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ','))
      row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

TEST(ForgeSim, TinyCaseWritesHistoryAndSnapshotsAndExitsZero) {
  // 1 s of press time: a row at t = 0 and every 0.1 s (11 rows), a snapshot at 0, 0.5 and 1 s.
  // The last row is at the end stroke 2.54 mm and true strain ln(1/0.9), to 1e-9.
  const fs::path dir = TempDir();
  std::ofstream(dir / "tiny.toml") << kTinyCase;
  const fs::path out = dir / "out";
  ASSERT_EQ(RunForgeSim((dir / "tiny.toml").string() + " --out " + out.string(), dir), 0)
      << Read(dir / "stderr.txt");
  std::string header;
  const auto rows = Rows(Read(out / "history.csv"), header);
  EXPECT_EQ(header, kHistoryHeader);
  ASSERT_EQ(rows.size(), 11u);
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 13u);
    for (double v : row)
      EXPECT_TRUE(std::isfinite(v));
  }
  EXPECT_NEAR(rows.back()[0], 1.0, 1e-9);                  // time_s
  EXPECT_NEAR(rows.back()[1], 2.54, 1e-9);                 // stroke_mm
  EXPECT_NEAR(rows.back()[4], std::log(1.0 / 0.9), 1e-9);  // true_strain
  EXPECT_GT(rows.back()[2], 0.0);                          // load_kN, compressive
  EXPECT_NEAR(rows.back()[11], 400.0, 1e-9);               // mean_temperature_C
  const std::string pvd = Read(out / "particles.pvd");
  for (const char* file : {"000000.vtu", "000001.vtu", "000002.vtu"}) {
    EXPECT_NE(pvd.find(std::string("particles/") + file), std::string::npos) << file;
    EXPECT_TRUE(fs::exists(out / "particles" / file)) << file;
  }
  EXPECT_FALSE(fs::exists(out / "particles" / "000003.vtu"));
  const std::string stdout_text = Read(dir / "stdout.txt");
  EXPECT_NE(stdout_text.find("load at 50 % height reduction: not reached"), std::string::npos)
      << stdout_text;
  EXPECT_NE(stdout_text.find("real-time factor"), std::string::npos) << stdout_text;
}

// [solver] scalar = "fixed" and "float" (issue 13): forge-sim runs the same case in the other
// scalar, says which, and writes the same history in SI within 0.5 % of the double run's load
// at every row past the first 0.1 s, and its snapshots.
TEST(ForgeSim, FixedAndFloatScalarsRunTheCaseAndFollowDouble) {
  const fs::path dir = TempDir();
  std::ofstream(dir / "double.toml") << kTinyCase;
  ASSERT_EQ(
      RunForgeSim((dir / "double.toml").string() + " --out " + (dir / "double").string(), dir), 0)
      << Read(dir / "stderr.txt");
  std::string header;
  const auto reference = Rows(Read(dir / "double/history.csv"), header);
  for (const std::string scalar : {"fixed", "float"}) {
    std::ofstream(dir / (scalar + ".toml"))
        << kTinyCase << "[solver]\nscalar = \"" << scalar << "\"\n";
    ASSERT_EQ(
        RunForgeSim((dir / (scalar + ".toml")).string() + " --out " + (dir / scalar).string(), dir),
        0)
        << Read(dir / "stderr.txt");
    EXPECT_NE(Read(dir / "stdout.txt").find("total-lagrangian, " + scalar + ", "),
              std::string::npos)
        << Read(dir / "stdout.txt");
    const auto rows = Rows(Read(dir / scalar / "history.csv"), header);
    ASSERT_EQ(rows.size(), reference.size()) << scalar;
    for (std::size_t r = 1; r < rows.size(); ++r) {
      // time_s: float's clock is the sum of its steps in 24 bits (5e-6 s after 1 s).
      EXPECT_NEAR(rows[r][0], reference[r][0], scalar == "float" ? 1e-5 : 1e-9)
          << scalar << " row " << r;
      EXPECT_NEAR(rows[r][2] / reference[r][2], 1.0, 0.005) << scalar << " row " << r;  // load
    }
    EXPECT_TRUE(fs::exists(dir / scalar / "particles" / "000002.vtu")) << scalar;
  }
}

TEST(ForgeSim, BadCaseExitsTwoNamingTheKeyAndValue) {
  const fs::path dir = TempDir();
  std::string text = kTinyCase;
  text.replace(text.find("radius_mm = 12.7"), 16, "radius_mm = 0.0");
  std::ofstream(dir / "bad.toml") << text;
  EXPECT_EQ(RunForgeSim((dir / "bad.toml").string() + " --out " + (dir / "out").string(), dir), 2);
  EXPECT_NE(Read(dir / "stderr.txt").find("bad.toml:3:13: billet.radius_mm = 0.0; expected"),
            std::string::npos)
      << Read(dir / "stderr.txt");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(ForgeSim, SolverFailureExitsOneWithTheStepStatus) {
  // A Jacobian floor of 0.9999 is crossed by the elastic compression of the first steps: the run
  // stops with kJacobianOutOfRange, the rows up to it on disk.
  const fs::path dir = TempDir();
  std::ofstream(dir / "fail.toml") << kTinyCase << "[solver]\nmin_jacobian = 0.9999\n";
  EXPECT_EQ(RunForgeSim((dir / "fail.toml").string() + " --out " + (dir / "out").string(), dir), 1);
  EXPECT_NE(Read(dir / "stderr.txt").find(std::string("solver failure at t = ")), std::string::npos)
      << Read(dir / "stderr.txt");
  EXPECT_NE(
      Read(dir / "stderr.txt").find(solver::ToString(solver::StepStatus::kJacobianOutOfRange)),
      std::string::npos)
      << Read(dir / "stderr.txt");
  std::string header;
  EXPECT_GE(Rows(Read(dir / "out" / "history.csv"), header).size(), 2u);
}

TEST(ForgeSim, MissingCaseArgumentExitsTwoAndHelpExitsZero) {
  const fs::path dir = TempDir();
  EXPECT_EQ(RunForgeSim("", dir), 2);
  EXPECT_EQ(RunForgeSim("--help", dir), 0);
  EXPECT_NE(Read(dir / "stdout.txt").find("history.csv"), std::string::npos);
}

// The seed's lateral compression (Section 6.2) from its case file: 5313 particles, 30 mm/s, to
// 50 % diameter reduction, without numerical fracture (the largest ratio of current to initial
// nearest-neighbour distance stays below 1.5; it was 1.15) and quasi-static (kinetic energy
// below 1 % of the internal energy at the end), the load-stroke curve in history.csv. About a
// minute in release: label long (README, "Long runs").
TEST(ForgeSimLong, SeedLateralCaseHasNoNumericalFracture) {
  const fs::path dir = TempDir();
  const std::string lateral =
      std::string(FORGETWIN_SOURCE_DIR) + "/cases/lateral-30mm_s-table1.toml";
  ASSERT_EQ(RunForgeSim(lateral + " --out " + (dir / "out").string(), dir), 0)
      << Read(dir / "stderr.txt");
  const std::string out = Read(dir / "stdout.txt");
  EXPECT_NE(out.find("5313 particles"), std::string::npos) << out;
  const auto ratio_at = out.find("nearest-neighbour distance: ");
  ASSERT_NE(ratio_at, std::string::npos) << out;
  const double ratio = std::stod(out.substr(ratio_at + 28));
  std::printf("lateral: largest nearest-neighbour ratio %.3f\n", ratio);
  EXPECT_LT(ratio, 1.5);
  std::string header;
  const auto rows = Rows(Read(dir / "out" / "history.csv"), header);
  ASSERT_GT(rows.size(), 10u);
  EXPECT_EQ(header.rfind("time_s,stroke_mm,load_kN", 0), 0u) << header;
  EXPECT_NEAR(rows.back()[1], 12.7, 1e-9);  // stroke [mm]
  EXPECT_LT(rows.back()[6], 1e-2 * rows.back()[7]) << "kinetic_J against internal_J";
}

// The updated-Lagrangian formulation (issue 8) end to end: a coarse lateral billet (3 across the
// radius, cubic lattice) to 10 % of its diameter; the summary names the formulation.
TEST(ForgeSim, UpdatedLagrangianLateralCaseRunsAndSaysSo) {
  const fs::path dir = TempDir();
  std::string text = Read(fs::path(FORGETWIN_SOURCE_DIR) / "cases" /
                          "lateral-30mm_s-table1-updated-lagrangian.toml");
  for (const std::string& line :
       {std::string("lattice = \"hexagonal\""), std::string("hexagonal_spacing_mm = 1.49"),
        std::string("layers = 21")}) {
    const auto at = text.find(line);
    ASSERT_NE(at, std::string::npos) << line;
    text.replace(at, line.size(), line == "layers = 21" ? "particles_across_radius = 3" : "");
  }
  const auto end = text.find("end_stroke_mm = 12.7");
  ASSERT_NE(end, std::string::npos);
  text.replace(end, 20, "end_stroke_mm = 2.54");
  std::ofstream(dir / "ul.toml") << text;
  ASSERT_EQ(RunForgeSim((dir / "ul.toml").string() + " --out " + (dir / "out").string(), dir), 0)
      << Read(dir / "stderr.txt");
  const std::string out = Read(dir / "stdout.txt");
  EXPECT_NE(out.find("lateral-3d billet, updated-lagrangian, double, 192 particles"),
            std::string::npos)
      << out;
  std::string header;
  const auto rows = Rows(Read(dir / "out" / "history.csv"), header);
  ASSERT_GT(rows.size(), 2u);
  EXPECT_NEAR(rows.back()[1], 2.54, 1e-9);  // stroke [mm]
  EXPECT_GT(rows.back()[2], 0.0);           // load [kN]
}

// The seed's lateral compression in classical updated-Lagrangian SPH, its case file beside the
// total-Lagrangian one (same 5313 particles, dies, material, time step): the bulging faces
// fracture and clump numerically (seed Figure 5) where the total-Lagrangian run stays ordered
// (ForgeSimLong.SeedLateralCaseHasNoNumericalFracture: ratio 1.15, smallest 0.73, bond stretch
// 1.45, no particle lost half its neighbours). Measured here: ratio 1.575, smallest 0.297, bond
// stretch 3.16, 192 particles lost half their neighbours; 80 s against 33 s in release.
TEST(ForgeSimLong, SeedLateralCaseInUpdatedLagrangianFracturesNumerically) {
  const fs::path dir = TempDir();
  const std::string lateral =
      std::string(FORGETWIN_SOURCE_DIR) + "/cases/lateral-30mm_s-table1-updated-lagrangian.toml";
  ASSERT_EQ(RunForgeSim(lateral + " --out " + (dir / "out").string(), dir), 0)
      << Read(dir / "stderr.txt");
  const std::string out = Read(dir / "stdout.txt");
  EXPECT_NE(out.find("updated-lagrangian, 5313 particles"), std::string::npos) << out;
  auto number_after = [&](const std::string& label) {
    const auto at = out.find(label);
    EXPECT_NE(at, std::string::npos) << label << " in " << out;
    return at == std::string::npos ? 0.0 : std::stod(out.substr(at + label.size()));
  };
  const double ratio = number_after("nearest-neighbour distance: ");
  const double bond = number_after("largest bond stretch: ");
  const double lost = number_after("lost half their neighbours: ");
  std::printf(
      "lateral, updated-Lagrangian: ratio %.3f, bond stretch %.3f, %g particles lost half\n", ratio,
      bond, lost);
  EXPECT_GT(lost, 50);
  EXPECT_GT(bond, 2.0);
}

}  // namespace
}  // namespace forgetwin::sim
