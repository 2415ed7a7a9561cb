#include "twin/twin_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace forgetwin::twin {

namespace {

using Prediction = lcmt_twin_prediction;
using Status = lcmt_twin_status;
using Measurement = lcmt_press_measurement;

constexpr double kMicrosecond_s = 1e-6;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::int64_t ToMicroseconds(double seconds) {
  return static_cast<std::int64_t>(std::llround(seconds * 1e6));
}

const solver::PressConfig<double>& RequireAxisymmetric(const solver::PressConfig<double>& press) {
  if (press.billet.model != solver::BilletModel::kAxisymmetric) {
    throw std::invalid_argument(
        "twin: billet.model must be \"axisymmetric\" (the twin runs the axisymmetric press model "
        "and publishes an r-z field)");
  }
  return press;
}

// The filter's window and time constant: explicit, or sized from the case's ram speed.
RamFilterConfig FilterFor(const TwinConfig& c, const solver::PressConfig<double>& press) {
  RamFilterConfig f = c.filter;
  if (f.window_s == 0.0) f.window_s = c.ram_window_travel_m / press.max_ram_speed;
  if (f.position_time_constant_s == 0.0) {
    f.position_time_constant_s = c.ram_tau_over_window * f.window_s;
  }
  return f;
}

ValidatorConfig ValidatorFor(const TwinConfig& c, const solver::PressConfig<double>& press) {
  ValidatorConfig v = c.validator;
  v.max_ram_speed_m_per_s =
      std::min(c.glitch_speed_factor * press.max_ram_speed, c.validator.max_ram_speed_m_per_s);
  v.hold_s = c.filter.hold_s;
  return v;
}

// The names of the optional quantities in `bits` (lcmt_press_measurement::VALID_*), for texts.
const char* QuantityName(std::uint16_t bits) {
  if ((bits & static_cast<std::uint16_t>(Measurement::VALID_BILLET_TEMPERATURE)) != 0) {
    return "billet temperature";
  }
  if ((bits & static_cast<std::uint16_t>(Measurement::VALID_LOAD)) != 0) return "load";
  if ((bits & static_cast<std::uint16_t>(Measurement::VALID_TOP_DIE_TEMPERATURE)) != 0) {
    return "top die temperature";
  }
  return "bottom die temperature";
}

double ValueOf(const Measurement& m, std::uint16_t bits) {
  if ((bits & static_cast<std::uint16_t>(Measurement::VALID_BILLET_TEMPERATURE)) != 0) {
    return m.billet_temperature_K;
  }
  if ((bits & static_cast<std::uint16_t>(Measurement::VALID_LOAD)) != 0) return m.measured_load_N;
  if ((bits & static_cast<std::uint16_t>(Measurement::VALID_TOP_DIE_TEMPERATURE)) != 0) {
    return m.top_die_temperature_K;
  }
  return m.bottom_die_temperature_K;
}

const char* UnitOf(std::uint16_t bits) {
  return (bits & static_cast<std::uint16_t>(Measurement::VALID_BILLET_TEMPERATURE)) == 0 &&
                 (bits & static_cast<std::uint16_t>(Measurement::VALID_LOAD)) != 0
             ? "N"
             : "K";
}

std::int8_t StateOf(Phase phase) {
  switch (phase) {
    case Phase::kWaiting:
      return Status::WAITING;
    case Phase::kApproach:
      return Status::APPROACH;
    case Phase::kContact:
      return Status::CONTACT;
    case Phase::kForming:
      return Status::FORMING;
    case Phase::kRetraction:
      return Status::RETRACTION;
  }
  return Status::WAITING;
}

// What stopped the model, for a status text: the step status and, for a fixed-point overflow,
// the operation and the quantity it hit ("fixed-point overflow (multiplication in stress
// (constitutive update))").
struct FailureText {
  char text[96];
};
FailureText Describe(const solver::StepReport& r) {
  FailureText t{};
  if (r.status == solver::StepStatus::kScalarOverflow) {
    std::snprintf(t.text, sizeof t.text, "%s (%s in %s)", solver::ToString(r.status),
                  r.operation ? r.operation : "?", r.quantity ? r.quantity : "?");
  } else {
    std::snprintf(t.text, sizeof t.text, "%s", solver::ToString(r.status));
  }
  return t;
}

long long Ll(std::int64_t v) {
  return static_cast<long long>(v);
}

}  // namespace

