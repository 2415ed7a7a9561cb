// Case files (solver/sim/case.hpp): the committed cases read into SI values, and bad files are
// rejected with a message that names the file, line:column, the dotted key, the value and what
// was expected.
#include "solver/sim/case.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <variant>

#include "solver/sim/material_toml.hpp"

namespace forgetwin::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kCases = fs::path(FORGETWIN_SOURCE_DIR) / "cases";

// A small valid case; tests replace one line of it.
const std::string kGood =
    "[billet]\n"                       // 1
    "model = \"axisymmetric\"\n"       // 2
    "radius_mm = 12.7\n"               // 3
    "height_mm = 25.4\n"               // 4
    "particles_across_radius = 3\n"    // 5
    "initial_temperature_C = 400.0\n"  // 6
    "[material]\n"                     // 7
    "density_kg_per_m3 = 2810.0\n"     // 8
    "youngs_modulus_GPa = 70.0\n"      // 9
    "poisson_ratio = 0.33\n"           // 10
    "[run]\n"                          // 11
    "ram_speed_mm_per_s = 2.54\n"      // 12
    "end_reduction_percent = 10.0\n"   // 13
    "output_interval_s = 0.1\n";       // 14

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// The message of the CaseError (or MaterialTomlError) that parsing `text` raises; "" if none.
std::string ErrorOf(const std::string& text, const fs::path& base = kCases) {
  try {
    ParseCase(text, "case.toml", base);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ReadCase, SeedAxialTable1CaseGivesSiValues) {
  // Unit conversions are exact to 1e-15 relative (mm, GPa, C, % are decimal scalings).
  const Case c = ReadCase(kCases / "axial-673K-2.54mm_s-table1.toml");
  EXPECT_EQ(c.name, "axial-673K-2.54mm_s-table1");
  EXPECT_EQ(c.press.billet.model, solver::BilletModel::kAxisymmetric);
  EXPECT_NEAR(c.press.billet.radius, 12.7e-3, 1e-18);
  EXPECT_NEAR(c.press.billet.height, 25.4e-3, 1e-18);
  EXPECT_EQ(c.press.billet.particles_across_radius, 4);
  EXPECT_NEAR(c.press.initial_temperature, 673.15, 1e-12);
  EXPECT_EQ(c.press.dies.friction_coefficient, 0.0);
  EXPECT_NEAR(c.press.material.youngs_modulus, 70e9, 1e-5);
  EXPECT_EQ(c.press.material.poisson_ratio, 0.33);
  EXPECT_EQ(c.press.material.density, 2810.0);
  ASSERT_TRUE(c.press.material.flow_law.has_value());
  const auto& jc = std::get<solver::JohnsonCookParams<double>>(*c.press.material.flow_law);
  const auto table1 = solver::SeedTable1JohnsonCook<double>();
  EXPECT_NEAR(jc.A, table1.A, 1e-6);
  EXPECT_NEAR(jc.B, table1.B, 1e-6);
  EXPECT_EQ(jc.n, table1.n);
  EXPECT_EQ(jc.C, table1.C);
  EXPECT_EQ(jc.m, table1.m);
  EXPECT_EQ(jc.reference_rate, table1.reference_rate);
  EXPECT_EQ(jc.reference_temperature, table1.reference_temperature);
  EXPECT_EQ(jc.melt_temperature, table1.melt_temperature);
  EXPECT_NEAR(c.run.ram_speed, 2.54e-3, 1e-18);
  EXPECT_NEAR(c.run.end_stroke, 12.7e-3, 1e-18);
  EXPECT_NEAR(c.run.end_time(), 5.0, 1e-12);
  EXPECT_EQ(c.press.max_ram_speed, c.run.ram_speed);
}

TEST(ReadCase, CalibratedCasesReadTheirMaterialFile) {
  const Case c673 = ReadCase(kCases / "axial-673K-2.54mm_s-calibrated.toml");
  EXPECT_EQ(c673.material_source, kCases / "materials/7075-as-cast-hensel-spittel.toml");
  ASSERT_TRUE(c673.press.material.flow_law.has_value());
  EXPECT_TRUE(
      std::holds_alternative<solver::HenselSpittelParams<double>>(*c673.press.material.flow_law));
  const Case c573 = ReadCase(kCases / "axial-573K-25.4mm_s-calibrated.toml");
  EXPECT_NEAR(c573.press.initial_temperature, 573.15, 1e-12);
  EXPECT_NEAR(c573.run.ram_speed, 25.4e-3, 1e-17);
  EXPECT_NEAR(c573.run.end_time(), 0.5, 1e-12);
}

TEST(ReadCase, DefaultsFillTheOptionalTablesAndAnElasticBilletHasNoFlowLaw) {
  const Case c = ParseCase(kGood, "case.toml", kCases);
  EXPECT_FALSE(c.press.material.flow_law.has_value());
  EXPECT_EQ(c.press.dies.contact, solver::DieContact::kSymmetryPlane);
  EXPECT_EQ(c.press.solver.cfl, solver::SolverConfig<double>{}.cfl);
  EXPECT_NEAR(c.run.snapshot_interval, 10 * c.run.output_interval, 1e-15);
}

TEST(ReadCase, UnknownKeyIsNamedWithItsPosition) {
  const std::string message = ErrorOf(Replace(kGood, "radius_mm = 12.7", "radus_mm = 12.7"));
  EXPECT_NE(message.find("case.toml:3:1: unknown key 'billet.radus_mm'; expected only the keys"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("radius_mm"), std::string::npos) << message;
}

TEST(ReadCase, UnknownTableIsNamed) {
  const std::string message = ErrorOf(kGood + "[lubricant]\nviscosity_Pa_s = 1.0\n");
  EXPECT_NE(message.find("case.toml:15:2: unknown key 'lubricant'"), std::string::npos) << message;
}

TEST(ReadCase, OutOfRangeValueIsNamedWithTheValueAndTheRange) {
  EXPECT_EQ(ErrorOf(Replace(kGood, "poisson_ratio = 0.33", "poisson_ratio = 0.5")),
            "case.toml:10:17: material.poisson_ratio = 0.5; expected a Poisson ratio in (-1, 0.5)");
  EXPECT_EQ(ErrorOf(Replace(kGood, "radius_mm = 12.7", "radius_mm = -12.7")),
            "case.toml:3:13: billet.radius_mm = -12.7; expected a radius > 0 in mm");
  EXPECT_EQ(
      ErrorOf(Replace(kGood, "initial_temperature_C = 400.0", "initial_temperature_C = -300.0")),
      "case.toml:6:25: billet.initial_temperature_C = -300.0; expected a temperature in "
      "(-273.15, 1500] C");
}

TEST(ReadCase, WrongTypeIsNamedWithTheValue) {
  EXPECT_EQ(ErrorOf(Replace(kGood, "radius_mm = 12.7", "radius_mm = \"12.7\"")),
            "case.toml:3:13: billet.radius_mm = \"12.7\"; expected a radius > 0 in mm");
  EXPECT_EQ(ErrorOf(Replace(kGood, "particles_across_radius = 3", "particles_across_radius = 3.5")),
            "case.toml:5:27: billet.particles_across_radius = 3.5; expected an integer in [2, "
            "200]");
  EXPECT_EQ(ErrorOf(Replace(kGood, "model = \"axisymmetric\"", "model = \"2d\"")),
            "case.toml:2:9: billet.model = \"2d\"; expected one of \"axisymmetric\", \"full-3d\", "
            "\"quarter-3d\", \"lateral-3d\"");
}

TEST(ReadCase, MissingKeyIsNamed) {
  EXPECT_EQ(ErrorOf(Replace(kGood, "ram_speed_mm_per_s = 2.54\n", "")),
            "case.toml: [run] has no key 'ram_speed_mm_per_s'; expected a ram speed > 0 in mm/s");
}

TEST(ReadCase, HeightThatIsNotAWholeNumberOfSpacingsIsRejected) {
  const std::string message = ErrorOf(Replace(kGood, "height_mm = 25.4", "height_mm = 25.0"));
  EXPECT_NE(message.find("case.toml:4:13: billet.height_mm = 25.0; expected a whole number of "
                         "lattice spacings"),
            std::string::npos)
      << message;
}

TEST(ReadCase, HexagonalLatticeKeysGoOnlyWithAFullCylinderAndWithoutTheCubicSpacing) {
  const std::string hexagonal =
      "lattice = \"hexagonal\"\nhexagonal_spacing_mm = 1.49\nlayers = 21\n";
  const std::string cubic_line = "particles_across_radius = 3\n";
  EXPECT_EQ(ErrorOf(Replace(kGood, cubic_line, hexagonal)),
            "case.toml:5:11: billet.lattice = \"hexagonal\"; expected \"cubic\" unless model is "
            "\"full-3d\" or \"lateral-3d\"");
  const std::string full = Replace(kGood, "\"axisymmetric\"", "\"full-3d\"");
  EXPECT_EQ(ErrorOf(Replace(full, cubic_line, hexagonal)), "");
  EXPECT_NE(ErrorOf(Replace(full, cubic_line, cubic_line + hexagonal))
                .find("billet.particles_across_radius = 3; expected no particles_across_radius "
                      "with lattice = \"hexagonal\""),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(full, cubic_line, cubic_line + "layers = 21\n"))
                .find("billet.layers = 21; expected no layers unless lattice = \"hexagonal\""),
            std::string::npos);
}

TEST(ReadCase, EndOfRunNeedsExactlyOneOfReductionAndStroke) {
  EXPECT_NE(ErrorOf(kGood + "end_stroke_mm = 2.0\n")
                .find("case.toml:15:17: run.end_stroke_mm = 2.0; expected either "
                      "end_reduction_percent or end_stroke_mm, not both"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "end_reduction_percent = 10.0\n", ""))
                .find("[run] has no key 'end_reduction_percent'"),
            std::string::npos);
}

