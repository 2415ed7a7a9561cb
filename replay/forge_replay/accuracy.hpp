// Accuracy of a replay against the press's measured load (issue 7), over the compression window:
// the samples where the ram moves down (measured ram position above that of the previous
// accepted sample), the measured load is above load_fraction of its maximum over the log, and
// the twin accepted the sample and predicted it. Relative error of one sample, eq. (1):
//   e = (F_pred - F_meas) / F_meas
// so a model 2.5x too soft gives e = 1/2.5 - 1 = -0.6.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "replay/forge_replay/replay_run.hpp"
#include "solver/sim/material_toml.hpp"

namespace forgetwin::replay {

struct AccuracyConfig {
  double load_fraction = 0.05;  // window: measured load above this x its maximum, 1
};

// The estimator's answer on one stroke (replays with the estimator on): at 30 % height reduction
// (the check point) and at the stroke's deepest sample; the forecast made at 20 %; the
// corrected load's error over the stroke's compression window.
struct StrokeEstimate {
  std::int32_t stroke = 0;  // 1
  double mu_at_30 = 0, mu_sigma_at_30 = 0, dT_at_30_K = 0, dT_sigma_at_30_K = 0;
  double mu_at_end = 0, mu_sigma_at_end = 0, dT_at_end_K = 0, dT_sigma_at_end_K = 0;
  double forecast_at_20_kN = 0, forecast_sigma_at_20_kN = 0;  // for the forecast stroke, kN
  double final_load_kN = 0;             // measured at the deepest sample of the stroke, kN
  double forecast_error = 0;            // forecast_at_20 / final - 1, 1
  double corrected_mean_abs_error = 0;  // mean |corrected / measured - 1| in the window, 1
  std::int32_t alarms = 0;              // OR of the stroke's alarm bits
};

struct Accuracy {
  double mean_abs_rel_error = 0;      // mean |e| over the window, 1 (0.05 = 5 %); NaN if empty
  double max_rel_error = 0;           // max |e| over the window, 1; NaN if empty
  double mean_signed_rel_error = 0;   // mean e, 1 (negative: the model is too soft); NaN if empty
  double rms_error_kN = 0;            // RMS of F_pred - F_meas, kN; NaN if empty
  double max_measured_load_kN = 0;    // largest measured load of an accepted sample, kN
  double load_threshold_kN = 0;       // window threshold, load_fraction x the maximum, kN
  std::int64_t samples = 0;           // input samples, 1
  std::int64_t samples_used = 0;      // samples in the window, 1
  std::int64_t samples_accepted = 0;  // by the twin: samples - the rejected ones, 1
  // reason -> count, the twin's validator counters in a fixed order: nan, out_of_range,
  // time_backwards, duplicate, glitch, bad_fingerprint (whole samples).
  std::vector<std::pair<std::string, std::int64_t>> samples_rejected;
  // Values dropped from accepted samples (load, temperatures), reason -> count: nan,
  // out_of_range; and missing, those the source flagged invalid.
  std::vector<std::pair<std::string, std::int64_t>> values_dropped;
  std::int64_t sequence_gaps = 0;  // dropouts the twin saw, 1
  std::int64_t stale_events = 0;   // times the input went stale, 1
  // With the case's flow-stress band (sim::FlowStressBand, from forge-calibrate's
  // cross-validation): the 1-sigma band of the predicted load, F_pred (1 +- u(eps_p)) at the
  // model's mean plastic strain eps_p (the load of a uniformly compressed rigid-plastic billet is
  // proportional to its flow stress, so the relative band carries over); NaN without a band.
  double band_coverage = std::numeric_limits<double>::quiet_NaN();  // fraction of the window
                                                                    // with |F_meas - F_pred| <=
                                                                    // u F_pred, 1
  double mean_band_relative_sigma = std::numeric_limits<double>::quiet_NaN();  // mean u, 1
  std::vector<StrokeEstimate> estimates;  // with the estimator only
};

// Per stroke with estimates, in stroke order; NaN where a stroke did not reach 20 % or 30 %.
std::vector<StrokeEstimate> StrokeEstimates(const ReplayRun& run, const std::vector<bool>& window);

// True for each row of `rows` inside the compression window.
std::vector<bool> CompressionWindow(const std::vector<ReplayRow>& rows,
                                    const AccuracyConfig& config = {});

// The relative 1-sigma half-width u of the predicted load on `row` (the band at its mean plastic
// strain); NaN without a prediction.
double BandRelativeSigma(const sim::FlowStressBand& band, const ReplayRow& row);

// `band` may be null (the case has none): the band figures are then NaN.
Accuracy ComputeAccuracy(const ReplayRun& run, const AccuracyConfig& config = {},
                         const sim::FlowStressBand* band = nullptr);

}  // namespace forgetwin::replay
