// forge-replay's work, as a library (ft_replay): read a case and a press log, replay the log
// through the twin (replay_run.hpp), and write DIR/predictions.csv, DIR/predictions.lcmlog,
// DIR/accuracy.json and DIR/report.svg. No clock here: the program times it.
#pragma once

#include <filesystem>
#include <string>

#include "replay/forge_replay/accuracy.hpp"
#include "replay/forge_replay/replay_run.hpp"
#include "solver/sim/case.hpp"

namespace forgetwin::replay {

struct ReplayResult {
  std::string case_name;  // the case file's stem
  std::string log_name;   // the log's file name
  ReplayRun run;
  Accuracy accuracy;
  std::size_t empty_cells = 0;  // empty CSV cells read as missing values
};

// What forge-replay's command line sets beyond the case.
struct ReplayOptions {
  twin::EstimatorOptions estimator;  // the estimator of friction and billet temperature
};

// Throws std::runtime_error naming the file (and line and column) on a bad case or log, or an
// output that cannot be written; creates `out_dir` if needed.
ReplayResult ReplayToDirectory(const std::filesystem::path& case_path,
                               const std::filesystem::path& log_path,
                               const std::filesystem::path& out_dir,
                               const ReplayOptions& options = {});

}  // namespace forgetwin::replay