TEST(ReadCase, AnIntervalAsLongAsTheRunIsAcceptedAndALongerOneIsNot) {
  // 50 % of 25.4 mm at 2.54 mm/s: 5 s, which the quotient gives as 4.999... s.
  const std::string half =
      Replace(kGood, "end_reduction_percent = 10.0", "end_reduction_percent = 50.0");
  EXPECT_EQ(ErrorOf(half + "snapshot_interval_s = 5.0\n"), "");
  EXPECT_NE(ErrorOf(half + "snapshot_interval_s = 5.001\n").find("the run's duration"),
            std::string::npos);
}

TEST(ReadCase, ImplicitFrictionOnMirrorDiesIsRejectedForPenaltyDieFaces) {
  const std::string rough = kGood + "[dies]\nfriction_coefficient = 0.2\n";
  const std::string implicit = "[solver]\nintegration = \"implicit-quasi-static\"\n";
  EXPECT_NE(ErrorOf(rough + implicit).find("contact = \"penalty\" with friction_coefficient > 0"),
            std::string::npos)
      << ErrorOf(rough + implicit);
  EXPECT_EQ(
      ErrorOf(kGood + "[dies]\ncontact = \"penalty\"\nfriction_coefficient = 0.2\n" + implicit),
      "");
  EXPECT_EQ(ErrorOf(rough), "");  // the explicit model keeps both
}

