#include "replay/forge_replay/replay_run.hpp"

#include <algorithm>
#include <limits>

#include "replay/presslog/csv_reader.hpp"
#include "twin/estimator.hpp"
#include "twin/measurement_conversion.hpp"

namespace forgetwin::replay {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The rejection reason of a sample that moved one of the validator's reject counters.
SampleStatus RejectedStatus(const twin::ValidatorCounts& before,
                            const twin::ValidatorCounts& after) {
  if (after.rejected_time_backwards != before.rejected_time_backwards) {
    return SampleStatus::kTimeBackwards;
  }
  if (after.rejected_duplicate != before.rejected_duplicate) return SampleStatus::kDuplicate;
  if (after.rejected_glitch != before.rejected_glitch) return SampleStatus::kGlitch;
  if (after.rejected_out_of_range != before.rejected_out_of_range) {
    return SampleStatus::kOutOfRange;
  }
  if (after.rejected_bad_fingerprint != before.rejected_bad_fingerprint) {
    return SampleStatus::kBadFingerprint;
  }
  return SampleStatus::kNaN;
}

// An accepted sample: predicted, out of a stroke, or failed; a dropped value moves dropped_nan
// or dropped_out_of_range.
SampleStatus AcceptedStatus(const twin::TwinCore& core, const twin::ValidatorCounts& before) {
  const twin::Phase phase = core.phase();
  if (phase == twin::Phase::kWaiting || phase == twin::Phase::kApproach) {
    return SampleStatus::kApproach;
  }
  if (core.prediction().solver_status == lcmt_twin_prediction::SOLVER_FAILED) {
    return SampleStatus::kNoPrediction;
  }
  const twin::ValidatorCounts& after = core.counts();
  if (after.dropped_nan != before.dropped_nan ||
      after.dropped_out_of_range != before.dropped_out_of_range) {
    return SampleStatus::kValueDropped;
  }
  if (after.missing_load != before.missing_load) return SampleStatus::kMissingLoad;
  return SampleStatus::kOk;
}

double Valid(const lcmt_press_measurement& m, std::int16_t bit, double value) {
  return (m.validity & bit) != 0 ? value : kNaN;
}

ReplayRow RowFor(const lcmt_press_measurement& m) {
  ReplayRow row;
  row.time_s = twin::UtimeToTime(m.utime);
  row.ram_position_m = Valid(m, lcmt_press_measurement::VALID_RAM_POSITION, m.ram_position_m);
  row.measured_load_N = Valid(m, lcmt_press_measurement::VALID_LOAD, m.measured_load_N);
  row.predicted_load_N = row.residual_N = row.true_strain = kNaN;
  row.mean_plastic_strain = row.max_plastic_strain = row.predicted_temperature_K = kNaN;
  row.estimate_stroke_m = row.friction = row.friction_sigma = kNaN;
  row.temperature_offset_K = row.temperature_offset_sigma_K = kNaN;
  row.corrected_load_N = row.corrected_sigma_N = row.forecast_load_N = kNaN;
  row.forecast_sigma_N = row.capacity_stroke_m = kNaN;
  return row;
}

void FillEstimate(const lcmt_twin_estimate& e, ReplayRow& row) {
  row.has_estimate = true;
  row.estimate_stroke_m = e.stroke_m;
  row.friction = e.friction_coefficient;
  row.friction_sigma = e.friction_sigma;
  row.temperature_offset_K = e.temperature_offset_K;
  row.temperature_offset_sigma_K = e.temperature_offset_sigma_K;
  row.corrected_load_N = e.corrected_load_N;
  row.corrected_sigma_N = e.corrected_load_sigma_N;
  row.forecast_load_N = e.forecast_load_N;
  row.forecast_sigma_N = e.forecast_load_sigma_N;
  row.capacity_stroke_m = e.capacity_stroke_m;
  row.alarms = e.alarms;
}

void FillPrediction(const lcmt_twin_prediction& p, ReplayRow& row) {
  row.predicted_load_N = p.predicted_load_N;
  row.residual_N = row.measured_load_N - p.predicted_load_N;
  row.true_strain = p.true_strain;
  row.mean_plastic_strain = p.mean_plastic_strain;
  row.max_plastic_strain = p.max_plastic_strain;
  row.predicted_temperature_K = p.predicted_billet_temperature_K;
}

}  // namespace

