// The replay of one press log through the twin's own code (issue 7): every measurement of the
// log goes to twin::TwinCore::Process() in file order, in-process, as fast as the solver runs,
// with no network and no clock. The core is the live twin's, so the predictions are the live
// twin's bit for bit, and the same log gives the same rows run after run.
//
// Each input sample gives one ReplayRow: the measurement as logged, the twin's prediction when
// it accepted the sample, and a status saying which validator counter the sample moved.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "forgetwin/lcmt_press_measurement.hpp"
#include "forgetwin/lcmt_twin_estimate.hpp"
#include "solver/press/press_model.hpp"
#include "solver/sim/case.hpp"
#include "twin/input_validator.hpp"
#include "twin/twin_core.hpp"

namespace lcm {
class LogFile;
}

namespace forgetwin::replay {

// What became of one input sample.
enum class SampleStatus : std::uint8_t {
  kOk,              // accepted, prediction present, every value used
  kValueDropped,    // accepted and predicted, but a load or temperature was dropped (open
                    // thermocouple, NaN flagged valid): counted as a dropped value
  kMissingLoad,     // accepted and predicted, but the source flagged the load invalid
  kApproach,        // accepted, but the ram is not in a stroke (no contact yet, or between)
  kNoPrediction,    // accepted in a stroke, but the solver gave no valid prediction
  kNaN,             // rejected: ram position invalid or not finite
  kOutOfRange,      // rejected: ram position out of range
  kTimeBackwards,   // rejected: time earlier than the last accepted sample
  kDuplicate,       // rejected: same time or sequence as the last accepted sample
  kGlitch,          // rejected: ram jump faster than the rate limit
  kBadFingerprint,  // rejected: did not decode
};

// The name written in predictions.csv ("ok", "nan", "out_of_range", "time_backwards", ...).
const char* ToString(SampleStatus status);

// True for the statuses whose sample the twin accepted and predicted (kOk, kValueDropped,
// kMissingLoad).
bool HasPrediction(SampleStatus status);

struct ReplayRow {
  double time_s = 0;                   // press time of the sample, s
  double ram_position_m = 0;           // as logged, m (NaN if the source gave none)
  double measured_load_N = 0;          // as logged, N (NaN if none)
  double predicted_load_N = 0;         // twin's top-die load, N; NaN without a prediction
  double residual_N = 0;               // measured - predicted, N; NaN without either
  double true_strain = 0;              // ln(H0/H) of the model billet, 1; NaN without prediction
  double mean_plastic_strain = 0;      // 1; NaN without prediction
  double max_plastic_strain = 0;       // 1; NaN without prediction
  double predicted_temperature_K = 0;  // mean billet temperature of the model, K; NaN without
  std::int32_t stroke = 0;             // twin's stroke number, 1 (0 before the first contact)
  SampleStatus status = SampleStatus::kOk;
  // The estimator's answer (twin/estimator.hpp) when it is on and the sample was in a stroke;
  // NaN otherwise.
  bool has_estimate = false;
  double estimate_stroke_m = 0;                                     // die travel of the members, m
  double friction = 0, friction_sigma = 0;                          // Coulomb mu and 1 sigma, 1
  double temperature_offset_K = 0, temperature_offset_sigma_K = 0;  // K
  double corrected_load_N = 0, corrected_sigma_N = 0;               // N
  double forecast_load_N = 0, forecast_sigma_N = 0;                 // at the forecast stroke, N
  double capacity_stroke_m = 0;                                     // m, NaN when not reached
  std::int32_t alarms = 0;  // lcmt_twin_estimate::ALARM_* bits
};

struct ReplayRun {
  std::vector<ReplayRow> rows;   // one per input sample, in input order
  twin::ValidatorCounts counts;  // the twin's validator counts at the end
  double first_time_s = 0;       // press time of the first sample, s
  double last_time_s = 0;        // press time of the last sample, s (duration = last - first)
  double die_gap_m = 0;          // the case's initial die gap, m
  bool estimated = false;        // the estimator was on
  double forecast_stroke_m = 0;  // the estimator's forecast stroke, m (with the estimator)
};

// The measurements of a press log: a CSV log (extension .csv, any case; sequence = row index)
// or an LCM log of lcmt_press_measurement on presslog::kDefaultPressChannel (anything else).
// Throws std::runtime_error naming the file (and for a CSV the line and column) on bad input,
// and on a log without samples. `empty_cells`, when given, receives the number of empty CSV cells
// read as missing values.
std::vector<lcmt_press_measurement> ReadMeasurements(const std::filesystem::path& log,
                                                     std::size_t* empty_cells = nullptr);

// The CSV half of ReadMeasurements(), whatever the extension (no LCM: the bit-identity probe's).
std::vector<lcmt_press_measurement> ReadCsvMeasurements(const std::filesystem::path& log,
                                                        std::size_t* empty_cells = nullptr);

// Where RunReplay() sends the twin's messages as they become ready: TwinOutputLog writes them to
// an LCM log; the bit-identity probe (tests/replay/replay_golden_main.cpp) needs none.
class ReplayOutput {
 public:
  virtual ~ReplayOutput() = default;
  // Called after every sample with whatever the core's last call made ready.
  virtual void WriteReady(const twin::TwinCore& core, std::int64_t press_utime) = 0;
  // Called once after the core's Stop() with its final status.
  virtual void WriteStatus(const twin::TwinCore& core, std::int64_t press_utime) = 0;
};

// The twin's output messages as an LCM log (lcm::LogFile, lcm-logger's format), on the live
// twin's channels (twin::ChannelsWithPrefix(kDefaultChannelPrefix)). Messages are encoded into
// buffers sized once and written as raw bytes; each event is stamped with press time: the
// latest measurement utime the twin has seen (us), so that the log replays in press time.
class TwinOutputLog final : public ReplayOutput {
 public:
  // Throws std::runtime_error naming the path if it cannot be created.
  explicit TwinOutputLog(const std::filesystem::path& path);
  ~TwinOutputLog() override;
  TwinOutputLog(const TwinOutputLog&) = delete;
  TwinOutputLog& operator=(const TwinOutputLog&) = delete;