TEST(ReadCase, PenaltyFactorWithoutPenaltyContactIsRejected) {
  // A key without effect is an error: the penalty stiffness acts only in penalty contact.
  EXPECT_EQ(ErrorOf(kGood + "[dies]\npenalty_factor = 0.5\n"),
            "case.toml:16:18: dies.penalty_factor = 0.5; expected no penalty_factor unless "
            "contact = \"penalty\"");
  EXPECT_EQ(ErrorOf(kGood + "[dies]\ncontact = \"penalty\"\npenalty_factor = 0.5\n"), "");
}

TEST(ReadCase, InlineFlowLawErrorsComeFromTheMaterialReader) {
  const std::string jc =
      "[material.flow_law]\nlaw = \"johnson-cook\"\nA_MPa = 420.0\nB_MPa = 465.0\nn = 0.5088\n"
      "C = 0.862\nm = 0.081\nreference_rate_per_s = 0.1\nreference_temperature_K = 298.15\n"
      "melt_temperature_K = 914.15\n";
  EXPECT_EQ(ErrorOf(kGood + jc), "");
  const std::string message = ErrorOf(kGood + jc + "D4 = 1.0\n");
  EXPECT_NE(message.find("case.toml:25:1: [material.flow_law] key 'D4' is not a parameter"),
            std::string::npos)
      << message;
}

