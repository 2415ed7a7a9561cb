#include "replay/forge_replay/accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace forgetwin::replay {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool Accepted(SampleStatus s) {
  return HasPrediction(s) || s == SampleStatus::kApproach || s == SampleStatus::kNoPrediction;
}

double MaxMeasuredLoad_N(const std::vector<ReplayRow>& rows) {
  double max_load = 0;
  for (const ReplayRow& r : rows) {
    if (Accepted(r.status) && std::isfinite(r.measured_load_N)) {
      max_load = std::max(max_load, r.measured_load_N);
    }
  }
  return max_load;
}

}  // namespace

std::vector<bool> CompressionWindow(const std::vector<ReplayRow>& rows,
                                    const AccuracyConfig& config) {
  const double threshold_N = config.load_fraction * MaxMeasuredLoad_N(rows);
  std::vector<bool> in(rows.size(), false);
  bool has_previous = false;
  double previous_position_m = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ReplayRow& r = rows[i];
    if (!Accepted(r.status) || !std::isfinite(r.ram_position_m)) continue;
    const bool moving_down = has_previous && r.ram_position_m > previous_position_m;
    in[i] = moving_down && HasPrediction(r.status) && r.measured_load_N > threshold_N &&
            std::isfinite(r.predicted_load_N);
    previous_position_m = r.ram_position_m;
    has_previous = true;
  }
  return in;
}

double BandRelativeSigma(const sim::FlowStressBand& band, const ReplayRow& row) {
  return HasPrediction(row.status) ? sim::RelativeSigmaAt(band, row.mean_plastic_strain) : kNaN;
}

namespace {

// The first row of `stroke` at or past die travel `s_m` while pressing (an estimate with a
// forecast), or nullptr.
const ReplayRow* FirstAt(const std::vector<ReplayRow>& rows, std::int32_t stroke, double s_m) {
  for (const ReplayRow& r : rows) {
    if (r.stroke == stroke && r.has_estimate && std::isfinite(r.forecast_load_N) &&
        r.estimate_stroke_m >= s_m) {
      return &r;
    }
  }
  return nullptr;
}

}  // namespace

std::vector<StrokeEstimate> StrokeEstimates(const ReplayRun& run, const std::vector<bool>& window) {
  std::vector<StrokeEstimate> out;
  if (!run.estimated) return out;
  const std::vector<ReplayRow>& rows = run.rows;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].has_estimate) continue;
    const std::int32_t stroke = rows[i].stroke;
    if (!out.empty() && out.back().stroke == stroke) continue;
    StrokeEstimate e;
    e.stroke = stroke;
    const ReplayRow* at30 = FirstAt(rows, stroke, 0.3 * run.die_gap_m);
    const ReplayRow* at20 = FirstAt(rows, stroke, 0.2 * run.die_gap_m);
    const ReplayRow* deepest = nullptr;
    const ReplayRow* last_pressing = nullptr;
    double sum = 0;
    int n = 0;
    for (std::size_t k = i; k < rows.size() && (rows[k].stroke == stroke || !rows[k].has_estimate);
         ++k) {
      const ReplayRow& r = rows[k];
      if (r.stroke != stroke) continue;
      if (HasPrediction(r.status) && (!deepest || r.ram_position_m > deepest->ram_position_m)) {
        deepest = &r;
      }
      if (r.has_estimate && std::isfinite(r.forecast_load_N)) last_pressing = &r;
      e.alarms |= r.has_estimate ? r.alarms : 0;
      if (window[k] && r.has_estimate && std::isfinite(r.corrected_load_N)) {
        sum += std::abs(r.corrected_load_N / r.measured_load_N - 1.0);
        ++n;
      }
    }
    e.mu_at_30 = at30 ? at30->friction : kNaN;
    e.mu_sigma_at_30 = at30 ? at30->friction_sigma : kNaN;
    e.dT_at_30_K = at30 ? at30->temperature_offset_K : kNaN;
    e.dT_sigma_at_30_K = at30 ? at30->temperature_offset_sigma_K : kNaN;
    e.mu_at_end = last_pressing ? last_pressing->friction : kNaN;
    e.mu_sigma_at_end = last_pressing ? last_pressing->friction_sigma : kNaN;
    e.dT_at_end_K = last_pressing ? last_pressing->temperature_offset_K : kNaN;
    e.dT_sigma_at_end_K = last_pressing ? last_pressing->temperature_offset_sigma_K : kNaN;
    e.forecast_at_20_kN = at20 ? at20->forecast_load_N * 1e-3 : kNaN;
    e.forecast_sigma_at_20_kN = at20 ? at20->forecast_sigma_N * 1e-3 : kNaN;
    e.final_load_kN = deepest ? deepest->measured_load_N * 1e-3 : kNaN;
    e.forecast_error = e.forecast_at_20_kN / e.final_load_kN - 1.0;
    e.corrected_mean_abs_error = n > 0 ? sum / n : kNaN;
    out.push_back(e);
  }
  return out;
}

