// CalculiX (ccx) runs of axisymmetric upsetting (tests/solver/calculix/upsetting_deck.hpp).
//
// CalculixUpsetting (label verification, coarse meshes, seconds): the force convention against
// the elastic closed form and the frictionless perfectly-plastic closed form.
// CalculixUpsettingLong (label long): the mesh study and the committed reference tables
// tests/data/calculix/upsetting-mu*-epp50MPa.csv. With FORGETWIN_WRITE_CALCULIX_REFERENCE=1,
// CalculixUpsettingLong.WriteReferenceTables rewrites those tables instead of checking them.
// ccx runs in build/tests/solver/calculix-work/<test>/ (set FORGETWIN_CCX to use another ccx).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "tests/solver/calculix/upsetting_deck.hpp"

namespace forgetwin::calculix {
namespace {

namespace fs = std::filesystem;

fs::path WorkDir(const std::string& name) {
  return fs::path(FORGETWIN_BINARY_DIR) / "tests" / "solver" / "calculix-work" / name;
}

fs::path DataDir() {
  return fs::path(FORGETWIN_SOURCE_DIR) / "tests" / "data" / "calculix";
}

double Area(const UpsettingDeck& d) {
  return std::numbers::pi * d.radius_m * d.radius_m;
}

// The converged mesh of the mesh study (see MeshStudy below and the CSV header).
constexpr int kReferenceElements = 32;

UpsettingDeck ReferenceDeck(double mu) {
  UpsettingDeck d;
  d.friction_coefficient = mu;
  d.elements_across_radius = kReferenceElements;
  d.elements_along_half_height = kReferenceElements;
  d.reduction = 0.5;
  d.increments = 50;  // output every 0.01 of reduction
  return d;
}

std::string CsvName(double mu) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "upsetting-mu%.1f-epp50MPa.csv", mu);
  return buf;
}

std::string ReadText(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Frictionless elastic compression to 0.1 % strain: F = E pi R0^2 strain. The yield stress is
// raised to 500 MPa for this test only (at 50 MPa the billet yields at 0.071 % strain). This pins
// ccx's axisymmetric force convention: the reaction it prints is that of the 2-degree wedge it
// expands CAX elements into, so the full billet carries 180 times it.
TEST(CalculixUpsetting, ElasticForceConventionMatchesClosedForm) {
  UpsettingDeck d;
  d.friction_coefficient = 0.0;
  d.yield_stress_Pa = 500e6;
  d.reduction = 0.001;
  d.increments = 5;
  d.elements_across_radius = 4;
  d.elements_along_half_height = 4;
  const UpsettingResult r = RunUpsetting(d, WorkDir("elastic"));
  ASSERT_EQ(r.reduction.size(), 5u);
  for (std::size_t k = 0; k < r.reduction.size(); ++k) {
    const double closed = d.youngs_modulus_Pa * Area(d) * r.reduction[k];
    std::printf("elastic: strain %.4f%%  ccx %.6e N  closed form %.6e N  ratio %.6f\n",
                100 * r.reduction[k], r.load_N[k], closed, r.load_N[k] / closed);
    // Penalty compliance (-5.5e-4) and NLGEOM (+5e-4 at 0.1 %) are the only departures.
    EXPECT_NEAR(r.load_N[k] / closed, 1.0, 2e-3) << "at strain " << r.reduction[k];
    EXPECT_EQ(r.centre_plastic_strain[k], 0.0);
  }
}

// Frictionless perfectly-plastic upsetting stays homogeneous: F = sigma_y pi R0^2 H0 / H, the
// contact radius is the barrel radius and R = R0 sqrt(H0 / H) (up to the elastic volume change).
TEST(CalculixUpsetting, FrictionlessPlasticMatchesClosedForm) {
  UpsettingDeck d;
  d.friction_coefficient = 0.0;
  d.reduction = 0.3;
  d.increments = 30;
  d.elements_across_radius = 4;
  d.elements_along_half_height = 4;
  const auto t0 = std::chrono::steady_clock::now();
  const UpsettingResult r = RunUpsetting(d, WorkDir("frictionless"));
  std::printf("frictionless 4 x 4, 30 increments: %.1f s\n", Seconds(t0));
  ASSERT_EQ(r.reduction.size(), 30u);
  for (const double red : {0.1, 0.3}) {
    const UpsettingSample s = SampleUpsetting(r, red);
    const double closed = d.yield_stress_Pa * Area(d) / (1.0 - red);
    const double radius = d.radius_m / std::sqrt(1.0 - red);
    std::printf("reduction %.2f: ccx %.6e N  closed form %.6e N  ratio %.6f  R %.6e / %.6e\n", red,
                s.load_N, closed, s.load_N / closed, s.barrel_radius_m, radius);
    EXPECT_NEAR(s.load_N / closed, 1.0, 5e-3) << "reduction " << red;
    EXPECT_NEAR(s.barrel_radius_m / radius, 1.0, 1e-3) << "reduction " << red;
    EXPECT_NEAR(s.contact_radius_m, s.barrel_radius_m, 1e-9) << "reduction " << red;
    // Homogeneous plastic strain ln(H0 / H) less the elastic part.
    EXPECT_NEAR(s.centre_plastic_strain, std::log(1.0 / (1.0 - red)), 0.02 * red);
  }
}

// The mu = 0.2 case at 8, 16 and 32 elements across the radius (and along the half height):
// prints the table of the report and checks that the loads of the two finer meshes agree.
TEST(CalculixUpsettingLong, MeshStudy) {
  std::vector<UpsettingResult> results;
  const std::vector<int> meshes = {8, 16, 32};
  for (const int n : meshes) {
    UpsettingDeck d = ReferenceDeck(0.2);
    d.elements_across_radius = n;
    d.elements_along_half_height = n;
    const auto t0 = std::chrono::steady_clock::now();
    results.push_back(RunUpsetting(d, WorkDir("mesh" + std::to_string(n))));
    std::printf("mesh %d x %d: %.0f s\n", n, n, Seconds(t0));
  }
  std::printf(
      "mesh   F10%%[N]     F20%%[N]     F30%%[N]     F40%%[N]     F50%%[N]  "
      "   rc50[m]     rb50[m]   PEEQ50\n");
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    std::printf("%4d", meshes[m]);
    for (const double red : {0.1, 0.2, 0.3, 0.4, 0.5})
      std::printf(" %.5e", SampleUpsetting(results[m], red).load_N);
    const UpsettingSample s = SampleUpsetting(results[m], 0.5);
    std::printf(" %.5e %.5e %.4f\n", s.contact_radius_m, s.barrel_radius_m,
                s.centre_plastic_strain);
  }
  for (const double red : {0.1, 0.2, 0.3, 0.4, 0.5}) {
    const double fine = SampleUpsetting(results[2], red).load_N;
    const double mid = SampleUpsetting(results[1], red).load_N;
    EXPECT_NEAR(mid / fine, 1.0, 0.01) << "reduction " << red;
  }
}