// [material.flow_stress_band]: from the material file (the default 7075 material carries one),
// or inline beside an inline flow law; never alone, and a case without one has none.
TEST(ReadCase, FlowStressBandComesWithItsFlowLaw) {
  const Case c = ReadCase(kCases / "axial-673K-2.54mm_s-tabulated.toml");
  EXPECT_EQ(c.material_source, kCases / "materials/7075-as-cast-tabulated-ln-z.toml");
  ASSERT_TRUE(c.flow_stress_band.has_value());
  EXPECT_EQ(c.flow_stress_band->strains.front(), 0.02);
  EXPECT_EQ(c.flow_stress_band->strains.size(), c.flow_stress_band->relative_sigma.size());
  EXPECT_FALSE(ReadCase(kCases / "axial-673K-2.54mm_s-calibrated.toml").flow_stress_band);
  const std::string jc =
      "[material.flow_law]\nlaw = \"johnson-cook\"\nA_MPa = 420.0\nB_MPa = 465.0\nn = 0.5088\n"
      "C = 0.862\nm = 0.081\nreference_rate_per_s = 0.1\nreference_temperature_K = 298.15\n"
      "melt_temperature_K = 914.15\n";
  const std::string band =
      "[material.flow_stress_band]\nstrains = [0.02, 0.5]\nrelative_sigma = [0.2, 0.1]\n"
      "method = \"by hand\"\n";
  const Case inline_band = ParseCase(kGood + jc + band, "case.toml", kCases);
  ASSERT_TRUE(inline_band.flow_stress_band.has_value());
  EXPECT_EQ(inline_band.flow_stress_band->method, "by hand");
  const std::string alone = ErrorOf(kGood + band);
  EXPECT_NE(alone.find("case.toml:15:1: material.flow_stress_band = "), std::string::npos) << alone;
  EXPECT_NE(alone.find("expected a [material.flow_stress_band] only beside an inline "
                       "[material.flow_law]"),
            std::string::npos)
      << alone;
}

TEST(ReadCase, MaterialFileWithOtherKeysIsRejected) {
  const fs::path dir = fs::path(::testing::TempDir()) / "case_test_material";
  fs::create_directories(dir);
  std::ofstream(dir / "m.toml") << "[material]\ndensity_kg_per_m3 = 2700.0\n"
                                << "[material.flow_law]\nlaw = \"hensel-spittel\"\n"
                                << "A_MPa = 1.0\nm1_per_C = 0.0\nm2 = 0.0\nm3 = 0.0\nm4 = 0.0\n"
                                << "m5_per_C = 0.0\nm7 = 0.0\nm8_per_C = 0.0\nm9 = 0.0\n"
                                << "strain_min = 0.001\nrate_min_per_s = 1e-6\n"
                                << "temperature_min_C = 1.0\n";
  const std::string text = Replace(kGood, "poisson_ratio = 0.33\n",
                                   "poisson_ratio = 0.33\nmaterial_file = \"m.toml\"\n");
  const std::string message = ErrorOf(text, dir);
  EXPECT_NE(message.find("m.toml:2:1: unknown key 'material.density_kg_per_m3'; a material file "
                         "holds only [material.flow_law]"),
            std::string::npos)
      << message;
  const std::string missing = ErrorOf(text, dir / "nowhere");
  EXPECT_NE(missing.find("case.toml:11:17: material_file: cannot open"), std::string::npos)
      << missing;
}