TwinCore::TwinCore(const solver::PressConfig<double>& press, const TwinConfig& config)
    : config_(config),
      model_(MakeTwinModel(RequireAxisymmetric(press), config.scalar)),
      validator_(ValidatorFor(config, press), press.initial_temperature, press.initial_temperature),
      filter_(FilterFor(config, press)),
      tracker_(config.moving_speed_fraction * press.max_ram_speed),
      sampler_(config.field, *model_) {
  if (config.estimator.enabled) {
    estimator_ = std::make_unique<Estimator>(press, config.estimator, press.max_ram_speed);
  }
  if (!(config.status_interval_s > 0.0)) {
    throw std::invalid_argument("twin: status_interval_s = " +
                                std::to_string(config.status_interval_s) + " s; expected > 0 s");
  }
  if (!(config.max_dwell_s >= 0.0) || config.dwell_heat_steps < 1) {
    throw std::invalid_argument(
        "twin: max_dwell_s = " + std::to_string(config.max_dwell_s) + " s, dwell_heat_steps = " +
        std::to_string(config.dwell_heat_steps) + "; expected >= 0 s and >= 1");
  }
  if (config.max_steps_per_sample < 0) {
    throw std::invalid_argument(
        "twin: max_steps_per_sample = " + std::to_string(config.max_steps_per_sample) +
        "; expected >= 0 (0 = no limit)");
  }
  status_interval_us_ = ToMicroseconds(config.status_interval_s);
  field_interval_us_ = ToMicroseconds(config.field.interval_s);
  status_.state = Status::WAITING;
  published_state_ = Status::WAITING;
}

void TwinCore::BeginCycle() {
  prediction_ready_ = field_ready_ = status_ready_ = estimate_ready_ = false;
  stale_this_cycle_ = false;
}

void TwinCore::NewCampaign() {
  if (estimator_) estimator_->ResetCampaign();
}

bool TwinCore::Process(const Measurement& m) {
  BeginCycle();
  if (stopped_) return false;
  const Verdict v = validator_.Validate(m);
  ReportVerdict(v, m);
  if (v.rejection != Rejection::kNone) {
    ReportRejection(v, m);
    UpdateStatus(false);
    return false;
  }
  Track(v);
  FillPrediction();
  FillEstimate();
  MaybeField();
  UpdateStatus(true);
  return true;
}

void TwinCore::ProcessUndecodable(std::int64_t bytes, const char* channel) {
  BeginCycle();
  if (stopped_) return;
  validator_.RejectUndecodable();
  last_rejection_ = Rejection::kBadFingerprint;
  SetError(ErrorKind::kRejected,
           "rejected %lld bytes on %s: not an lcmt_press_measurement (fingerprint or length)",
           Ll(bytes), channel);
  UpdateStatus(false);
}

void TwinCore::Stop(const char* reason) {
  BeginCycle();
  stopped_ = true;
  SetError(ErrorKind::kStopped, "stopped: %s", reason);
  UpdateStatus(false);
  status_ready_ = true;
}

// Texts for what the validator saw besides the accept/reject decision (lowest priority first:
// the last one set stays in last_error).
void TwinCore::ReportVerdict(const Verdict& v, const Measurement& m) {
  if (v.missing != 0) {
    SetError(ErrorKind::kMissing, "utime %lld: %s flagged invalid by the source", Ll(m.utime),
             QuantityName(v.missing));
  }
  if (v.dropped != 0) {
    SetError(ErrorKind::kDropped, "utime %lld: %s %.6g %s outside its range or not finite: dropped",
             Ll(m.utime), QuantityName(v.dropped), ValueOf(m, v.dropped), UnitOf(v.dropped));
  }
  if (v.dropout) {
    SetError(ErrorKind::kDropout, "utime %lld seq %lld: dropout (sequence or time gap) before it",
             Ll(m.utime), Ll(m.sequence));
  }
  if (v.time_reset) {
    SetError(ErrorKind::kTimeReset, "utime %lld: the source's clock restarted; re-anchored",
             Ll(m.utime));
  }
  if (v.stale_entered) {
    SetError(ErrorKind::kStale, "utime %lld: input stale, no accepted sample for over %.3g s",
             Ll(m.utime), validator_.config().hold_s);
  }
}

