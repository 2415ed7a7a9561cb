#include "solver/sim/case.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <toml++/toml.h>

#include "solver/scalar/model_units.hpp"
#include "solver/sim/material_toml.hpp"

namespace forgetwin::sim {
namespace {

constexpr double kMetresPerMm = 1.0e-3;
constexpr double kPaPerGPa = 1.0e9;
constexpr double kZeroCelsiusK = 273.15;

using Check = std::function<bool(double)>;

bool Positive(double v) {
  return v > 0.0;
}
bool NonNegative(double v) {
  return v >= 0.0;
}

// The case file being read: its name for messages and its text, to quote values as written.
struct CaseText {
  const std::string& name;
  std::string_view text;
};

std::string At(const std::string& source, const toml::source_region& where) {
  std::ostringstream out;
  out << source << ":" << where.begin.line << ":" << where.begin.column << ": ";
  return out.str();
}

// A value as the file wrote it ("-12.7", not the double's "-12.699999999999999"), when it sits on
// one ASCII line; otherwise as toml++ prints it.
std::string ValueText(const toml::node& node, std::string_view text) {
  const toml::source_region& r = node.source();
  std::size_t line_start = 0;
  for (toml::source_index line = 1; line < r.begin.line && line_start != std::string_view::npos;
       ++line) {
    line_start = text.find('\n', line_start);
    if (line_start != std::string_view::npos) ++line_start;
  }
  if (line_start != std::string_view::npos && r.begin.line == r.end.line &&
      r.end.column > r.begin.column) {
    const std::size_t line_end = std::min(text.find('\n', line_start), text.size());
    const std::string_view line = text.substr(line_start, line_end - line_start);
    const bool ascii = std::all_of(line.begin(), line.end(),
                                   [](char c) { return static_cast<unsigned char>(c) < 128; });
    if (ascii && r.end.column - 1 <= line.size()) {
      return std::string(line.substr(r.begin.column - 1, r.end.column - r.begin.column));
    }
  }
  std::ostringstream out;
  node.visit([&](const auto& value) { out << value; });
  return out.str();
}

// One table of the case file. It is given every key it accepts up front: a key outside that list
// is rejected on construction (an accepted but ignored key would be a parameter without effect),
// before any missing key is reported, so that a misspelt key is named as such.
class Section {
 public:
  Section(const toml::table& table, std::string path, const CaseText& file,
          std::vector<std::string> keys)
      : t_(table), path_(std::move(path)), file_(file), keys_(std::move(keys)) {
    for (const auto& [key, node] : t_) {
      if (std::find(keys_.begin(), keys_.end(), key.str()) != keys_.end()) continue;
      std::string list;
      for (const std::string& k : keys_)
        list += (list.empty() ? "" : ", ") + k;
      throw CaseError(At(file_.name, key.source()) + "unknown key '" + Dotted(key.str()) +
                      "'; expected only the keys " + list + " in [" + path_ + "]");
    }
  }

  double Number(std::string_view key, const Check& ok, std::string_view expected) const {
    const std::optional<double> v = OptionalNumber(key, ok, expected);
    if (!v) Missing(key, expected);
    return *v;
  }

  std::optional<double> OptionalNumber(std::string_view key, const Check& ok,
                                       std::string_view expected) const {
    const toml::node* node = Node(key);
    if (!node) return std::nullopt;
    // value<double>() also takes a TOML integer (radius_mm = 12), exactly.
    const std::optional<double> v = node->value<double>();
    if (!v || !std::isfinite(*v) || !ok(*v)) Bad(*node, key, expected);
    return v;
  }

  int Integer(std::string_view key, int lo, int hi) const {
    const std::string expected =
        "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    const toml::node* node = Node(key);
    if (!node) Missing(key, expected);
    const toml::value<std::int64_t>* v = node->as_integer();
    if (!v || v->get() < lo || v->get() > hi) Bad(*node, key, expected);
    return static_cast<int>(v->get());
  }

