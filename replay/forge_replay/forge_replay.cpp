#include "replay/forge_replay/forge_replay.hpp"

#include <stdexcept>
#include <system_error>

#include "replay/forge_replay/outputs.hpp"
#include "replay/forge_replay/report_svg.hpp"
#include "solver/sim/case.hpp"

namespace forgetwin::replay {
namespace {

void MakeDirectory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw std::runtime_error(dir.string() + ": cannot create the output directory (" +
                             ec.message() + ")");
  }
}

}  // namespace

ReplayResult ReplayToDirectory(const std::filesystem::path& case_path,
                               const std::filesystem::path& log_path,
                               const std::filesystem::path& out_dir, const ReplayOptions& options) {
  const sim::Case press_case = sim::ReadCase(case_path);
  ReplayResult result;
  const std::vector<lcmt_press_measurement> measurements =
      ReadMeasurements(log_path, &result.empty_cells);
  MakeDirectory(out_dir);
  result.case_name = press_case.name;
  result.log_name = log_path.filename().string();
  TwinOutputLog log(out_dir / "predictions.lcmlog");
  try {
    result.run = RunReplay(press_case.press, measurements, &log,
                           ReplayTwinConfig(press_case, options.estimator));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(case_path.string() + ": " + e.what());
  }
  log.Close();
  const sim::FlowStressBand* band =
      press_case.flow_stress_band ? &*press_case.flow_stress_band : nullptr;
  result.accuracy = ComputeAccuracy(result.run, {}, band);
  WriteTextFile(out_dir / "predictions.csv",
                FormatPredictionsCsv(result.run.rows, result.run.estimated));
  WriteTextFile(out_dir / "accuracy.json",
                FormatAccuracyJson(result.accuracy, result.case_name, result.log_name));
  const ReportInfo info{.case_name = result.case_name,
                        .log_name = result.log_name,
                        .billet_radius_m = press_case.press.billet.radius,
                        .billet_height_m = press_case.press.billet.height,
                        .band = press_case.flow_stress_band};
  WriteTextFile(out_dir / "report.svg", ReportSvg(result.run.rows, result.accuracy, info));
  return result;
}

}  // namespace forgetwin::replay