const char* ToString(SampleStatus status) {
  switch (status) {
    case SampleStatus::kOk:
      return "ok";
    case SampleStatus::kValueDropped:
      return "value_dropped";
    case SampleStatus::kMissingLoad:
      return "missing_load";
    case SampleStatus::kApproach:
      return "approach";
    case SampleStatus::kNoPrediction:
      return "no_prediction";
    case SampleStatus::kNaN:
      return "nan";
    case SampleStatus::kOutOfRange:
      return "out_of_range";
    case SampleStatus::kTimeBackwards:
      return "time_backwards";
    case SampleStatus::kDuplicate:
      return "duplicate";
    case SampleStatus::kGlitch:
      return "glitch";
    case SampleStatus::kBadFingerprint:
      return "bad_fingerprint";
  }
  return "unknown";
}

bool HasPrediction(SampleStatus status) {
  return status == SampleStatus::kOk || status == SampleStatus::kValueDropped ||
         status == SampleStatus::kMissingLoad;
}

std::vector<lcmt_press_measurement> ReadCsvMeasurements(const std::filesystem::path& log,
                                                        std::size_t* empty_cells) {
  presslog::CsvReadCounts counts;
  const std::vector<twin::PressSample> samples = presslog::ReadPressCsv(log, &counts);
  if (empty_cells) *empty_cells = counts.empty_cells;
  std::vector<lcmt_press_measurement> out;
  out.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    out.push_back(twin::ToMeasurement(samples[i], static_cast<std::int64_t>(i)));
  }
  return out;
}

twin::TwinConfig ReplayTwinConfig(const sim::Case& press_case,
                                  const twin::EstimatorOptions& estimator) {
  twin::TwinConfig config;
  config.scalar = press_case.scalar;
  config.estimator = twin::EstimatorConfigFor(estimator, press_case.run.end_stroke,
                                              press_case.press.billet.DieGap());
  return config;
}

ReplayRun RunReplay(const solver::PressConfig<double>& press,
                    const std::vector<lcmt_press_measurement>& measurements, ReplayOutput* output,
                    const twin::TwinConfig& config) {
  twin::TwinCore core(press, config);
  ReplayRun run;
  run.rows.reserve(measurements.size());
  std::int64_t press_utime = measurements.empty() ? 0 : measurements.front().utime;
  for (const lcmt_press_measurement& m : measurements) {
    const twin::ValidatorCounts before = core.counts();
    const bool accepted = core.Process(m);
    ReplayRow row = RowFor(m);
    row.stroke = core.status().stroke;
    row.status = accepted ? AcceptedStatus(core, before) : RejectedStatus(before, core.counts());
    if (HasPrediction(row.status)) FillPrediction(core.prediction(), row);
    if (accepted && core.estimate_ready()) FillEstimate(core.estimate(), row);
    run.rows.push_back(row);
    // The press clock as the twin sees it: a sample out of order does not turn it back.
    press_utime = std::max(press_utime, m.utime);
    if (output != nullptr) output->WriteReady(core, press_utime);
  }
  core.Stop("end of log");
  if (output != nullptr) output->WriteStatus(core, press_utime);
  run.counts = core.counts();
  run.die_gap_m = press.billet.DieGap();
  run.estimated = config.estimator.enabled;
  run.forecast_stroke_m = config.estimator.forecast_stroke_m;
  if (!run.rows.empty()) {
    run.first_time_s = run.rows.front().time_s;
    run.last_time_s = twin::UtimeToTime(press_utime);
  }
  return run;
}

}  // namespace forgetwin::replay
