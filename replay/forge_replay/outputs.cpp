#include "replay/forge_replay/outputs.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace forgetwin::replay {
namespace {

constexpr double kZeroCelsius_K = 273.15;

// `value` with a printf format, "nan" when it is not finite (glibc would print "-nan" too).
void Append(std::string& out, const char* format, double value) {
  if (!std::isfinite(value)) {
    out += "nan";
    return;
  }
  char text[64];
  const int n = std::snprintf(text, sizeof text, format, value);
  out.append(text, static_cast<std::size_t>(n));
}

void AppendEstimate(std::string& out, const ReplayRow& r) {
  const double values[] = {r.estimate_stroke_m * 1e3,
                           r.friction,
                           r.friction_sigma,
                           r.temperature_offset_K,
                           r.temperature_offset_sigma_K,
                           r.corrected_load_N * 1e-3,
                           r.corrected_sigma_N * 1e-3,
                           r.forecast_load_N * 1e-3,
                           r.forecast_sigma_N * 1e-3,
                           r.capacity_stroke_m * 1e3};
  for (const double v : values) {
    out += ',';
    Append(out, "%.6f", v);
  }
  out += ',';
  out += std::to_string(r.alarms);
}

void AppendRow(std::string& out, const ReplayRow& r, bool estimates) {
  Append(out, "%.6f", r.time_s);
  out += ',';
  Append(out, "%.6f", r.ram_position_m * 1e3);
  out += ',';
  Append(out, "%.6f", r.measured_load_N * 1e-3);
  out += ',';
  Append(out, "%.6f", r.predicted_load_N * 1e-3);
  out += ',';
  Append(out, "%.6f", r.residual_N * 1e-3);
  out += ',';
  Append(out, "%.9g", r.true_strain);
  out += ',';
  Append(out, "%.9g", r.mean_plastic_strain);
  out += ',';
  Append(out, "%.9g", r.max_plastic_strain);
  out += ',';
  Append(out, "%.6f", r.predicted_temperature_K - kZeroCelsius_K);
  out += ',';
  out += ToString(r.status);
  if (estimates) AppendEstimate(out, r);
  out += '\n';
}

nlohmann::ordered_json Number(double value) {
  return std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::string FormatPredictionsCsv(const std::vector<ReplayRow>& rows, bool estimates) {
  std::string out = kPredictionsHeader;
  if (estimates) out += kEstimateHeader;
  out += '\n';
  out.reserve(out.size() + rows.size() * (estimates ? 256 : 128));
  for (const ReplayRow& r : rows)
    AppendRow(out, r, estimates);
  return out;
}

std::string FormatAccuracyJson(const Accuracy& a, const std::string& case_name,
                               const std::string& log_name) {
  nlohmann::ordered_json j;
  j["case"] = case_name;
  j["log"] = log_name;
  j["mean_abs_rel_error"] = Number(a.mean_abs_rel_error);
  j["max_rel_error"] = Number(a.max_rel_error);
  j["mean_signed_rel_error"] = Number(a.mean_signed_rel_error);
  j["rms_error_kN"] = Number(a.rms_error_kN);
  j["samples"] = a.samples;
  j["samples_used"] = a.samples_used;
  nlohmann::ordered_json rejected = nlohmann::ordered_json::object();
  for (const auto& [reason, count] : a.samples_rejected)
    rejected[reason] = count;
  j["samples_rejected"] = rejected;
  j["samples_accepted"] = a.samples_accepted;
  nlohmann::ordered_json dropped = nlohmann::ordered_json::object();
  for (const auto& [reason, count] : a.values_dropped)
    dropped[reason] = count;
  j["values_dropped"] = dropped;
  j["sequence_gaps"] = a.sequence_gaps;
  j["stale_events"] = a.stale_events;
  j["max_measured_load_kN"] = Number(a.max_measured_load_kN);
  j["load_threshold_kN"] = Number(a.load_threshold_kN);
  j["flow_stress_band_coverage"] = Number(a.band_coverage);
  j["mean_flow_stress_band_relative_sigma"] = Number(a.mean_band_relative_sigma);
  if (!a.estimates.empty()) {
    nlohmann::ordered_json strokes = nlohmann::ordered_json::array();
    for (const StrokeEstimate& e : a.estimates) {
      nlohmann::ordered_json s;
      s["stroke"] = e.stroke;
      s["friction_at_30_percent"] = Number(e.mu_at_30);
      s["friction_sigma_at_30_percent"] = Number(e.mu_sigma_at_30);
      s["temperature_offset_at_30_percent_K"] = Number(e.dT_at_30_K);
      s["temperature_offset_sigma_at_30_percent_K"] = Number(e.dT_sigma_at_30_K);
      s["friction_at_end"] = Number(e.mu_at_end);
      s["friction_sigma_at_end"] = Number(e.mu_sigma_at_end);
      s["temperature_offset_at_end_K"] = Number(e.dT_at_end_K);
      s["temperature_offset_sigma_at_end_K"] = Number(e.dT_sigma_at_end_K);
      s["forecast_at_20_percent_kN"] = Number(e.forecast_at_20_kN);
      s["forecast_sigma_at_20_percent_kN"] = Number(e.forecast_sigma_at_20_kN);
      s["final_load_kN"] = Number(e.final_load_kN);
      s["forecast_rel_error"] = Number(e.forecast_error);
      s["corrected_mean_abs_rel_error"] = Number(e.corrected_mean_abs_error);
      s["alarms"] = e.alarms;
      strokes.push_back(s);
    }
    j["estimates"] = strokes;
  }
  return j.dump(2) + "\n";
}

void WriteTextFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": cannot write the file");
}

}  // namespace forgetwin::replay
