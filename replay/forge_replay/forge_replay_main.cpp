// forge-replay: replay a logged press run through the twin and check its accuracy (issue 7).
//
//   forge-replay --case CASE.toml --log LOG --out DIR [--max-error PERCENT]
//
// LOG is a CSV press log (extension .csv) or an LCM log of lcmt_press_measurement (anything
// else, e.g. from forge-log-convert). The twin's own code runs in-process over the log as fast
// as it can, with no network; the same log gives byte-identical outputs. Writes
// DIR/predictions.csv, DIR/predictions.lcmlog, DIR/accuracy.json and DIR/report.svg, and prints
// a summary with the wall time and the real-time factor (press seconds per wall second). When the
// case's material carries a flow-stress band ([material.flow_stress_band], forge-calibrate
// --flow-stress-band), report.svg shades the 1-sigma band around the predicted load and the
// summary and accuracy.json say how much of the compression window lies inside it.
//
// Exit status: 0 when the mean absolute relative load error over the compression window is at
// most PERCENT (or --max-error is not given); 1 when it is not (or no sample was in the window);
// 2 on bad arguments or input (the message names the file, and for a CSV the line and column).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "replay/forge_replay/forge_replay.hpp"
#include "twin/estimator_cli.hpp"

namespace {

constexpr int kAccuracyNotMet = 1;
constexpr int kBadInput = 2;

struct Options {
  std::string case_path, log_path, out_dir;
  std::optional<double> max_error_percent;
  forgetwin::twin::EstimatorCli estimator;
  forgetwin::replay::ReplayOptions replay;
};

// Returns the exit status, or -1 when the arguments parsed.
int ParseArguments(CLI::App& app, Options& o, int argc, char** argv) {
  app.add_option("--case", o.case_path, "press case file (TOML, solver/sim/case.hpp)")->required();
  app.add_option("--log", o.log_path, "press log: CSV (.csv) or LCM log of press measurements")
      ->required();
  app.add_option("--out", o.out_dir, "output directory (created if needed)")->required();
  app.add_option("--max-error", o.max_error_percent,
                 "largest mean absolute relative load error accepted, % (exit 1 above it)")
      ->check(CLI::NonNegativeNumber);
  forgetwin::twin::AddEstimatorOptions(app, o.estimator);
  try {
    app.parse(argc, argv);
    o.replay.estimator = o.estimator.ToOptions();
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kBadInput;
  }
  return -1;
}

void PrintSummary(const forgetwin::replay::ReplayResult& r, double wall_s) {
  const forgetwin::replay::Accuracy& a = r.accuracy;
  std::printf("forge-replay: case %s, log %s\n", r.case_name.c_str(), r.log_name.c_str());
  std::printf("  samples %lld, used (compression window) %lld\n", static_cast<long long>(a.samples),
              static_cast<long long>(a.samples_used));
  std::printf("  accepted %lld; rejected:", static_cast<long long>(a.samples_accepted));
  for (const auto& [reason, count] : a.samples_rejected) {
    std::printf(" %s %lld", reason.c_str(), static_cast<long long>(count));
  }
  std::printf("; values dropped from accepted samples:");
  for (const auto& [reason, count] : a.values_dropped) {
    std::printf(" %s %lld", reason.c_str(), static_cast<long long>(count));
  }
  std::printf("; sequence gaps %lld, stale %lld\n", static_cast<long long>(a.sequence_gaps),
              static_cast<long long>(a.stale_events));
  if (r.empty_cells > 0) {
    std::printf("  empty cells read as missing values: %zu\n", r.empty_cells);
  }
  std::printf("  load error: mean abs %.2f %%, max %.2f %%, mean signed %+.2f %%, rms %.3f kN\n",
              a.mean_abs_rel_error * 100.0, a.max_rel_error * 100.0,
              a.mean_signed_rel_error * 100.0, a.rms_error_kN);
  if (std::isfinite(a.band_coverage)) {
    std::printf(
        "  flow-stress band (the material's cross-validation): %.1f %% of the window within 1 "
        "sigma of the predicted load, mean sigma %.1f %%\n",
        a.band_coverage * 100.0, a.mean_band_relative_sigma * 100.0);
  }
  for (const forgetwin::replay::StrokeEstimate& e : a.estimates) {
    std::printf(
        "  stroke %d estimate at 30 %%: mu %.3f +- %.3f, dT %+.1f +- %.1f K; at the end: mu %.3f "
        "+- %.3f, dT %+.1f +- %.1f K; forecast at 20 %% %.2f +- %.2f kN, final %.2f kN (%+.2f "
        "%%); corrected load error %.2f %%; alarms %d\n",
        static_cast<int>(e.stroke), e.mu_at_30, e.mu_sigma_at_30, e.dT_at_30_K, e.dT_sigma_at_30_K,
        e.mu_at_end, e.mu_sigma_at_end, e.dT_at_end_K, e.dT_sigma_at_end_K, e.forecast_at_20_kN,
        e.forecast_sigma_at_20_kN, e.final_load_kN, e.forecast_error * 100.0,
        e.corrected_mean_abs_error * 100.0, static_cast<int>(e.alarms));
  }
  const double press_s = r.run.last_time_s - r.run.first_time_s;
  std::printf("  wall time %.3f s for %.3f s of press time: %.1fx real time\n", wall_s, press_s,
              wall_s > 0.0 ? press_s / wall_s : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Replay a logged press run through the twin and check its accuracy; writes "
      "DIR/predictions.csv, "
      "DIR/predictions.lcmlog, DIR/accuracy.json and DIR/report.svg (with the 1-sigma band of the "
      "flow stress when the case material has one, [material.flow_stress_band])."};
  Options o;
  if (const int status = ParseArguments(app, o, argc, argv); status >= 0) return status;
  const auto start = std::chrono::steady_clock::now();
  forgetwin::replay::ReplayResult result;
  try {
    result = forgetwin::replay::ReplayToDirectory(o.case_path, o.log_path, o.out_dir, o.replay);
  } catch (const std::exception& e) {
    std::cerr << "forge-replay: error: " << e.what() << '\n';
    return kBadInput;
  }
  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - start;
  PrintSummary(result, wall.count());
  if (!o.max_error_percent) return 0;
  const double error_percent = result.accuracy.mean_abs_rel_error * 100.0;
  if (std::isfinite(error_percent) && error_percent <= *o.max_error_percent) return 0;
  std::printf("forge-replay: mean abs load error %.2f %% above --max-error %.2f %%\n",
              error_percent, *o.max_error_percent);
  return kAccuracyNotMet;
}