void TwinCore::ReportRejection(const Verdict& v, const Measurement& m) {
  const ValidatorConfig& c = validator_.config();
  last_rejection_ = v.rejection;
  switch (v.rejection) {
    case Rejection::kOutOfRange:
      if (m.utime > c.max_abs_utime_us || m.utime < -c.max_abs_utime_us) {
        SetError(ErrorKind::kRejected, "rejected utime %lld: outside +-%lld us", Ll(m.utime),
                 Ll(c.max_abs_utime_us));
      } else {
        SetError(ErrorKind::kRejected,
                 "rejected utime %lld: ram position %.6g m outside [%g, %g] m", Ll(m.utime),
                 m.ram_position_m, c.ram_position_min_m, c.ram_position_max_m);
      }
      break;
    case Rejection::kGlitch:
      SetError(ErrorKind::kRejected,
               "rejected utime %lld: glitch, ram moved %.6g m in %.6g s (limit %.3g m/s)",
               Ll(m.utime), m.ram_position_m - validator_.last_accepted_position_m(), v.gap_s,
               c.max_ram_speed_m_per_s);
      break;
    case Rejection::kTimeBackwards:
    case Rejection::kDuplicate:
      SetError(ErrorKind::kRejected, "rejected utime %lld seq %lld: %s (last accepted utime %lld)",
               Ll(m.utime), Ll(m.sequence), ToString(v.rejection),
               Ll(validator_.last_accepted_utime()));
      break;
    default:
      SetError(ErrorKind::kRejected, "rejected utime %lld seq %lld: %s", Ll(m.utime),
               Ll(m.sequence), ToString(v.rejection));
      break;
  }
}

double TwinCore::ModelTime(std::int64_t utime) const {
  return static_cast<double>(utime - anchor_utime_) * kMicrosecond_s - anchor_offset_s_;
}

void TwinCore::Track(const Verdict& v) {
  const ValidSample& s = validator_.sample();
  if (v.fresh_start) filter_.Reset();
  if (v.time_reset) {
    // Keep the model's clock running from where it is (no step over the restart), and restart
    // the periodic clocks on the new time base.
    anchor_utime_ = s.utime;
    anchor_offset_s_ = -model_->time_s();
    status_clock_ = field_clock_ = false;
  }
  const Phase before = tracker_.phase();
  const RamEstimate e = filter_.Add(s.utime, s.ram_position_m);
  const StrokeEvent event = tracker_.Update(e.die_position_m, e.velocity_m_per_s);
  if (event.approach_started) ResetModel(s.billet_temperature_K);
  if (event.contact) StartStroke(event, s.utime);
  const bool gap = v.gap_s > validator_.config().hold_s;
  stale_this_cycle_ = v.stale_entered;
  if (gap && !event.approach_started && !event.contact &&
      (before == Phase::kContact || before == Phase::kForming || before == Phase::kRetraction)) {
    HoldOverGap(v, e.die_position_m);
  }
  if (has_previous_ && !gap && v.gap_s > 0.0) regular_interval_s_ = v.gap_s;
  DriveModel(event.phase, e.die_position_m);
  previous_utime_ = s.utime;
  has_previous_ = true;
}