Accuracy ComputeAccuracy(const ReplayRun& run, const AccuracyConfig& config,
                         const sim::FlowStressBand* band) {
  Accuracy a;
  a.samples = static_cast<std::int64_t>(run.rows.size());
  a.max_measured_load_kN = MaxMeasuredLoad_N(run.rows) * 1e-3;
  a.load_threshold_kN = config.load_fraction * a.max_measured_load_kN;
  const std::vector<bool> window = CompressionWindow(run.rows, config);
  double sum_abs = 0, sum_signed = 0, sum_sq_kN2 = 0, max_abs = 0, sum_u = 0;
  std::int64_t within_band = 0;
  for (std::size_t i = 0; i < run.rows.size(); ++i) {
    if (!window[i]) continue;
    const ReplayRow& r = run.rows[i];
    const double e = (r.predicted_load_N - r.measured_load_N) / r.measured_load_N;  // eq. (1)
    const double d_kN = (r.predicted_load_N - r.measured_load_N) * 1e-3;
    sum_abs += std::abs(e);
    sum_signed += e;
    sum_sq_kN2 += d_kN * d_kN;
    max_abs = std::max(max_abs, std::abs(e));
    ++a.samples_used;
    if (band) {
      const double u = BandRelativeSigma(*band, r);
      sum_u += u;
      if (std::abs(r.measured_load_N - r.predicted_load_N) <= u * r.predicted_load_N) {
        ++within_band;
      }
    }
  }
  const double n = static_cast<double>(a.samples_used);
  const bool any = a.samples_used > 0;
  a.mean_abs_rel_error = any ? sum_abs / n : kNaN;
  a.mean_signed_rel_error = any ? sum_signed / n : kNaN;
  a.max_rel_error = any ? max_abs : kNaN;
  a.rms_error_kN = any ? std::sqrt(sum_sq_kN2 / n) : kNaN;
  if (band && any) {
    a.band_coverage = static_cast<double>(within_band) / n;
    a.mean_band_relative_sigma = sum_u / n;
  }
  a.estimates = StrokeEstimates(run, window);
  const twin::ValidatorCounts& c = run.counts;
  a.samples_rejected = {{"nan", c.rejected_nan},
                        {"out_of_range", c.rejected_out_of_range},
                        {"time_backwards", c.rejected_time_backwards},
                        {"duplicate", c.rejected_duplicate},
                        {"glitch", c.rejected_glitch},
                        {"bad_fingerprint", c.rejected_bad_fingerprint}};
  a.samples_accepted = c.accepted;
  a.values_dropped = {{"nan", c.dropped_nan},
                      {"out_of_range", c.dropped_out_of_range},
                      {"missing", c.missing_values()}};
  a.sequence_gaps = c.sequence_gaps;
  a.stale_events = c.stale_events;
  return a;
}

}  // namespace forgetwin::replay