  // Writes whatever the core's last call made ready. Throws std::runtime_error on a failed write.
  void WriteReady(const twin::TwinCore& core, std::int64_t press_utime) override;
  // Writes the core's status unconditionally (after Stop()).
  void WriteStatus(const twin::TwinCore& core, std::int64_t press_utime) override;
  // Flushes and closes; throws std::runtime_error if that fails.
  void Close();

  std::int64_t events_written() const { return events_; }

 private:
  void WriteEvent(const std::string& channel, std::int64_t utime, const std::uint8_t* data,
                  int size);
  template <typename Message>
  void WriteMessage(const std::string& channel, std::int64_t utime, const Message& message,
                    std::vector<std::uint8_t>& buffer);

  std::filesystem::path path_;
  std::unique_ptr<lcm::LogFile> log_;
  std::string prediction_channel_, field_channel_, status_channel_, estimate_channel_;
  std::vector<std::uint8_t> prediction_buffer_, field_buffer_, status_buffer_, estimate_buffer_;
  std::int64_t events_ = 0;
};

// Replays `measurements` through a TwinCore built from `press` with `config` (by default the
// twin's default configuration, as forge-twin runs it). When `output` is given, the twin's
// messages go to it, and a final STOPPED status ("end of log"). Throws std::invalid_argument on a
// case or configuration the twin refuses.
ReplayRun RunReplay(const solver::PressConfig<double>& press,
                    const std::vector<lcmt_press_measurement>& measurements,
                    ReplayOutput* output = nullptr, const twin::TwinConfig& config = {});

// The twin's configuration for replaying `press_case` (forge-replay's): the case's scalar and
// the estimator from `estimator`, its forecast at the case's end stroke.
twin::TwinConfig ReplayTwinConfig(const sim::Case& press_case,
                                  const twin::EstimatorOptions& estimator);

}  // namespace forgetwin::replay
