// The replay's text outputs: predictions.csv (one row per input sample) and accuracy.json.
// Numbers are printed with fixed formats (%.6f, %.9g; a non-finite value as "nan") so that the
// same rows give the same bytes.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "replay/forge_replay/accuracy.hpp"
#include "replay/forge_replay/replay_run.hpp"

namespace forgetwin::replay {

// Header of predictions.csv (no trailing newline).
inline constexpr const char* kPredictionsHeader =
    "time_s,ram_position_mm,measured_load_kN,predicted_load_kN,residual_kN,true_strain,"
    "mean_plastic_strain,max_plastic_strain,predicted_temperature_C,sample_status";

// The columns added to it when the estimator ran (twin/estimator.hpp), NaN outside a stroke.
inline constexpr const char* kEstimateHeader =
    ",estimate_stroke_mm,friction,friction_sigma,temperature_offset_K,temperature_offset_sigma_K,"
    "corrected_load_kN,corrected_sigma_kN,forecast_load_kN,forecast_sigma_kN,capacity_stroke_mm,"
    "alarms";

// The text of predictions.csv: the header and one line per row, with the estimate's columns
// when `estimates`. Units as in the header: s, mm, kN, 1, C, K.
std::string FormatPredictionsCsv(const std::vector<ReplayRow>& rows, bool estimates = false);

// The text of accuracy.json (keys in a fixed order; NaN as null).
std::string FormatAccuracyJson(const Accuracy& accuracy, const std::string& case_name,
                               const std::string& log_name);

// Writes `text` to `path` (replacing it). Throws std::runtime_error naming the path on failure.
void WriteTextFile(const std::filesystem::path& path, const std::string& text);

}  // namespace forgetwin::replay
