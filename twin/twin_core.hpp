// The twin's core (issue 6): press measurements in, the press model advanced in step with the
// press, prediction / field / status messages out. No LCM transport, no clock, no I/O: the
// message's utime is the only time, so the same measurements give the same messages bit for bit,
// live or replayed. All memory is sized in the constructor; Process() allocates nothing.
//
// Per message:
//   validate (twin/input_validator.hpp) -> rejected: counted, the status may be due, done.
//   accepted: ram position -> filter (twin/ram_filter.hpp) -> die position and velocity
//     -> stroke recognition (twin/stroke_tracker.hpp):
//        approach starts: the model is reset to its reference state (the next billet) at the
//          latest valid billet temperature;
//        contact: a new stroke; reset again at the billet temperature measured now; the
//          stroke's time origin is the interpolated instant the die crossed 0;
//        contact, forming, retraction: the model is advanced to this sample's press time
//          (relative to the stroke's origin) with the top die moving linearly to the filtered
//          position and the dies at their latest valid measured temperatures;
//     -> prediction (always), field (every field.interval_s of press time), status (every
//        status_interval_s of press time, on every change of state and on a new kind of error).
// The model's time within a stroke is computed from utime differences only, so a stroke gives
// the same predictions wherever it falls in a log.
//
// Gaps and clock jumps (bounded cycles). An accepted sample that comes more than the validator's
// hold_s after the previous accepted one (a long gap, a DAQ pause, a forward clock jump) is not
// stepped through: the mechanical work of one cycle never exceeds about hold_s of press time.
// The rule, in the middle of a tracked stroke (contact, forming, retraction):
//   gap <= hold_s             normal: the model is advanced over the interval;
//   hold_s < gap <= max_dwell_s  a dwell: the mechanics hold (PressModel::Dwell: nothing moves)
//                             for the gap minus the last regular sample interval, the heat
//                             advances over it in dwell_heat_steps implicit steps, then the die
//                             moves to the new position over that last interval. The status of
//                             that sample says STALE, the next one the stroke's state again;
//                             the stroke continues. If the ram moved farther during the gap than
//                             the glitch rate limit allows over that interval, the billet's
//                             history is unknown: as below;
//   gap > max_dwell_s         the stroke is abandoned (the billet has long been taken out or gone
//                             cold): no predictions (SOLVER_FAILED) until the ram is next seen
//                             above the billet, whose approach loads a fresh billet as usual.
// Outside a stroke (waiting, approach) nothing is stepped, so a gap costs nothing. A contact
// right after a gap is anchored at the sample itself (not interpolated across the gap). A clock
// that restarts (runs backwards) is re-anchored by the validator and costs no step either.
#pragma once

#include <cstdarg>
#include <cstdint>
#include <memory>

#include "forgetwin/lcmt_press_measurement.hpp"
#include "forgetwin/lcmt_twin_estimate.hpp"
#include "forgetwin/lcmt_twin_field.hpp"
#include "forgetwin/lcmt_twin_prediction.hpp"
#include "forgetwin/lcmt_twin_status.hpp"
#include "solver/press/press_model.hpp"
#include "twin/estimator.hpp"
#include "twin/field_sampler.hpp"
#include "twin/input_validator.hpp"
#include "twin/ram_filter.hpp"
#include "twin/stroke_tracker.hpp"
#include "twin/twin_model.hpp"