  // A string that must be one of `choices`; nullopt when the key is absent.
  std::optional<std::string> Choice(std::string_view key,
                                    const std::vector<std::string>& choices) const {
    const toml::node* node = Node(key);
    if (!node) return std::nullopt;
    std::string expected = "one of";
    for (std::size_t i = 0; i < choices.size(); ++i) {
      expected += (i ? ", \"" : " \"") + choices[i] + "\"";
    }
    const std::optional<std::string> v = node->value<std::string>();
    if (!v || std::find(choices.begin(), choices.end(), *v) == choices.end()) {
      Bad(*node, key, expected);
    }
    return v;
  }

  std::optional<std::string> String(std::string_view key, std::string_view expected) const {
    const toml::node* node = Node(key);
    if (!node) return std::nullopt;
    const std::optional<std::string> v = node->value<std::string>();
    if (!v || v->empty()) Bad(*node, key, expected);
    return v;
  }

  [[noreturn]] void Bad(const toml::node& node, std::string_view key,
                        std::string_view expected) const {
    throw CaseError(At(file_.name, node.source()) + Dotted(key) + " = " +
                    ValueText(node, file_.text) + "; expected " + std::string(expected));
  }

  [[noreturn]] void Missing(std::string_view key, std::string_view expected) const {
    throw CaseError(file_.name + ": [" + path_ + "] has no key '" + std::string(key) +
                    "'; expected " + std::string(expected));
  }

  // The node of an accepted key, nullptr when the file does not give it.
  const toml::node* Node(std::string_view key) const {
    if (std::find(keys_.begin(), keys_.end(), key) == keys_.end()) {
      throw std::logic_error("case reader: key '" + Dotted(key) + "' read but not declared");
    }
    return t_.get(key);
  }

 private:
  std::string Dotted(std::string_view key) const { return path_ + "." + std::string(key); }

