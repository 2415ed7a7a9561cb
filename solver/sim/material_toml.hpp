// The [material.flow_law] block of a case file: written by forge-calibrate (replay/calibrate),
// read back by the case reader (solver/sim/case.hpp), inline or from a material file. One reader
// for both, so that a material file and a case file cannot disagree on a key. Every key carries
// its unit in its name (MPa, K, 1/s, J/mol, C) or is dimensionless; the solver's structs are in SI
// (Pa), the conversion happens here.
//
//   [material.flow_law]
//   law = "johnson-cook" | "hensel-spittel" | "zener-hollomon" | "tabulated"
//   ...the law's keys, all required, none other accepted (a key the reader ignored would be a
//   parameter without effect)...
//
// law = "tabulated" (solver::TabulatedFlowParams) takes the table itself:
//   temperatures_K = [573.0, 623.0]        # K, > 0, strictly increasing
//   strain_rates_per_s = [0.1, 1.0, 10.0]  # 1/s, > 0, strictly increasing
//   strains = [0.0, 0.01, 0.02]            # 1, >= 0, strictly increasing
//   stress_MPa = [                         # MPa, finite, >= 0
//     [..3 values..],  # row 0: 573 K, 0.1 1/s
//     [..3 values..],  # row 1: 573 K, 1 1/s
//     ...              # row i * len(strain_rates_per_s) + j: temperatures_K[i],
//   ]                  #   strain_rates_per_s[j]; one value per entry of strains
// i.e. one row per (temperature, rate) curve, temperature-major, every combination present.
// The arrays are written with the shortest decimals that read back as the same doubles; the
// stresses are divided by 1e6 on writing and multiplied on reading, and for a table that came
// from a file that pair is exact: reading, writing and reading again gives every node bit for
// bit (forge-calibrate passes its table through its own TOML for that reason).
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "solver/materials/flow_stress.hpp"

namespace forgetwin::sim {

class MaterialTomlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// TOML text of `law` as a [material.flow_law] table, after `header_comment` (each of its lines
// is written as a '#' comment). Numbers are written with 17 significant digits (the tabulated
// law's arrays with the shortest exact decimals), so that reading the text back gives the same
// stresses to the last bit or two.
std::string FlowLawToml(const solver::FlowLaw<double>& law, std::string_view header_comment);

// Reads the [material.flow_law] table of TOML `text`; `source_name` names the file in errors.
// Throws MaterialTomlError naming the file, line, key, value and what was expected.
solver::FlowLaw<double> ParseFlowLawToml(std::string_view text, const std::string& source_name);

solver::FlowLaw<double> ReadFlowLawToml(const std::filesystem::path& path);

}  // namespace forgetwin::sim
