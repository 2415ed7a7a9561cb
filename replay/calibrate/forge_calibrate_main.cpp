// forge-calibrate: fits a hot-working flow law to measured flow curves and writes the
// [material.flow_law] block of a case file.
//
//   forge-calibrate --curves CSV --law johnson-cook|hensel-spittel|zener-hollomon --out FILE.toml
//                   [--report FILE.json] [--min-strain 0.02] [--objective absolute|squares]
//
// Prints the per-curve error table to stdout. Exit status: 0 success, 2 bad input (the message
// on stderr names the file, line, column, value and what was expected), 1 any other failure.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "replay/calibrate/fit.hpp"
#include "replay/calibrate/flow_curves.hpp"
#include "solver/sim/material_toml.hpp"

namespace forgetwin::replay {
namespace {

// The material block reader and writer live with the case reader (solver/sim).
using sim::FlowLawToml;
using sim::ParseFlowLawToml;

constexpr int kBadInput = 2;

struct Arguments {
  std::string curves;                 // path of the flow-curve CSV
  std::string law;                    // law name
  std::string out;                    // path of the TOML to write
  std::string report;                 // optional path of the JSON report
  double min_strain{0.02};            // 1
  std::string objective{"absolute"};  // "absolute" or "squares"
};

std::string ErrorTable(const FitResult& fit) {
  std::ostringstream t;
  t << std::fixed;
  t << "   T_K  rate_1/s  points  mean_abs_rel_err_%  max_abs_rel_err_%\n";
  for (const CurveError& e : fit.curves) {
    t << std::setw(6) << std::setprecision(1) << e.temperature_K << std::setw(10)
      << std::setprecision(2) << e.strain_rate_per_s << std::setw(8) << e.points << std::setw(20)
      << std::setprecision(2) << 100.0 * e.mean_abs_rel_error << std::setw(19)
      << 100.0 * e.max_abs_rel_error << "\n";
  }
  t << "all points: mean " << std::setprecision(2) << 100.0 * fit.mean_abs_rel_error
    << " %; worst curve mean " << 100.0 * fit.worst_curve_mean_abs_rel_error << " %\n";
  return t.str();
}

std::string Header(const Arguments& a, const FitResult& fit) {
  std::ostringstream h;
  h << "Flow law calibrated by forge-calibrate (replay/calibrate); generated, do not edit.\n"
    << "command: forge-calibrate --curves " << a.curves << " --law " << a.law << " --out " << a.out
    << " --min-strain " << a.min_strain << " --objective " << a.objective << "\n"
    << "method: " << fit.method << "\n"
    << "Levenberg-Marquardt status " << fit.lm_status << ", " << fit.function_evaluations
    << " function evaluations\n"
    << "relative stress error |sigma_model/sigma_measured - 1| per curve, over the points with\n"
    << "true strain >= " << a.min_strain << " (below it the curves climb the elastic line):\n"
    << ErrorTable(fit);
  return h.str();
}

nlohmann::json Report(const Arguments& a, const FitResult& fit) {
  nlohmann::json curves = nlohmann::json::array();
  for (const CurveError& e : fit.curves) {
    curves.push_back({{"temperature_K", e.temperature_K},
                      {"strain_rate_per_s", e.strain_rate_per_s},
                      {"points", e.points},
                      {"mean_abs_rel_error_percent", 100.0 * e.mean_abs_rel_error},
                      {"max_abs_rel_error_percent", 100.0 * e.max_abs_rel_error}});
  }
  return {{"law", std::string(LawName(fit.kind))},
          {"curves_file", a.curves},
          {"min_strain", a.min_strain},
          {"objective", a.objective},
          {"method", fit.method},
          {"levenberg_marquardt_status", fit.lm_status},
          {"function_evaluations", fit.function_evaluations},
          {"mean_abs_rel_error_percent", 100.0 * fit.mean_abs_rel_error},
          {"worst_curve_mean_abs_rel_error_percent", 100.0 * fit.worst_curve_mean_abs_rel_error},
          {"curves", curves}};
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path + ": cannot write the file");
}

int Run(const Arguments& a) {
  const LawKind kind = ParseLawName(a.law);
  const std::vector<FlowCurve> curves = ReadFlowCurves(a.curves);
  FitOptions options;
  options.min_strain = a.min_strain;
  options.objective = a.objective == "squares" ? Objective::kSquares : Objective::kAbsolute;
  const FitResult fit = FitFlowLaw(kind, curves, options);
  const std::string toml = FlowLawToml(fit.law, Header(a, fit));
  // The file must give back the stresses just reported: read it again and compare.
  const std::vector<CurveError> again =
      CurveErrors(ParseFlowLawToml(toml, a.out), curves, a.min_strain);
  for (std::size_t i = 0; i < again.size(); ++i) {
    if (std::abs(again[i].mean_abs_rel_error - fit.curves[i].mean_abs_rel_error) > 1.0e-9) {
      throw std::runtime_error("the TOML written does not reproduce the fit (curve " +
                               std::to_string(i) + "); not writing " + a.out);
    }
  }
  WriteText(a.out, toml);
  if (!a.report.empty()) WriteText(a.report, Report(a, fit).dump(2) + "\n");
  std::cout << LawName(kind) << " on " << a.curves << " (" << curves.size() << " curves)\n"
            << ErrorTable(fit);
  return 0;
}

}  // namespace
}  // namespace forgetwin::replay

int main(int argc, char** argv) {
  using forgetwin::replay::Arguments;
  Arguments a;
  CLI::App app{"Fit a hot-working flow law to measured flow curves; write a TOML material block"};
  app.add_option("--curves", a.curves,
                 "flow-curve CSV: temperature_K,strain_rate_per_s,true_strain,true_stress_MPa")
      ->required();
  app.add_option("--law", a.law, "johnson-cook, hensel-spittel or zener-hollomon")
      ->required()
      ->check(CLI::IsMember({"johnson-cook", "hensel-spittel", "zener-hollomon"}));
  app.add_option("--out", a.out, "TOML file to write ([material.flow_law])")->required();
  app.add_option("--report", a.report, "JSON file to write with the per-curve error table");
  app.add_option("--min-strain", a.min_strain,
                 "points below this true strain are not fitted (elastic rise)")
      ->check(CLI::Range(0.0, 0.5));
  app.add_option("--objective", a.objective,
                 "absolute: minimise the sum of absolute relative errors (the reported figure; "
                 "default); squares: the sum of their squares")
      ->check(CLI::IsMember({"absolute", "squares"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return forgetwin::replay::Run(a);
  } catch (const forgetwin::replay::FlowCurveError& e) {
    std::cerr << "forge-calibrate: " << e.what() << "\n";
    return forgetwin::replay::kBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "forge-calibrate: " << e.what() << "\n";
    return forgetwin::replay::kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "forge-calibrate: " << e.what() << "\n";
    return 1;
  }
}