// A gap of v.gap_s > hold_s in the middle of a stroke: a dwell, or the stroke is abandoned (the
// rule in the header comment). Costs dwell_heat_steps thermal steps at most.
void TwinCore::HoldOverGap(const Verdict& v, double die_position_m) {
  if (!tracker_.tracked() || model_failed_) return;
  if (v.gap_s > config_.max_dwell_s) {
    char why[Status::MAX_ERROR_LENGTH];
    std::snprintf(why, sizeof why, "%.6g s without an accepted sample, beyond a plausible dwell",
                  v.gap_s);
    AbandonStroke(why);
    return;
  }
  const double hold_s = validator_.config().hold_s;
  const double motion_s =
      std::min(regular_interval_s_ > 0.0 ? regular_interval_s_ : hold_s, v.gap_s);
  const double travel_m = std::abs(die_position_m - die_position_m_);
  if (travel_m > validator_.config().max_ram_speed_m_per_s * motion_s) {
    char why[Status::MAX_ERROR_LENGTH];
    std::snprintf(why, sizeof why, "the ram moved %.6g m during a %.6g s gap", travel_m, v.gap_s);
    AbandonStroke(why);
    return;
  }
  const solver::StepReport report = model_->Dwell(v.gap_s - motion_s, config_.dwell_heat_steps);
  if (report.status != solver::StepStatus::kOk) {
    model_failed_ = true;
    SetError(ErrorKind::kSolver, "solver: %s in a %.6g s dwell, stroke %d", Describe(report).text,
             v.gap_s, static_cast<int>(tracker_.stroke()));
    return;
  }
  if (estimator_ && !estimator_->failed() &&
      !estimator_->Dwell(v.gap_s - motion_s, config_.dwell_heat_steps)) {
    const Estimator::Failure& f = estimator_->failure();
    SetError(
        ErrorKind::kSolver,
        "estimator: model copy %d: %s in a %.6g s dwell: no estimate for the rest of stroke %d",
        f.member, solver::ToString(f.status), v.gap_s, static_cast<int>(tracker_.stroke()));
  }
  stale_this_cycle_ = true;
  SetError(ErrorKind::kDwell,
           "utime %lld: %.6g s without an accepted sample: held as a dwell, stroke %d resumes",
           Ll(validator_.sample().utime), v.gap_s, static_cast<int>(tracker_.stroke()));
}

// Gives up the stroke in progress, saying why.
void TwinCore::AbandonStroke(const char* why) {
  tracker_.Abandon();
  untracked_reported_ = true;
  SetError(ErrorKind::kAbandoned, "utime %lld: %s: stroke %d abandoned until the next approach",
           Ll(validator_.sample().utime), why, static_cast<int>(tracker_.stroke()));
}

// The next billet: the model back to its reference state, at a billet temperature [K].
void TwinCore::ResetModel(double billet_temperature_K) {
  model_->Reset(billet_temperature_K);
  reset_temperature_K_ = billet_temperature_K;
  ++model_resets_;
  model_failed_ = false;
  die_position_m_ = 0;
  untracked_reported_ = false;
}

// Advances the model to this sample in contact, forming and retraction; sets the solver status.
void TwinCore::DriveModel(Phase phase, double die_position_m) {
  const ValidSample& s = validator_.sample();
  solver_status_ = Prediction::SOLVER_OK;
  lag_s_ = 0;
  if (!tracker_.tracked()) {
    solver_status_ = Prediction::SOLVER_FAILED;
    if (!untracked_reported_) {
      SetError(ErrorKind::kUntracked,
               "utime %lld: joined mid-stroke at ram %.6g m: no prediction until the next approach",
               Ll(s.utime), s.ram_position_m);
      untracked_reported_ = true;
    }
    return;
  }
  if (model_failed_) {
    solver_status_ = Prediction::SOLVER_FAILED;
    return;
  }
  if (phase != Phase::kContact && phase != Phase::kForming && phase != Phase::kRetraction) return;
  // The measured die temperatures (the latest valid ones) set the contact conductance's sink.
  model_->SetDieTemperatures(s.top_die_temperature_K, s.bottom_die_temperature_K);
  Advance(ModelTime(s.utime), die_position_m);
  if (estimator_ && !estimator_->failed() &&
      !estimator_->Advance(ModelTime(s.utime), die_position_m, s.top_die_temperature_K,
                           s.bottom_die_temperature_K)) {
    const Estimator::Failure& f = estimator_->failure();
    SetError(ErrorKind::kSolver,
             "estimator: model copy %d: %s at %.4g mm: no estimate for the rest of stroke %d",
             f.member, solver::ToString(f.status), f.stroke_m * 1e3,
             static_cast<int>(tracker_.stroke()));
  }
}

void TwinCore::StartStroke(const StrokeEvent& event, std::int64_t utime) {
  ResetModel(validator_.sample().billet_temperature_K);
  if (estimator_) estimator_->BeginStroke(validator_.sample().billet_temperature_K);
  reported_alarms_ = 0;
  // After a gap the crossing's time is unknown (and interpolating across it would step the
  // model through the gap): the stroke starts at this sample.
  if (has_previous_ &&
      static_cast<double>(utime - previous_utime_) * kMicrosecond_s <= validator_.config().hold_s) {
    // The die crossed 0 a fraction f of the way from the previous sample to this one.
    anchor_utime_ = previous_utime_;
    anchor_offset_s_ =
        event.contact_fraction * static_cast<double>(utime - previous_utime_) * kMicrosecond_s;
  } else {
    anchor_utime_ = utime;
    anchor_offset_s_ = 0;
  }
}