TEST(ReadCase, MissingFileIsNamed) {
  try {
    ReadCase(kCases / "no-such-case.toml");
    FAIL() << "expected CaseError";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-case.toml: cannot open the file"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace forgetwin::sim

namespace forgetwin::sim {
namespace {

TEST(ReadCaseThermal, ThermalTableSwitchesHeatOnInSiUnits) {
  // The committed thermal case: die temperatures in K, coefficients as written (1e-12).
  const Case c = ReadCase(std::filesystem::path(FORGETWIN_SOURCE_DIR) / "cases" /
                          "axial-673K-2.54mm_s-table1-thermal.toml");
  EXPECT_TRUE(c.press.thermal.enabled);
  EXPECT_NEAR(c.press.thermal.top_die_temperature, 623.15, 1e-12);
  EXPECT_NEAR(c.press.thermal.config.contact_conductance, 3000.0, 1e-12);
  EXPECT_NEAR(c.press.thermal.material.conductivity, 150.0, 1e-12);
  EXPECT_NEAR(c.press.thermal.material.density, 2810.0, 1e-12);
  EXPECT_NEAR(c.press.material.taylor_quinney, 0.9, 1e-15);
}

TEST(ReadCaseThermal, WithoutTheTableTheBilletIsIsothermal) {
  const Case c = ReadCase(std::filesystem::path(FORGETWIN_SOURCE_DIR) / "cases" /
                          "axial-673K-2.54mm_s-table1.toml");
  EXPECT_FALSE(c.press.thermal.enabled);
}

}  // namespace
}  // namespace forgetwin::sim

namespace forgetwin::sim {
namespace {

// [solver] formulation (issue 8): the updated-Lagrangian solver, its own keys, and what it does
// not support, each named at its key.
const std::string kLateral =
    "[billet]\n"                              // 1
    "model = \"lateral-3d\"\n"                // 2
    "radius_mm = 12.7\n"                      // 3
    "height_mm = 25.4\n"                      // 4
    "particles_across_radius = 3\n"           // 5
    "initial_temperature_C = 400.0\n"         // 6
    "[dies]\n"                                // 7
    "contact = \"penalty\"\n"                 // 8
    "[material]\n"                            // 9
    "density_kg_per_m3 = 2810.0\n"            // 10
    "youngs_modulus_GPa = 70.0\n"             // 11
    "poisson_ratio = 0.33\n"                  // 12
    "[solver]\n"                              // 13
    "formulation = \"updated-lagrangian\"\n"  // 14
    "artificial_stress = 0.3\n"               // 15
    "[run]\n"                                 // 16
    "ram_speed_mm_per_s = 30.0\n"             // 17
    "end_reduction_percent = 10.0\n"          // 18
    "output_interval_s = 0.01\n";             // 19

TEST(ReadCaseFormulation, DefaultIsTotalLagrangianAndTheSeedCasesSayWhichTheyUse) {
  EXPECT_EQ(ParseCase(kGood, "case.toml", kCases).press.formulation,
            solver::Formulation::kTotalLagrangian);
  EXPECT_EQ(ReadCase(kCases / "lateral-30mm_s-table1.toml").press.formulation,
            solver::Formulation::kTotalLagrangian);
  const Case ul = ReadCase(kCases / "lateral-30mm_s-table1-updated-lagrangian.toml");
  EXPECT_EQ(ul.press.formulation, solver::Formulation::kUpdatedLagrangian);
  EXPECT_EQ(ul.press.updated_lagrangian.artificial_stress, 0.0);
  EXPECT_EQ(FormulationName(ul.press.formulation), "updated-lagrangian");
}

TEST(ReadCaseFormulation, UpdatedLagrangianKeysReadIntoItsOptions) {
  const Case c = ParseCase(Replace(kLateral, "artificial_stress = 0.3\n",
                                   "artificial_stress = 0.3\nneighbour_capacity_factor = 3\n"
                                   "cell_capacity_factor = 16\n"),
                           "case.toml", kCases);
  EXPECT_EQ(c.press.updated_lagrangian.artificial_stress, 0.3);
  EXPECT_EQ(c.press.updated_lagrangian.neighbour_capacity_factor, 3.0);
  EXPECT_EQ(c.press.updated_lagrangian.cell_capacity_factor, 16.0);
}

TEST(ReadCaseFormulation, UnknownFormulationIsNamedWithTheChoices) {
  EXPECT_EQ(ErrorOf(Replace(kLateral, "formulation = \"updated-lagrangian\"",
                            "formulation = \"eulerian\"")),
            "case.toml:14:15: solver.formulation = \"eulerian\"; expected one of "
            "\"total-lagrangian\", \"updated-lagrangian\"");
}

TEST(ReadCaseFormulation, EachFormulationRejectsTheOthersKeys) {
  EXPECT_EQ(ErrorOf(Replace(kLateral, "artificial_stress = 0.3", "hourglass_coefficient = 0.1")),
            "case.toml:15:25: solver.hourglass_coefficient = 0.1; expected no "
            "hourglass_coefficient unless formulation = \"total-lagrangian\"");
  EXPECT_EQ(ErrorOf(Replace(kLateral, "formulation = \"updated-lagrangian\"",
                            "formulation = \"total-lagrangian\"")),
            "case.toml:15:21: solver.artificial_stress = 0.3; expected no artificial_stress "
            "unless formulation = \"updated-lagrangian\"");
}

TEST(ReadCaseFormulation, UpdatedLagrangianRejectsSymmetryPlanesAxisymmetryAndHeat) {
  const std::string planes =
      ErrorOf(Replace(kLateral, "contact = \"penalty\"", "contact = \"symmetry-plane\""));
  EXPECT_NE(planes.find("case.toml:14:15: solver.formulation = \"updated-lagrangian\"; expected "
                        "\"total-lagrangian\" with dies.contact = \"symmetry-plane\""),
            std::string::npos)
      << planes;
  const std::string axi =
      ErrorOf(Replace(kLateral, "model = \"lateral-3d\"", "model = \"axisymmetric\""));
  EXPECT_NE(axi.find("with billet.model = \"axisymmetric\""), std::string::npos) << axi;
  const std::string heat = ErrorOf(kLateral +
                                   "[thermal]\nconductivity_W_per_m_K = 150.0\n"
                                   "specific_heat_J_per_kg_K = 960.0\n");
  EXPECT_NE(heat.find("case.toml:20:1: [thermal]: heat is not supported with solver.formulation "
                      "= \"updated-lagrangian\""),
            std::string::npos)
      << heat;
}

// [solver] integration (issue 12): the implicit case reads, and its keys are refused where
// they have no effect.
TEST(ReadCase, ImplicitIntegrationIsReadAndItsKeysAreChecked) {
  const Case c = ReadCase(kCases / "axial-673K-2.54mm_s-tabulated-implicit.toml");
  EXPECT_EQ(c.press.integration, solver::Integration::kImplicitQuasiStatic);
  EXPECT_EQ(c.press.billet.particles_across_radius, 16);
  EXPECT_TRUE(c.press.thermal.enabled);
  EXPECT_NEAR(c.press.implicit.max_increment_over_gap, 0.01, 1e-15);
  const std::string message = ErrorOf(kGood + "[solver]\nmax_increment_percent = 0.5\n");
  EXPECT_NE(message.find("no max_increment_percent unless integration = \"implicit-quasi-static\""),
            std::string::npos)
      << message;
  const std::string bad = ErrorOf(kGood + "[solver]\nintegration = \"implicit\"\n");
  EXPECT_NE(bad.find("solver.integration"), std::string::npos) << bad;
}

// [solver] scalar (issue 13): double by default, "float" and "fixed" read; a name that is none of
// them is refused at the key.
TEST(ReadCase, ScalarIsReadAndDoubleByDefault) {
  EXPECT_EQ(ParseCase(kGood, "case.toml", kCases).scalar, solver::ScalarType::kDouble);
  EXPECT_EQ(ParseCase(kGood + "[solver]\nscalar = \"float\"\n", "case.toml", kCases).scalar,
            solver::ScalarType::kFloat);
  EXPECT_EQ(ParseCase(kGood + "[solver]\nscalar = \"fixed\"\n", "case.toml", kCases).scalar,
            solver::ScalarType::kFixed);
  const std::string bad = ErrorOf(kGood + "[solver]\nscalar = \"int\"\n");
  EXPECT_NE(bad.find("case.toml:16:10: solver.scalar = \"int\""), std::string::npos) << bad;
}

// What the fixed-point model does not run is refused at start-up where the scalar is chosen,
// naming the key that asks for it.
TEST(ReadCase, FixedScalarRefusesHeatAndTheImplicitIntegratorAtTheScalarKey) {
  const std::string heat = ErrorOf(kGood +
                                   "[solver]\nscalar = \"fixed\"\n"
                                   "[thermal]\nconductivity_W_per_m_K = 150.0\n"
                                   "specific_heat_J_per_kg_K = 960.0\n");
  EXPECT_NE(heat.find("case.toml:16:10: press: heat (the [thermal] table) is not supported with "
                      "solver.scalar = \"fixed\""),
            std::string::npos)
      << heat;
  const std::string implicit =
      ErrorOf(kGood + "[solver]\nscalar = \"float\"\nintegration = \"implicit-quasi-static\"\n");
  EXPECT_NE(implicit.find("solver.integration = \"implicit-quasi-static\" is not supported with "
                          "solver.scalar = \"float\""),
            std::string::npos)
      << implicit;
}

// [solver] threads: one by default, read as given, refused out of range and where no threaded
// step runs (issue 18).
TEST(ReadCase, ThreadsAreReadAndRefusedWhereOnlyOneThreadRuns) {
  EXPECT_EQ(ParseCase(kGood, "case.toml", kCases).press.solver.threads, 1);
  EXPECT_EQ(ParseCase(kGood + "[solver]\nthreads = 2\n", "case.toml", kCases).press.solver.threads,
            2);
  const std::string zero = ErrorOf(kGood + "[solver]\nthreads = 0\n");
  EXPECT_NE(zero.find("solver.threads = 0"), std::string::npos) << zero;
  EXPECT_NE(zero.find("an integer in [1, 16]"), std::string::npos) << zero;
  const std::string implicit =
      ErrorOf(kGood + "[solver]\nintegration = \"implicit-quasi-static\"\nthreads = 2\n");
  EXPECT_NE(implicit.find("solver.threads = 2"), std::string::npos) << implicit;
  EXPECT_NE(implicit.find("integration = \"explicit\""), std::string::npos) << implicit;
}

// A value the Q31.32 range cannot hold in mm-ms-g is refused naming its key.
TEST(ReadCase, FixedScalarRefusesAValueOutsideItsRange) {
  const std::string big =
      ErrorOf(Replace(kGood, "youngs_modulus_GPa = 70.0", "youngs_modulus_GPa = 2000000.0") +
              "[solver]\nscalar = \"fixed\"\n");
  EXPECT_NE(big.find("material.youngs_modulus_GPa"), std::string::npos) << big;
  EXPECT_NE(big.find("outside the range"), std::string::npos) << big;
}

}  // namespace
}  // namespace forgetwin::sim
