#include "replay/calibrate/flow_curves.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>
#include <system_error>

namespace forgetwin::replay {
namespace {

constexpr std::size_t kColumns = 4;
constexpr std::array<std::string_view, kColumns> kHeader = {"temperature_K", "strain_rate_per_s",
                                                            "true_strain", "true_stress_MPa"};
constexpr std::array<std::string_view, kColumns> kExpected = {
    "a temperature > 0 in K", "a strain rate > 0 in 1/s", "a true strain >= 0",
    "a true stress >= 0 in MPa"};

// One comma-separated field: its text without surrounding blanks and its 1-based character
// column in the line.
struct Field {
  std::string_view text;
  std::size_t column{};
};

std::string_view Trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<Field> SplitFields(std::string_view line) {
  std::vector<Field> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::string_view raw = line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    const std::size_t lead = raw.find_first_not_of(" \t");
    fields.push_back({Trim(raw), start + 1 + (lead == std::string_view::npos ? 0 : lead)});
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

// "file:line:column: " prefix of every message, in the format compilers and editors know.
std::string Where(const std::string& source, std::size_t line, std::size_t column) {
  std::ostringstream out;
  out << source << ":" << line << ":" << column << ": ";
  return out.str();
}

[[noreturn]] void FieldError(const std::string& source, std::size_t line, std::size_t index,
                             const Field& field, const std::string& problem) {
  std::ostringstream out;
  out << Where(source, line, field.column) << "column " << index + 1 << " (" << kHeader[index]
      << "): '" << field.text << "' " << problem << "; expected " << kExpected[index];
  throw FlowCurveError(out.str());
}

double ParseValue(const std::string& source, std::size_t line, std::size_t index,
                  const Field& field) {
  if (field.text.empty()) FieldError(source, line, index, field, "is empty");
  double value{};
  const char* begin = field.text.data();
  const char* end = begin + field.text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc{} || ptr != end) FieldError(source, line, index, field, "is not a number");
  if (!std::isfinite(value)) FieldError(source, line, index, field, "is not finite");
  const bool positive_required = index < 2;
  if (positive_required ? !(value > 0.0) : !(value >= 0.0)) {
    FieldError(source, line, index, field, "is out of range");
  }
  return value;
}

void CheckHeader(const std::string& source, std::size_t line, std::string_view text) {
  const std::vector<Field> fields = SplitFields(text);
  for (std::size_t i = 0; i < kColumns; ++i) {
    if (i >= fields.size() || fields[i].text != kHeader[i]) {
      std::ostringstream out;
      const std::size_t column = i < fields.size() ? fields[i].column : text.size() + 1;
      out << Where(source, line, column) << "header column " << i + 1 << " is '"
          << (i < fields.size() ? fields[i].text : std::string_view{}) << "'; expected '"
          << kHeader[i] << "' (header: temperature_K,strain_rate_per_s,true_strain,"
          << "true_stress_MPa)";
      throw FlowCurveError(out.str());
    }
  }
  if (fields.size() > kColumns) {
    std::ostringstream out;
    out << Where(source, line, fields[kColumns].column) << "header has " << fields.size()
        << " columns; expected " << kColumns;
    throw FlowCurveError(out.str());
  }
}

// Starts a new curve or appends to the current one; a (T, rate) pair seen before in an ended
// curve is an error (the points of a curve must be consecutive).
void AddPoint(std::vector<FlowCurve>& curves, const std::string& source, std::size_t line,
              const std::vector<Field>& fields, const std::array<double, kColumns>& v) {
  const bool same = !curves.empty() && curves.back().temperature_K == v[0] &&
                    curves.back().strain_rate_per_s == v[1];
  if (!same) {
    for (const FlowCurve& c : curves) {
      if (c.temperature_K == v[0] && c.strain_rate_per_s == v[1]) {
        std::ostringstream out;
        out << Where(source, line, fields[0].column) << "the curve at " << v[0] << " K, " << v[1]
            << " 1/s started at line " << c.first_line
            << " and ended before this line; expected the points of a curve on consecutive rows";
        throw FlowCurveError(out.str());
      }
    }
    curves.push_back({v[0], v[1], {}, {}, line});
  }
  FlowCurve& curve = curves.back();
  if (!curve.true_strain.empty() && !(v[2] > curve.true_strain.back())) {
    FieldError(source, line, 2, fields[2],
               "does not exceed the previous strain of its curve (" +
                   std::to_string(curve.true_strain.back()) + ")");
  }
  curve.true_strain.push_back(v[2]);
  curve.true_stress_Pa.push_back(v[3] * 1.0e6);  // MPa -> Pa
}

}  // namespace

std::vector<FlowCurve> ParseFlowCurves(std::istream& in, const std::string& source_name) {
  std::vector<FlowCurve> curves;
  std::string raw;
  std::size_t line = 0;
  bool header_seen = false;
  while (std::getline(in, raw)) {
    ++line;
    const std::string_view text = Trim(raw);
    if (text.empty() || text.front() == '#') continue;
    if (!header_seen) {
      CheckHeader(source_name, line, raw);
      header_seen = true;
      continue;
    }
    const std::vector<Field> fields = SplitFields(raw);
    if (fields.size() != kColumns) {
      std::ostringstream out;
      const std::size_t column =
          fields.size() > kColumns ? fields[kColumns].column : raw.size() + 1;
      out << Where(source_name, line, column) << "row has " << fields.size()
          << " columns; expected " << kColumns
          << " (temperature_K,strain_rate_per_s,true_strain,true_stress_MPa)";
      throw FlowCurveError(out.str());
    }
    std::array<double, kColumns> values{};
    for (std::size_t i = 0; i < kColumns; ++i) {
      values[i] = ParseValue(source_name, line, i, fields[i]);
    }
    AddPoint(curves, source_name, line, fields, values);
  }
  if (curves.empty()) {
    throw FlowCurveError(source_name + ":" + std::to_string(line) +
                         ":1: " + (header_seen ? "no data rows" : "no header") +
                         "; expected the header temperature_K,strain_rate_per_s,true_strain,"
                         "true_stress_MPa and at least one row");
  }
  return curves;
}

std::vector<FlowCurve> ReadFlowCurves(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    throw FlowCurveError(path.string() +
                         ": cannot open the file; expected a readable flow-curve CSV file");
  }
  return ParseFlowCurves(in, path.string());
}

}  // namespace forgetwin::replay