void TwinCore::Advance(double t_target_s, double die_position_m) {
  const double t0 = model_->time_s();
  double t_end = t_target_s;
  double s_end = die_position_m;
  const std::int64_t budget = config_.max_steps_per_sample;
  if (budget > 0) {
    // Just under `budget` steps: AdvanceTo takes ceil((t_end - t0) / dt) of them.
    const double t_budget = t0 + static_cast<double>(budget) * model_->time_step_s() * (1.0 - 1e-9);
    if (t_target_s > t_budget) {
      s_end = die_position_m_ +
              (die_position_m - die_position_m_) * (t_budget - t0) / (t_target_s - t0);
      t_end = t_budget;
    }
  }
  const solver::StepReport report = model_->AdvanceTo(t_end, s_end);
  die_position_m_ = s_end;
  lag_s_ = std::max(0.0, t_target_s - model_->time_s());
  if (report.status != solver::StepStatus::kOk) {
    model_failed_ = true;
    solver_status_ = Prediction::SOLVER_FAILED;
    SetError(ErrorKind::kSolver, "solver: %s at particle %d, stroke %d, model time %.6g s",
             Describe(report).text, static_cast<int>(report.particle),
             static_cast<int>(tracker_.stroke()), model_->time_s());
  } else if (t_end < t_target_s) {
    solver_status_ = Prediction::SOLVER_BEHIND;
  }
}

void TwinCore::FillPrediction() {
  const ValidSample& s = validator_.sample();
  const solver::PressOutputs<double> out = model_->Outputs();
  Prediction& p = prediction_;
  p.utime = s.utime;
  p.stroke = tracker_.stroke();
  p.sequence = s.sequence;
  p.measured_load_N = s.load_N;
  p.stroke_m = out.stroke;
  p.true_strain = out.true_strain;
  p.mean_plastic_strain = out.mean_plastic_strain;
  p.max_plastic_strain = out.max_plastic_strain;
  p.predicted_billet_temperature_K = out.mean_temperature;
  p.predicted_load_N = out.load_top;
  p.kinetic_to_internal_energy_ratio =
      out.internal_energy > 0.0 ? out.kinetic_energy / out.internal_energy : 0.0;
  if (solver_status_ != Prediction::SOLVER_FAILED &&
      !(std::isfinite(p.predicted_load_N) && std::isfinite(p.mean_plastic_strain))) {
    model_failed_ = true;
    solver_status_ = Prediction::SOLVER_FAILED;
    SetError(ErrorKind::kSolver, "solver: non-finite outputs at utime %lld, stroke %d", Ll(s.utime),
             static_cast<int>(tracker_.stroke()));
  }
  if (solver_status_ == Prediction::SOLVER_FAILED) {
    p.predicted_load_N = p.stroke_m = p.true_strain = kNaN;
    p.mean_plastic_strain = p.max_plastic_strain = kNaN;
    p.predicted_billet_temperature_K = p.kinetic_to_internal_energy_ratio = kNaN;
  } else if (p.kinetic_to_internal_energy_ratio > config_.max_kinetic_to_internal) {
    solver_status_ = Prediction::SOLVER_UNSTABLE;
  }
  p.load_residual_N = p.measured_load_N - p.predicted_load_N;
  p.solver_status = solver_status_;
  p.lag_s = lag_s_;
  p.solver_steps = model_->steps();
  prediction_ready_ = true;
}

