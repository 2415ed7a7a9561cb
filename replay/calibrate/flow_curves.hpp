// Reader of measured flow curves (the CSV format of ../shared/data/README.md):
//   temperature_K,strain_rate_per_s,true_strain,true_stress_MPa
// one row per point, the points of one curve (constant temperature and strain rate) on
// consecutive rows in increasing strain. Lines starting with '#' and blank lines are skipped.
#pragma once

#include <cstddef>
#include <filesystem>
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

namespace forgetwin::replay {

// One isothermal, constant-rate true stress - true strain curve.
struct FlowCurve {
  double temperature_K{};              // K, test temperature
  double strain_rate_per_s{};          // 1/s, true strain rate
  std::vector<double> true_strain;     // 1, increasing
  std::vector<double> true_stress_Pa;  // Pa, compression positive (the file holds MPa)
  std::size_t first_line{};            // 1-based line of the curve's first point in its file
};

// Malformed input: the message names the file, line, column, value and what was expected.
class FlowCurveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses flow curves from `in`; `source_name` (the file name) goes into error messages.
// Throws FlowCurveError on any malformed line, non-finite or out-of-range value, a strain that
// does not increase along a curve, or a (temperature, rate) pair that reappears after its curve
// ended.
std::vector<FlowCurve> ParseFlowCurves(std::istream& in, const std::string& source_name);

// Opens and parses `path`; throws FlowCurveError also when the file cannot be opened.
std::vector<FlowCurve> ReadFlowCurves(const std::filesystem::path& path);

}  // namespace forgetwin::replay