namespace forgetwin::twin {

struct TwinConfig {
  // Ranges, hold time. Its max_ram_speed_m_per_s is the absolute cap of the glitch rate limit.
  ValidatorConfig validator;
  // Ram-position filter (twin/ram_filter.hpp). window_s = 0 (the default) makes the window the
  // time the ram needs for ram_window_travel_m at the case's ram speed: the relative velocity
  // noise left, (sigma / travel) sqrt(12 / N), is then the same for a slow and a fast press
  // sampled at proportional rates. 0.2 s for the 673 K case (2.54 mm/s), 20 ms at 25.4 mm/s.
  // position_time_constant_s = 0 (the default) is ram_tau_over_window x the window.
  RamFilterConfig filter{.window_s = 0.0, .position_time_constant_s = 0.0};
  double ram_window_travel_m = 0.5e-3;  // m
  double ram_tau_over_window = 1.0;     // 1
  FieldConfig field;
  // Glitch rate limit = min(this x the case's max ram speed, validator.max_ram_speed_m_per_s), 1.
  double glitch_speed_factor = 10.0;
  // Stroke recognition: "moving" means a filtered speed above this x the case's ram speed, 1.
  double moving_speed_fraction = 0.1;
  double status_interval_s = 1.0;  // press time between periodic status messages, s
  // Kinetic / internal energy of the billet above this: SOLVER_UNSTABLE (not quasi-static), 1.
  double max_kinetic_to_internal = 0.05;
  // Solver steps allowed per measurement; the rest waits for the next one (lag_s > 0,
  // SOLVER_BEHIND). 0 = no limit, 1.
  std::int64_t max_steps_per_sample = 0;
  // The estimator of friction and billet temperature (twin/estimator.hpp); off by default. Its
  // forecast_stroke_m must be set when it is on (forge-twin / forge-replay: the case's end).
  EstimatorConfig estimator;
  // Longest gap in the input that a stroke survives as a dwell (mechanics held, heat advanced);
  // a longer one abandons the stroke (see the header comment). A billet held 10 minutes in the
  // dies is far below its forging temperature, s.
  double max_dwell_s = 600.0;
  // Thermal steps (implicit: CVODE's BDF) over one dwell, whatever its length, 1.
  int dwell_heat_steps = 4;
  // The scalar the press model computes in (the case's [solver] scalar; twin/twin_model.hpp).
  solver::ScalarType scalar = solver::ScalarType::kDouble;
};

class TwinCore {
 public:
  // Builds the axisymmetric press model of `press` in config.scalar (allocates). Throws
  // std::invalid_argument naming the setting on a bad configuration (a billet that is not
  // axisymmetric, a bad grid).
  TwinCore(const solver::PressConfig<double>& press, const TwinConfig& config = {});

  // One decoded measurement. Returns true when it was accepted (a prediction is then ready).
  // Allocation-free. After Stop() it does nothing and returns false.
  bool Process(const lcmt_press_measurement& m);
  // A message that did not decode as lcmt_press_measurement (`bytes` long, on `channel`).
  void ProcessUndecodable(std::int64_t bytes, const char* channel);
  // Final state STOPPED with `reason` as the last error; the status is ready.
  void Stop(const char* reason);

  // What the last call filled (each message is a long-lived member, overwritten per call).
  bool prediction_ready() const { return prediction_ready_; }
  bool field_ready() const { return field_ready_; }
  bool status_ready() const { return status_ready_; }
  // An estimate is published with every accepted sample in a stroke while the estimator is on.
  bool estimate_ready() const { return estimate_ready_; }
  const lcmt_twin_estimate& estimate() const { return estimate_msg_; }
  const Estimator* estimator() const { return estimator_.get(); }
  Estimator* mutable_estimator() { return estimator_.get(); }  // restart only
  // A new campaign: the estimator forgets the friction it carried over (no-op without one).
  void NewCampaign();
  const lcmt_twin_prediction& prediction() const { return prediction_; }
  const lcmt_twin_field& field() const { return field_; }
  // The status as of the last call (filled on every call, whether or not it is due).
  const lcmt_twin_status& status() const { return status_; }

  const ValidatorCounts& counts() const { return validator_.counts(); }
  const TwinModel& model() const { return *model_; }
  const TwinConfig& config() const { return config_; }
  Phase phase() const { return tracker_.phase(); }
  const RamEstimate& ram() const { return filter_.last(); }
  // The filter's settings in use (window and time constant resolved from the model).
  const RamFilterConfig& ram_filter_config() const { return filter_.config(); }