  const toml::table& t_;
  std::string path_;
  const CaseText& file_;
  std::vector<std::string> keys_;
};

// The sub-table `name` of the root; nullptr when absent and not required.
const toml::table* TableOf(const toml::table& root, std::string_view name, bool required,
                           const CaseText& file) {
  const toml::node* node = root.get(name);
  if (!node) {
    if (!required) return nullptr;
    throw CaseError(file.name + ": no [" + std::string(name) + "] table; expected one");
  }
  if (!node->as_table()) {
    throw CaseError(At(file.name, node->source()) + std::string(name) + " = " +
                    ValueText(*node, file.text) + "; expected a table [" + std::string(name) + "]");
  }
  return node->as_table();
}

solver::BilletModel BilletModelOf(const std::string& name) {
  if (name == "full-3d") return solver::BilletModel::kFull3D;
  if (name == "quarter-3d") return solver::BilletModel::kQuarter3D;
  if (name == "lateral-3d") return solver::BilletModel::kLateral3D;
  return solver::BilletModel::kAxisymmetric;
}

// The cubic lattice: its spacing R0 / n must divide the height, as the particle builder requires.
void ReadCubicLattice(const Section& s, solver::BilletConfig<double>& b) {
  b.particles_across_radius = s.Integer("particles_across_radius", 2, 200);
  const double cells = b.height / (b.radius / b.particles_across_radius);
  if (std::abs(cells - std::round(cells)) > 1.0e-4 * std::round(cells) || cells < 0.5) {
    s.Bad(*s.Node("height_mm"), "height_mm",
          "a whole number of lattice spacings radius_mm / particles_across_radius = " +
              std::to_string(b.radius / kMetresPerMm / b.particles_across_radius) + " mm");
  }
}

// The hexagonal-prism lattice (solver/core/particles.hpp, MakeHexagonalCylinder3D): a full
// cylinder.
void ReadHexagonalLattice(const Section& s, solver::BilletConfig<double>& b) {
  if (b.model != solver::BilletModel::kFull3D && b.model != solver::BilletModel::kLateral3D) {
    s.Bad(*s.Node("lattice"), "lattice", "\"cubic\" unless model is \"full-3d\" or \"lateral-3d\"");
  }
  if (const toml::node* n = s.Node("particles_across_radius")) {
    s.Bad(*n, "particles_across_radius",
          "no particles_across_radius with lattice = \"hexagonal\" (it takes "
          "hexagonal_spacing_mm and layers)");
  }
  const double radius_mm = b.radius / kMetresPerMm;
  b.hexagonal_spacing =
      s.Number(
          "hexagonal_spacing_mm", [&](double v) { return v > 0.0 && v < radius_mm; },
          "an in-plane spacing in (0, radius_mm) [mm]") *
      kMetresPerMm;
  b.layers = s.Integer("layers", 2, 400);
}

// [billet]
void ReadBillet(const Section& s, solver::PressConfig<double>& press) {
  auto& b = press.billet;
  const auto model = s.Choice("model", {"axisymmetric", "full-3d", "quarter-3d", "lateral-3d"});
  if (!model) {
    s.Missing("model", "\"axisymmetric\", \"full-3d\", \"quarter-3d\" or \"lateral-3d\"");
  }
  b.model = BilletModelOf(*model);
  b.radius = s.Number("radius_mm", Positive, "a radius > 0 in mm") * kMetresPerMm;
  b.height = s.Number("height_mm", Positive, "a height > 0 in mm") * kMetresPerMm;
  if (s.Choice("lattice", {"cubic", "hexagonal"}).value_or("cubic") == "hexagonal") {
    ReadHexagonalLattice(s, b);
  } else {
    for (std::string_view key : {"hexagonal_spacing_mm", "layers"}) {
      if (const toml::node* n = s.Node(key)) {
        s.Bad(*n, key, "no " + std::string(key) + " unless lattice = \"hexagonal\"");
      }
    }
    ReadCubicLattice(s, b);
  }
  press.initial_temperature =
      s.Number(
          "initial_temperature_C", [](double v) { return v > -kZeroCelsiusK && v <= 1500.0; },
          "a temperature in (-273.15, 1500] C") +
      kZeroCelsiusK;
}

// [dies]: the penalty stiffness acts only in penalty contact; with symmetry-plane contact it would
// be a key without effect, so it is rejected there.
void ReadDies(const Section& s, solver::DieConfig<double>& d) {
  const auto contact = s.Choice("contact", {"symmetry-plane", "penalty"});
  if (contact == "penalty") d.contact = solver::DieContact::kPenalty;
  if (contact == "symmetry-plane") d.contact = solver::DieContact::kSymmetryPlane;
  d.friction_coefficient =
      s.OptionalNumber(
           "friction_coefficient", [](double v) { return v >= 0.0 && v <= 2.0; },
           "a Coulomb coefficient in [0, 2]")
          .value_or(d.friction_coefficient);
  const bool penalty = d.contact == solver::DieContact::kPenalty;
  d.penalty_factor = s.OptionalNumber(
                          "penalty_factor", [&](double v) { return penalty && v > 0.0; },
                          penalty ? "a contact stiffness factor > 0"
                                  : "no penalty_factor unless contact = \"penalty\"")
                         .value_or(d.penalty_factor);
}

// A material file holds a [material.flow_law] table, optionally its [material.flow_stress_band],
// and nothing else: any other key would be a value the case silently ignores. `referenced_at` is
// the case file's "file:line:column: ".
struct MaterialFile {
  solver::FlowLaw<double> law;
  std::optional<FlowStressBand> band;
};

MaterialFile ReadMaterialFile(const std::filesystem::path& path, const std::string& referenced_at) {
  std::ifstream in(path);
  if (!in) {
    throw CaseError(referenced_at + "material_file: cannot open " + path.string() +
                    "; expected a TOML file with a [material.flow_law] table");
  }
  std::ostringstream text;
  text << in.rdbuf();
  const std::string source = path.string();
  MaterialFile m{ParseFlowLawToml(text.str(), source),  // also checks the syntax
                 ParseFlowStressBandToml(text.str(), source)};
  const toml::table root = toml::parse(text.str(), source);
  for (const auto& [key, node] : root) {
    const toml::table* material = node.as_table();
    if (key.str() == "material" && material) {
      for (const auto& [inner, inner_node] : *material) {
        if (inner.str() == "flow_law" || inner.str() == "flow_stress_band") continue;
        throw CaseError(At(source, inner.source()) + "unknown key 'material." +
                        std::string(inner.str()) +
                        "'; a material file holds only [material.flow_law] and "
                        "[material.flow_stress_band]");
      }
      continue;
    }
    throw CaseError(At(source, key.source()) + "unknown key '" + std::string(key.str()) +
                    "'; a material file holds only [material.flow_law] and "
                    "[material.flow_stress_band]");
  }
  return m;
}

// [material]: elastic constants, and the flow law inline, from a file, or none (elastic billet).
void ReadMaterial(const Section& s, const CaseText& file, const std::filesystem::path& base_dir,
                  Case& c) {
  auto& m = c.press.material;
  m.density = s.Number("density_kg_per_m3", Positive, "a density > 0 in kg/m^3");
  m.youngs_modulus =
      s.Number("youngs_modulus_GPa", Positive, "a Young's modulus > 0 in GPa") * kPaPerGPa;
  m.poisson_ratio = s.Number(
      "poisson_ratio", [](double v) { return v > -1.0 && v < 0.5; },
      "a Poisson ratio in (-1, 0.5)");
  const bool inline_law = s.Node("flow_law") != nullptr;
  const auto material_file =
      s.String("material_file", "a path to a TOML file with [material.flow_law]");
  if (inline_law && material_file) {
    s.Bad(*s.Node("material_file"), "material_file",
          "either material_file or an inline [material.flow_law], not both");
  }
  const auto elastic = s.Choice("elastic_law", {"neo-hookean", "st-venant-kirchhoff"});
  if (elastic && (inline_law || material_file)) {
    // With a flow law the elastic part is the plasticity's own Neo-Hookean
    // (solver/materials/plasticity.hpp).
    s.Bad(*s.Node("elastic_law"), "elastic_law",
          "no elastic_law with a flow law (it applies to an elastic billet only)");
  }
  if (elastic == "st-venant-kirchhoff") m.elastic_law = solver::ElasticLaw::kStVenantKirchhoff;
  const toml::node* inline_band = s.Node("flow_stress_band");
  if (inline_band && !inline_law) {
    s.Bad(*inline_band, "flow_stress_band",
          "a [material.flow_stress_band] only beside an inline [material.flow_law] (a material "
          "file carries its own)");
  }
  if (inline_law) {
    m.flow_law = ParseFlowLawToml(file.text, file.name);
    c.flow_stress_band = ParseFlowStressBandToml(file.text, file.name);
    c.material_source = c.source;
  } else if (material_file) {
    c.material_source = base_dir / *material_file;
    MaterialFile read =
        ReadMaterialFile(c.material_source, At(file.name, s.Node("material_file")->source()));
    m.flow_law = std::move(read.law);
    c.flow_stress_band = std::move(read.band);
  }
}

// [solver] scalar: "double" (the default), "float" or "fixed".
solver::ScalarType ReadScalar(const Section& s) {
  const std::string name = s.Choice("scalar", {"double", "float", "fixed"}).value_or("double");
  if (name == "float") return solver::ScalarType::kFloat;
  if (name == "fixed") return solver::ScalarType::kFixed;
  return solver::ScalarType::kDouble;
}

// The case in its scalar: what that scalar's model does not run (heat or the implicit
// integrator in fixed point, ...) or a value outside its range is a CaseError at the scalar key.
void CheckScalar(const Case& c, const std::string& scalar_at) {
  try {
    switch (c.scalar) {
      case solver::ScalarType::kFloat:
        (void)solver::model_units::ToModelUnits<float>(c.press);
        break;
      case solver::ScalarType::kFixed:
        (void)solver::model_units::ToModelUnits<solver::Fixed>(c.press);
        break;
      case solver::ScalarType::kDouble:
        break;
    }
  } catch (const std::invalid_argument& e) {
    throw CaseError(scalar_at + e.what());  // the text names solver.scalar and the key
  }
}

// [solver]. The updated-Lagrangian formulation (solver/explicit/ulsph.hpp) has its own keys and no
// hourglass control; each formulation rejects the other's keys (they would have no effect), and
// the updated-Lagrangian one the billets and dies it does not support, at the formulation key.
void ReadSolver(const Section& s, solver::PressConfig<double>& press) {
  auto& sc = press.solver;
  if (s.Choice("formulation", {"total-lagrangian", "updated-lagrangian"}).value_or("") ==
      "updated-lagrangian") {
    press.formulation = solver::Formulation::kUpdatedLagrangian;
  }
  const bool ul = press.formulation == solver::Formulation::kUpdatedLagrangian;
  if (s.Choice("integration", {"explicit", "implicit-quasi-static"}).value_or("") ==
      "implicit-quasi-static") {
    press.integration = solver::Integration::kImplicitQuasiStatic;
    const std::string why =
        " (the implicit integrator works on total-Lagrangian billets upset along their axis)";
    if (ul) {
      s.Bad(*s.Node("integration"), "integration",
            "\"explicit\" with formulation = \"updated-lagrangian\"" + why);
    }
    if (press.billet.model == solver::BilletModel::kLateral3D) {
      s.Bad(*s.Node("integration"), "integration",
            "\"explicit\" with billet.model = \"lateral-3d\"" + why);
    }
    // Mirror dies hide the shear at the die from the first layer: with friction the implicit
    // model's load does not converge with resolution on them (solver/implicit/quasi_static.hpp).
    if (press.dies.contact == solver::DieContact::kSymmetryPlane &&
        press.dies.friction_coefficient > 0.0) {
      s.Bad(*s.Node("integration"), "integration",
            "[dies] contact = \"penalty\" with friction_coefficient > 0 (on symmetry-plane dies "
            "the implicit model's friction load does not converge with resolution)");
    }
  }
  const bool implicit = press.integration == solver::Integration::kImplicitQuasiStatic;
  for (std::string_view key : {"max_increment_percent", "extrapolate_below_percent"}) {
    if (const toml::node* n = s.Node(key); n && !implicit) {
      s.Bad(*n, key, "no " + std::string(key) + " unless integration = \"implicit-quasi-static\"");
    }
  }
  press.implicit.solve_travel_over_gap =
      s.OptionalNumber(
           "extrapolate_below_percent", [](double v) { return v >= 0.0 && v <= 5.0; },
           "a die travel in [0, 5] % of the die gap")
          .value_or(100.0 * press.implicit.solve_travel_over_gap) /
      100.0;
  press.implicit.max_increment_over_gap =
      s.OptionalNumber(
           "max_increment_percent", [](double v) { return v > 0.001 && v <= 10.0; },
           "a largest die travel per increment in (0.001, 10] % of the die gap")
          .value_or(100.0 * press.implicit.max_increment_over_gap) /
      100.0;
  if (ul) {
    const std::string with = " (the updated-Lagrangian solver supports ";
    if (press.dies.contact == solver::DieContact::kSymmetryPlane) {
      s.Bad(*s.Node("formulation"), "formulation",
            "\"total-lagrangian\" with dies.contact = \"symmetry-plane\"" + with +
                "penalty dies only: [dies] contact = \"penalty\")");
    }
    if (press.billet.model == solver::BilletModel::kAxisymmetric ||
        press.billet.model == solver::BilletModel::kQuarter3D) {
      s.Bad(*s.Node("formulation"), "formulation",
            "\"total-lagrangian\" with billet.model = \"" +
                std::string(BilletModelName(press.billet.model)) + "\"" + with +
                "\"full-3d\" and \"lateral-3d\" only)");
    }
  }
  // A key of the other formulation: rejected where it stands.
  auto only = [&](std::string_view key, bool allowed, const char* formulation) {
    if (const toml::node* n = s.Node(key); n && !allowed) {
      s.Bad(*n, key, "no " + std::string(key) + " unless formulation = \"" + formulation + "\"");
    }
  };
  only("hourglass_coefficient", !ul, "total-lagrangian");
  for (std::string_view key :
       {"artificial_stress", "neighbour_capacity_factor", "cell_capacity_factor"}) {
    only(key, ul, "updated-lagrangian");
  }
  auto& ulo = press.updated_lagrangian;
  ulo.artificial_stress = s.OptionalNumber(
                               "artificial_stress", [](double v) { return v >= 0.0 && v <= 1.0; },
                               "an artificial stress epsilon in [0, 1]")
                              .value_or(ulo.artificial_stress);
  ulo.neighbour_capacity_factor =
      s.OptionalNumber(
           "neighbour_capacity_factor", [](double v) { return v >= 1.0 && v <= 100.0; },
           "a capacity factor in [1, 100]")
          .value_or(ulo.neighbour_capacity_factor);
  ulo.cell_capacity_factor =
      s.OptionalNumber(
           "cell_capacity_factor", [](double v) { return v >= 1.0 && v <= 1.0e4; },
           "a capacity factor in [1, 1e4]")
          .value_or(ulo.cell_capacity_factor);
  const auto kernel = s.Choice("kernel", {"wendland-c2", "cubic-b-spline"});
  if (kernel == "cubic-b-spline") sc.kernel.type = solver::KernelType::kCubicBSpline;
  sc.kernel.h_over_dx = s.OptionalNumber(
                             "h_over_dx", [](double v) { return v >= 0.8 && v <= 3.0; },
                             "a smoothing length over spacing in [0.8, 3]")
                            .value_or(sc.kernel.h_over_dx);
  sc.cfl = s.OptionalNumber(
                "cfl", [](double v) { return v > 0.0 && v <= 1.0; }, "a Courant number in (0, 1]")
               .value_or(sc.cfl);
  sc.hourglass_coefficient =
      s.OptionalNumber("hourglass_coefficient", NonNegative, "a coefficient >= 0")
          .value_or(sc.hourglass_coefficient);
  sc.viscosity_linear = s.OptionalNumber("viscosity_linear", NonNegative, "a coefficient >= 0")
                            .value_or(sc.viscosity_linear);
  sc.viscosity_quadratic =
      s.OptionalNumber("viscosity_quadratic", NonNegative, "a coefficient >= 0")
          .value_or(sc.viscosity_quadratic);
  sc.min_jacobian =
      s.OptionalNumber(
           "min_jacobian", [](double v) { return v > 0.0 && v < 1.0; }, "a Jacobian in (0, 1)")
          .value_or(sc.min_jacobian);
  sc.max_jacobian = s.OptionalNumber(
                         "max_jacobian", [](double v) { return v > 1.0; }, "a Jacobian > 1")
                        .value_or(sc.max_jacobian);
  if (s.Node("threads")) {
    sc.threads = s.Integer("threads", 1, solver::kMaxThreads);
    // Only the explicit total-Lagrangian Step() runs on a team of threads.
    if (sc.threads > 1 && (ul || implicit)) {
      s.Bad(*s.Node("threads"), "threads",
            "1 unless formulation = \"total-lagrangian\" and integration = \"explicit\" (only "
            "the explicit total-Lagrangian step runs on several threads)");
    }
  }
  press.wave_speed_over_ram_speed =
      s.OptionalNumber("wave_speed_over_ram_speed", NonNegative,
                       "a wave speed over ram speed >= 0 (0 = no mass scaling)")
          .value_or(press.wave_speed_over_ram_speed);
}

// [thermal]: heat conduction in the billet, plastic heating, die contact and air convection.
// Without the table the billet stays at its initial temperature (isothermal).
void ReadThermal(const Section& s, solver::PressConfig<double>& press) {
  auto& t = press.thermal;
  t.enabled = true;
  t.material.conductivity =
      s.Number("conductivity_W_per_m_K", Positive, "a conductivity > 0 in W/m/K");
  t.material.specific_heat =
      s.Number("specific_heat_J_per_kg_K", Positive, "a specific heat > 0 in J/kg/K");
  t.material.density = press.material.density;
  t.material.reference_temperature = press.initial_temperature;
  press.material.taylor_quinney =
      s.OptionalNumber(
           "taylor_quinney", [](double v) { return v >= 0.0 && v <= 1.0; }, "a fraction in [0, 1]")
          .value_or(press.material.taylor_quinney);
  auto celsius = [&](std::string_view key, double fallback_K) {
    const auto c = s.OptionalNumber(
        key, [](double v) { return v > -273.15 && v <= 1500.0; },
        "a temperature in (-273.15, 1500] C");
    return c ? *c + 273.15 : fallback_K;
  };
  t.top_die_temperature = celsius("top_die_temperature_C", press.initial_temperature);
  t.bottom_die_temperature = celsius("bottom_die_temperature_C", press.initial_temperature);
  t.config.ambient_temperature = celsius("ambient_temperature_C", 293.15);
  t.config.contact_conductance =
      s.OptionalNumber("die_heat_transfer_W_per_m2_K", NonNegative, "a coefficient >= 0 in W/m^2/K")
          .value_or(0.0);
  t.config.convection_coefficient =
      s.OptionalNumber("air_heat_transfer_W_per_m2_K", NonNegative, "a coefficient >= 0 in W/m^2/K")
          .value_or(0.0);
}

// [run]: the end of the run is given by exactly one of end_reduction_percent and end_stroke_mm.
void ReadRun(const Section& s, double height, RunSettings& r) {
  r.ram_speed = s.Number("ram_speed_mm_per_s", Positive, "a ram speed > 0 in mm/s") * kMetresPerMm;
  const std::string height_mm = std::to_string(height / kMetresPerMm);
  const auto reduction = s.OptionalNumber(
      "end_reduction_percent", [](double v) { return v > 0.0 && v <= 90.0; },
      "a height reduction in (0, 90] %");
  const auto stroke = s.OptionalNumber(
      "end_stroke_mm", [&](double v) { return v > 0.0 && v <= 0.9 * height / kMetresPerMm; },
      "a stroke in (0, 0.9 x billet.height_mm = " + height_mm + " mm]");
  if (reduction && stroke) {
    s.Bad(*s.Node("end_stroke_mm"), "end_stroke_mm",
          "either end_reduction_percent or end_stroke_mm, not both");
  }
  if (!reduction && !stroke) {
    s.Missing("end_reduction_percent", "it or end_stroke_mm to say where the run ends");
  }
  r.end_stroke = reduction ? *reduction / 100.0 * height : *stroke * kMetresPerMm;
  const double duration = r.end_time();
  const std::string within =
      "an interval in (0, " + std::to_string(duration) + "] s (the run's duration)";
  // The duration is a quotient (12.7 mm / 2.54 mm/s is 4.999... s in binary): an interval
  // written as the duration is accepted within its round-off.
  auto interval = [&](double v) { return v > 0.0 && v <= duration * (1.0 + 1e-12); };
  r.output_interval = s.Number("output_interval_s", interval, within);
  r.snapshot_interval =
      s.OptionalNumber("snapshot_interval_s", interval, within).value_or(10.0 * r.output_interval);
}

}  // namespace

std::string_view FormulationName(solver::Formulation formulation) {
  return formulation == solver::Formulation::kUpdatedLagrangian ? "updated-lagrangian"
                                                                : "total-lagrangian";
}

std::string_view BilletModelName(solver::BilletModel model) {
  switch (model) {
    case solver::BilletModel::kFull3D:
      return "full-3d";
    case solver::BilletModel::kQuarter3D:
      return "quarter-3d";
    case solver::BilletModel::kLateral3D:
      return "lateral-3d";
    case solver::BilletModel::kAxisymmetric:
      break;
  }
  return "axisymmetric";
}

Case ParseCase(std::string_view text, const std::string& source_name,
               const std::filesystem::path& base_dir) {
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw CaseError(At(source_name, e.source()) +
                    "not valid TOML: " + std::string(e.description()));
  }
  for (const auto& [key, node] : root) {
    const std::string k(key.str());
    if (k == "billet" || k == "dies" || k == "material" || k == "solver" || k == "run" ||
        k == "thermal") {
      continue;
    }
    throw CaseError(At(source_name, key.source()) + "unknown key '" + k +
                    "'; expected only the tables [billet], [dies], [material], [solver], "
                    "[thermal], [run]");
  }
  const CaseText file{source_name, text};
  Case c;
  c.source = source_name;
  c.name = std::filesystem::path(source_name).stem().string();
  ReadBillet(Section(*TableOf(root, "billet", true, file), "billet", file,
                     {"model", "radius_mm", "height_mm", "particles_across_radius", "lattice",
                      "hexagonal_spacing_mm", "layers", "initial_temperature_C"}),
             c.press);
  if (const toml::table* t = TableOf(root, "dies", false, file)) {
    ReadDies(Section(*t, "dies", file, {"contact", "friction_coefficient", "penalty_factor"}),
             c.press.dies);
  }
  ReadMaterial(Section(*TableOf(root, "material", true, file), "material", file,
                       {"density_kg_per_m3", "youngs_modulus_GPa", "poisson_ratio", "material_file",
                        "flow_law", "flow_stress_band", "elastic_law"}),
               file, base_dir, c);
  std::string scalar_at;  // where [solver] scalar stands, for its errors
  if (const toml::table* t = TableOf(root, "solver", false, file)) {
    const Section s(
        *t, "solver", file,
        {"scalar", "formulation", "integration", "max_increment_percent",
         "extrapolate_below_percent", "kernel", "h_over_dx", "cfl", "hourglass_coefficient",
         "viscosity_linear", "viscosity_quadratic", "min_jacobian", "max_jacobian",
         "wave_speed_over_ram_speed", "artificial_stress", "neighbour_capacity_factor",
         "cell_capacity_factor", "threads"});
    ReadSolver(s, c.press);
    c.scalar = ReadScalar(s);
    if (const toml::node* n = s.Node("scalar")) scalar_at = At(file.name, n->source());
  }
  if (const toml::table* t = TableOf(root, "thermal", false, file)) {
    if (c.press.formulation == solver::Formulation::kUpdatedLagrangian) {
      throw CaseError(At(source_name, t->source()) +
                      "[thermal]: heat is not supported with solver.formulation = "
                      "\"updated-lagrangian\"; expected no [thermal] table (isothermal)");
    }
    ReadThermal(
        Section(*t, "thermal", file,
                {"conductivity_W_per_m_K", "specific_heat_J_per_kg_K", "taylor_quinney",
                 "top_die_temperature_C", "bottom_die_temperature_C", "ambient_temperature_C",
                 "die_heat_transfer_W_per_m2_K", "air_heat_transfer_W_per_m2_K"}),
        c.press);
  }
  ReadRun(Section(*TableOf(root, "run", true, file), "run", file,
                  {"ram_speed_mm_per_s", "end_reduction_percent", "end_stroke_mm",
                   "output_interval_s", "snapshot_interval_s"}),
          c.press.billet.DieGap(), c.run);
  c.press.max_ram_speed = c.run.ram_speed;
  CheckScalar(c, scalar_at);
  return c;
}

Case ReadCase(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw CaseError(path.string() + ": cannot open the file; expected a TOML case file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseCase(text.str(), path.string(), path.parent_path());
}

}  // namespace forgetwin::sim