// Regenerates the reference tables (only with FORGETWIN_WRITE_CALCULIX_REFERENCE=1).
TEST(CalculixUpsettingLong, WriteReferenceTables) {
  const char* flag = std::getenv("FORGETWIN_WRITE_CALCULIX_REFERENCE");
  if (flag == nullptr || std::string(flag) != "1")
    GTEST_SKIP() << "set FORGETWIN_WRITE_CALCULIX_REFERENCE=1 to rewrite tests/data/calculix";
  fs::create_directories(DataDir());
  for (const double mu : {0.2, 0.0, 0.1, 0.3}) {
    const UpsettingDeck d = ReferenceDeck(mu);
    const auto t0 = std::chrono::steady_clock::now();
    const UpsettingResult r = RunUpsetting(d, WorkDir("reference-mu" + std::to_string(mu)));
    const double wall = Seconds(t0);
    std::vector<UpsettingSample> rows;
    for (int k = 1; k <= 50; ++k)
      rows.push_back(SampleUpsetting(r, 0.01 * k));
    char info[512];
    std::snprintf(info, sizeof info,
                  "CalculiX 2.20 axisymmetric upsetting, R0 12.7 mm, H0 25.4 mm, E 70 GPa, nu 0.33,"
                  " yield 50 MPa perfectly plastic, mu %.2f, half model %d x %d CAX8R, "
                  "node-to-surface penalty K %.0e Pa/m, stick slope %.0e Pa/m, %d increments "
                  "(%.0f s); load = full 360-degree billet",
                  mu, d.elements_across_radius, d.elements_along_half_height,
                  d.contact_stiffness_Pa_per_m, d.stick_slope_Pa_per_m, d.increments, wall);
    const std::string csv =
        FormatUpsettingCsv(rows, {"regenerate: FORGETWIN_WRITE_CALCULIX_REFERENCE=1 "
                                  "build/tests/solver/calculix/test_calculix_upsetting "
                                  "--gtest_filter=CalculixUpsettingLong.WriteReferenceTables",
                                  info});
    std::ofstream(DataDir() / CsvName(mu), std::ios::binary) << csv;
    std::printf("wrote %s (%.0f s)\n", (DataDir() / CsvName(mu)).c_str(), wall);
  }
}

// The committed table of `mu` is reproduced within 0.1 % (every column, every row).
void ExpectReproducesReference(double mu) {
  const fs::path file = DataDir() / CsvName(mu);
  if (!fs::exists(file)) GTEST_SKIP() << file << " is not there";
  const std::vector<UpsettingSample> ref = ParseUpsettingCsv(ReadText(file));
  ASSERT_EQ(ref.size(), 50u);
  const UpsettingResult r = RunUpsetting(ReferenceDeck(mu), WorkDir("check-" + CsvName(mu)));
  for (const UpsettingSample& want : ref) {
    const UpsettingSample got = SampleUpsetting(r, want.reduction);
    const double tol = 1e-3;
    EXPECT_NEAR(got.load_N, want.load_N, tol * want.load_N) << "reduction " << want.reduction;
    EXPECT_NEAR(got.contact_radius_m, want.contact_radius_m, tol * want.contact_radius_m)
        << "reduction " << want.reduction;
    EXPECT_NEAR(got.barrel_radius_m, want.barrel_radius_m, tol * want.barrel_radius_m)
        << "reduction " << want.reduction;
    EXPECT_NEAR(got.centre_plastic_strain, want.centre_plastic_strain,
                tol * want.centre_plastic_strain + 1e-9)
        << "reduction " << want.reduction;
  }
}

TEST(CalculixUpsettingLong, Mu02ReproducesReference) {
  ExpectReproducesReference(0.2);
}
TEST(CalculixUpsettingLong, Mu00ReproducesReference) {
  ExpectReproducesReference(0.0);
}
TEST(CalculixUpsettingLong, Mu01ReproducesReference) {
  ExpectReproducesReference(0.1);
}
TEST(CalculixUpsettingLong, Mu03ReproducesReference) {
  ExpectReproducesReference(0.3);
}

}  // namespace
}  // namespace forgetwin::calculix