  // Restart (issue 17, twin/checkpoint.hpp). Everything of the core but the press model and the
  // estimator's model copies: those are rebuilt by re-feeding the stroke's measurements through
  // Process() (the core is deterministic). Trivially copyable: a checkpoint holds its bytes.
  struct LightState {
    InputValidator validator;
    RamFilter filter;
    StrokeTracker tracker;
    lcmt_twin_status status;
    std::int32_t reported_alarms;
    std::int64_t anchor_utime, previous_utime, next_status_utime, next_field_utime;
    double anchor_offset_s, regular_interval_s, die_position_m, lag_s;
    bool has_previous, model_failed, status_clock, field_clock, untracked_reported;
    std::int8_t solver_status, published_state;
    int error_code, published_error;
    Rejection last_rejection;
    double reset_temperature_K;  // billet temperature of the model's last Reset(), K
    std::int64_t model_resets;   // Reset()s of the model since start (approach, contact), 1
  };
  LightState light_state() const;
  // How RestoreLightState treats the model.
  enum class RestoreModel : std::uint8_t {
    kAsBuilt,  // nothing: the stroke's measurements are re-fed next
    kReset,    // reset at the state's reset_temperature_K (between strokes: nothing stepped)
    kAbandon,  // the stroke in progress is abandoned (its measurements were not kept)
  };
  // Call on a core just built from the same case and settings, before any Process().
  void RestoreLightState(const LightState& s, RestoreModel model);
  // Says in the status that the restart journal is full this stroke (twin/checkpoint.hpp).
  void ReportJournalFull(std::int64_t capacity);
  std::int64_t model_resets() const { return model_resets_; }

 private:
  enum class ErrorKind : std::uint8_t {
    kNone,
    kMissing,
    kDropped,
    kDropout,
    kRejected,
    kTimeReset,
    kStale,
    kUntracked,
    kSolver,
    kAlarm,
    kStopped,
    kDwell,
    kAbandoned,
    kCheckpoint,
  };

  void BeginCycle();
  void ReportVerdict(const Verdict& v, const lcmt_press_measurement& m);
  void ReportRejection(const Verdict& v, const lcmt_press_measurement& m);
  void Track(const Verdict& v);
  void ResetModel(double billet_temperature_K);
  void StartStroke(const StrokeEvent& event, std::int64_t utime);
  void HoldOverGap(const Verdict& v, double die_position_m);
  void AbandonStroke(const char* why);
  void DriveModel(Phase phase, double die_position_m);
  void Advance(double t_target_s, double die_position_m);
  void FillPrediction();
  void FillEstimate();
  void MaybeField();
  void UpdateStatus(bool accepted);
  std::int8_t DisplayState() const;
  [[gnu::format(printf, 3, 4)]] void SetError(ErrorKind kind, const char* format, ...);
  double ModelTime(std::int64_t utime) const;

  TwinConfig config_;
  std::unique_ptr<TwinModel> model_;  // in the case's scalar (twin/twin_model.hpp)
  InputValidator validator_;
  RamFilter filter_;
  StrokeTracker tracker_;
  FieldSampler sampler_;
  std::unique_ptr<Estimator> estimator_;  // null when the estimator is off

  lcmt_twin_prediction prediction_{};
  lcmt_twin_field field_{};
  lcmt_twin_status status_{};
  lcmt_twin_estimate estimate_msg_{};
  bool prediction_ready_ = false, field_ready_ = false, status_ready_ = false;
  bool estimate_ready_ = false;
  std::int32_t reported_alarms_ = 0;  // alarm bits already in an error text this stroke

  // The stroke's time origin: the model's time at press time t is
  // (t - anchor_utime_) - anchor_offset_s_, from utime differences only.
  std::int64_t anchor_utime_ = 0;    // us
  double anchor_offset_s_ = 0;       // s
  std::int64_t previous_utime_ = 0;  // previous accepted sample, us
  bool has_previous_ = false;
  // The last interval between accepted samples that was no gap (<= hold_s): the time the die
  // takes to its new position after a dwell, s.
  double regular_interval_s_ = 0;
  bool stale_this_cycle_ = false;  // this sample ended a stale episode: the status says STALE
  double die_position_m_ = 0;      // top die stroke commanded to the model so far, m
  bool model_failed_ = false;      // the solver failed this stroke: no more steps until a reset
  std::int8_t solver_status_ = lcmt_twin_prediction::SOLVER_OK;
  double lag_s_ = 0;  // s
  bool stopped_ = false;

  std::int64_t status_interval_us_ = 0, field_interval_us_ = 0;
  bool status_clock_ = false, field_clock_ = false;            // periodic clocks started
  std::int64_t next_status_utime_ = 0, next_field_utime_ = 0;  // us
  std::int8_t published_state_ = -1;
  // The kind of the last error and, for rejections, its reason: a status is due when it differs
  // from the one last published.
  int error_code_ = 0;
  int published_error_ = 0;
  Rejection last_rejection_ = Rejection::kNone;
  bool untracked_reported_ = false;
  double reset_temperature_K_ = 0;  // K
  std::int64_t model_resets_ = 0;
};

}  // namespace forgetwin::twin