// The estimator's view of this sample (in a stroke only), and an error text for each alarm that
// rose this stroke.
void TwinCore::FillEstimate() {
  const Phase phase = tracker_.phase();
  if (!estimator_ || !tracker_.tracked() || tracker_.stroke() == 0 ||
      (phase != Phase::kContact && phase != Phase::kForming && phase != Phase::kRetraction)) {
    return;
  }
  const ValidSample& s = validator_.sample();
  const Estimate& e =
      estimator_->Observe(s.load_N, phase == Phase::kContact || phase == Phase::kForming);
  lcmt_twin_estimate& m = estimate_msg_;
  m.utime = s.utime;
  m.stroke = tracker_.stroke();
  m.campaign_strokes = e.campaign_strokes;
  m.updates = e.updates;
  m.outliers = e.outliers;
  m.stroke_m = estimator_->stroke_m();
  m.friction_coefficient = e.mu;
  m.friction_sigma = e.mu_sigma;
  m.temperature_offset_K = e.dT_K;
  m.temperature_offset_sigma_K = e.dT_sigma_K;
  m.corrected_load_N = e.corrected_load_N;
  m.corrected_load_sigma_N = e.corrected_sigma_N;
  m.forecast_stroke_m = estimator_->config().forecast_stroke_m;
  m.forecast_load_N = e.forecast_load_N;
  m.forecast_load_sigma_N = e.forecast_sigma_N;
  m.press_capacity_N = estimator_->config().press_capacity_N;
  m.capacity_stroke_m = e.capacity_stroke_m;
  m.normalised_residual = e.normalised_residual;
  m.alarms = e.alarms;
  estimate_ready_ = true;
  const std::int32_t risen = e.alarms & ~reported_alarms_;
  if (risen == 0) return;
  reported_alarms_ |= risen;
  const EstimatorConfig& c = estimator_->config();
  if ((risen & lcmt_twin_estimate::ALARM_CAPACITY) != 0) {
    SetError(ErrorKind::kAlarm, "alarm stroke %d: forecast reaches the capacity %.4g kN at %.4g mm",
             static_cast<int>(m.stroke), c.press_capacity_N * 1e-3, e.capacity_stroke_m * 1e3);
  } else if ((risen & lcmt_twin_estimate::ALARM_RESIDUAL) != 0) {
    SetError(ErrorKind::kAlarm,
             "alarm stroke %d: measured load %.4g kN is %.3g sigma from the estimate %.4g kN",
             static_cast<int>(m.stroke), s.load_N * 1e-3, e.normalised_residual,
             e.corrected_load_N * 1e-3);
  } else if ((risen & lcmt_twin_estimate::ALARM_TEMPERATURE) != 0) {
    SetError(ErrorKind::kAlarm,
             "alarm stroke %d: billet %+.3g +- %.2g K from its thermocouple (limit %.3g K)",
             static_cast<int>(m.stroke), e.dT_K, e.dT_sigma_K, c.alarm_temperature_K);
  } else {
    SetError(ErrorKind::kAlarm, "alarm stroke %d: friction mu %.3g +- %.2g above %.3g",
             static_cast<int>(m.stroke), e.mu, e.mu_sigma, c.alarm_friction);
  }
}

void TwinCore::MaybeField() {
  const std::int64_t utime = validator_.sample().utime;
  if (!tracker_.tracked() || model_failed_) return;
  if (field_clock_ && utime < next_field_utime_) return;
  sampler_.Sample(*model_, field_);
  field_.utime = utime - ToMicroseconds(lag_s_);
  field_.stroke = tracker_.stroke();
  field_clock_ = true;
  next_field_utime_ = utime + field_interval_us_;
  field_ready_ = true;
}

std::int8_t TwinCore::DisplayState() const {
  if (stopped_) return Status::STOPPED;
  if (validator_.stale() || stale_this_cycle_) return Status::STALE;
  if (!validator_.has_accepted()) return Status::WAITING;
  return StateOf(tracker_.phase());
}

// Fills the status and marks it due: on a change of state, on a new kind of error, and every
// status_interval_s of press time (counted on accepted samples).
void TwinCore::UpdateStatus(bool accepted) {
  const ValidatorCounts& c = validator_.counts();
  Status& st = status_;
  st.utime = validator_.has_accepted() ? validator_.last_accepted_utime() : 0;
  st.state = DisplayState();
  st.stroke = tracker_.stroke();
  st.accepted = c.accepted;
  st.rejected_nan = c.rejected_nan;
  st.rejected_out_of_range = c.rejected_out_of_range;
  st.rejected_time_backwards = c.rejected_time_backwards;
  st.rejected_duplicate = c.rejected_duplicate;
  st.rejected_glitch = c.rejected_glitch;
  st.rejected_bad_fingerprint = c.rejected_bad_fingerprint;
  st.sequence_gaps = c.sequence_gaps;
  st.stale_events = c.stale_events;
  st.received = c.received;
  st.dropped_nan = c.dropped_nan;
  st.dropped_out_of_range = c.dropped_out_of_range;
  st.missing_values = c.missing_values();
  const std::int64_t now = st.utime;
  bool due = st.state != published_state_ || error_code_ != published_error_;
  if (accepted && (!status_clock_ || now >= next_status_utime_)) due = true;
  if (!due) return;
  published_state_ = st.state;
  published_error_ = error_code_;
  status_clock_ = true;
  next_status_utime_ = now + status_interval_us_;
  status_ready_ = true;
}

void TwinCore::SetError(ErrorKind kind, const char* format, ...) {
  char text[Status::MAX_ERROR_LENGTH + 1];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(text, sizeof text, format, args);
  va_end(args);
  const auto length = static_cast<std::size_t>(std::clamp(n, 0, int{Status::MAX_ERROR_LENGTH}));
  std::memcpy(status_.last_error, text, length);
  std::memset(status_.last_error + length, 0, sizeof status_.last_error - length);
  status_.last_error_length = static_cast<std::int16_t>(length);
  const int reason = kind == ErrorKind::kRejected ? static_cast<int>(last_rejection_)
                     : kind == ErrorKind::kAlarm  ? static_cast<int>(reported_alarms_)
                                                  : 0;
  error_code_ = 16 * static_cast<int>(kind) + reason;
}

TwinCore::LightState TwinCore::light_state() const {
  return LightState{.validator = validator_,
                    .filter = filter_,
                    .tracker = tracker_,
                    .status = status_,
                    .reported_alarms = reported_alarms_,
                    .anchor_utime = anchor_utime_,
                    .previous_utime = previous_utime_,
                    .next_status_utime = next_status_utime_,
                    .next_field_utime = next_field_utime_,
                    .anchor_offset_s = anchor_offset_s_,
                    .regular_interval_s = regular_interval_s_,
                    .die_position_m = die_position_m_,
                    .lag_s = lag_s_,
                    .has_previous = has_previous_,
                    .model_failed = model_failed_,
                    .status_clock = status_clock_,
                    .field_clock = field_clock_,
                    .untracked_reported = untracked_reported_,
                    .solver_status = solver_status_,
                    .published_state = published_state_,
                    .error_code = error_code_,
                    .published_error = published_error_,
                    .last_rejection = last_rejection_,
                    .reset_temperature_K = reset_temperature_K_,
                    .model_resets = model_resets_};
}

void TwinCore::RestoreLightState(const LightState& s, RestoreModel model) {
  validator_ = s.validator;
  filter_ = s.filter;
  tracker_ = s.tracker;
  status_ = s.status;
  reported_alarms_ = s.reported_alarms;
  anchor_utime_ = s.anchor_utime;
  previous_utime_ = s.previous_utime;
  next_status_utime_ = s.next_status_utime;
  next_field_utime_ = s.next_field_utime;
  anchor_offset_s_ = s.anchor_offset_s;
  regular_interval_s_ = s.regular_interval_s;
  die_position_m_ = s.die_position_m;
  lag_s_ = s.lag_s;
  has_previous_ = s.has_previous;
  model_failed_ = s.model_failed;
  status_clock_ = s.status_clock;
  field_clock_ = s.field_clock;
  untracked_reported_ = s.untracked_reported;
  solver_status_ = s.solver_status;
  published_state_ = s.published_state;
  error_code_ = s.error_code;
  published_error_ = s.published_error;
  last_rejection_ = s.last_rejection;
  reset_temperature_K_ = s.reset_temperature_K;
  model_resets_ = s.model_resets;
  if (model == RestoreModel::kReset && model_resets_ > 0) model_->Reset(reset_temperature_K_);
  if (model == RestoreModel::kAbandon) {
    tracker_.Abandon();
    untracked_reported_ = true;
    SetError(ErrorKind::kAbandoned,
             "resumed without stroke %d's measurements (its journal was full, or the stroke was "
             "joined midway): no prediction until the next approach",
             static_cast<int>(tracker_.stroke()));
  }
}

void TwinCore::ReportJournalFull(std::int64_t capacity) {
  SetError(ErrorKind::kCheckpoint,
           "restart journal full (%lld messages) in stroke %d: a restart now waits for the next "
           "stroke",
           Ll(capacity), static_cast<int>(tracker_.stroke()));
}

}  // namespace forgetwin::twin
