#include "twin/input_validator.hpp"

#include <cmath>
#include <cstdlib>

namespace forgetwin::twin {

namespace {

using Measurement = lcmt_press_measurement;

constexpr double kMicrosecond_s = 1e-6;  // one utime tick, s

// Running mean of the sample period: each gap-free interval pulls it 1/8 of the way, so that
// jitter does not move it much and a change of the source's rate is followed within ~10 samples.
constexpr double kPeriodSmoothing = 1.0 / 8.0;

bool HasBit(const Measurement& m, std::uint16_t bit) {
  return (static_cast<std::uint16_t>(m.validity) & bit) != 0;
}

// The VALID_* bit of the message as the unsigned mask the counters use.
constexpr std::uint16_t Bit(std::int16_t valid_constant) {
  return static_cast<std::uint16_t>(valid_constant);
}

std::int64_t ToMicroseconds(double seconds) {
  return static_cast<std::int64_t>(std::llround(seconds * 1e6));
}

}  // namespace

const char* ToString(Rejection rejection) {
  switch (rejection) {
    case Rejection::kNone:
      return "accepted";
    case Rejection::kBadFingerprint:
      return "bad fingerprint";
    case Rejection::kNaN:
      return "ram position invalid or NaN";
    case Rejection::kOutOfRange:
      return "out of range";
    case Rejection::kTimeBackwards:
      return "time backwards";
    case Rejection::kDuplicate:
      return "duplicate";
    case Rejection::kGlitch:
      return "glitch";
  }
  return "unknown";
}

InputValidator::InputValidator(const ValidatorConfig& config, double initial_billet_temperature_K,
                               double initial_die_temperature_K)
    : config_(config) {
  sample_.billet_temperature_K = initial_billet_temperature_K;
  sample_.top_die_temperature_K = initial_die_temperature_K;
  sample_.bottom_die_temperature_K = initial_die_temperature_K;
  sample_.load_N = std::numeric_limits<double>::quiet_NaN();
}

Verdict InputValidator::RejectUndecodable() {
  Verdict v;
  v.rejection = Rejection::kBadFingerprint;
  ++counts_.received;
  ++counts_.rejected_bad_fingerprint;
  return v;
}

Verdict InputValidator::Validate(const Measurement& m) {
  Verdict v;
  ++counts_.received;
  // A sequence number that skips ahead of the last decoded message: messages were lost.
  if (has_received_ && last_received_sequence_ < std::numeric_limits<std::int64_t>::max() &&
      m.sequence > last_received_sequence_ + 1) {
    v.dropout = true;
  }
  has_received_ = true;
  last_received_sequence_ = m.sequence;

  v.rejection = CheckTime(m, v);
  if (v.rejection == Rejection::kNone) {
    CheckGaps(m, v);
    v.rejection = CheckRam(m);
  }
  if (v.dropout) ++counts_.sequence_gaps;
  switch (v.rejection) {
    case Rejection::kNone:
      Accept(m, v);
      break;
    case Rejection::kNaN:
      ++counts_.rejected_nan;
      break;
    case Rejection::kOutOfRange:
      ++counts_.rejected_out_of_range;
      break;
    case Rejection::kTimeBackwards:
      ++counts_.rejected_time_backwards;
      break;
    case Rejection::kDuplicate:
      ++counts_.rejected_duplicate;
      break;
    case Rejection::kGlitch:
      ++counts_.rejected_glitch;
      break;
    case Rejection::kBadFingerprint:
      ++counts_.rejected_bad_fingerprint;
      break;
  }
  return v;
}

Rejection InputValidator::CheckTime(const Measurement& m, Verdict& v) {
  if (m.utime > config_.max_abs_utime_us || m.utime < -config_.max_abs_utime_us) {
    return Rejection::kOutOfRange;
  }
  if (has_last_ && m.utime < last_utime_) {
    if (!Reanchor(m)) return Rejection::kTimeBackwards;
    // The source restarted its clock: forget the old time base, start afresh at this sample.
    has_last_ = false;
    has_received_time_ = false;
    in_backward_run_ = false;
    v.time_reset = true;
    ++counts_.time_resets;
    if (!stale_) {
      stale_ = true;
      v.stale_entered = true;
      ++counts_.stale_events;
    }
    return Rejection::kNone;
  }
  in_backward_run_ = false;
  if (has_last_ && (m.utime == last_utime_ || m.sequence == last_sequence_)) {
    return Rejection::kDuplicate;
  }
  return Rejection::kNone;
}

// A run of backward timestamps that is itself in order and spans hold_s is a restarted clock.
bool InputValidator::Reanchor(const Measurement& m) {
  if (!in_backward_run_ || m.utime <= backward_run_last_utime_) {
    in_backward_run_ = true;
    backward_run_start_utime_ = m.utime;
    backward_run_last_utime_ = m.utime;
    return false;
  }
  backward_run_last_utime_ = m.utime;
  return m.utime - backward_run_start_utime_ >= ToMicroseconds(config_.hold_s);
}

// Time gaps (dropouts) against the previous in-order message, and staleness against the last
// accepted sample. Called for messages whose time is in order.
void InputValidator::CheckGaps(const Measurement& m, Verdict& v) {
  if (has_received_time_) {
    const double dt = static_cast<double>(m.utime - last_received_utime_) * kMicrosecond_s;
    if (typical_period_s_ <= 0.0) {
      typical_period_s_ = dt;
    } else if (dt > config_.dropout_periods * typical_period_s_) {
      v.dropout = true;
    } else {
      typical_period_s_ += kPeriodSmoothing * (dt - typical_period_s_);
    }
  }
  has_received_time_ = true;
  last_received_utime_ = m.utime;
  if (!has_last_) return;
  v.gap_s = static_cast<double>(m.utime - last_utime_) * kMicrosecond_s;
  if (!stale_ && m.utime - last_utime_ > ToMicroseconds(config_.hold_s)) {
    stale_ = true;
    v.stale_entered = true;
    ++counts_.stale_events;
  }
}

Rejection InputValidator::CheckRam(const Measurement& m) const {
  const double x = m.ram_position_m;
  if (!HasBit(m, Bit(Measurement::VALID_RAM_POSITION)) || !std::isfinite(x)) return Rejection::kNaN;
  if (x < config_.ram_position_min_m || x > config_.ram_position_max_m) {
    return Rejection::kOutOfRange;
  }
  // The rate limit needs a recent reference: none after a stale gap or before the first sample.
  if (has_last_ && !stale_) {
    const double dt = static_cast<double>(m.utime - last_utime_) * kMicrosecond_s;
    if (std::abs(x - last_position_m_) > config_.max_ram_speed_m_per_s * dt) {
      return Rejection::kGlitch;
    }
  }
  return Rejection::kNone;
}

void InputValidator::Accept(const Measurement& m, Verdict& v) {
  ++counts_.accepted;
  v.fresh_start = !has_last_ || stale_;
  stale_ = false;
  has_last_ = true;
  last_utime_ = m.utime;
  last_sequence_ = m.sequence;
  last_position_m_ = m.ram_position_m;

  sample_.utime = m.utime;
  sample_.sequence = m.sequence;
  sample_.ram_position_m = m.ram_position_m;
  const double load =
      Optional(m, Bit(Measurement::VALID_LOAD), m.measured_load_N, -config_.load_limit_N,
               config_.load_limit_N, counts_.missing_load, v);
  sample_.load_N = load;
  const double lo = config_.temperature_min_K, hi = config_.temperature_max_K;
  const double billet =
      Optional(m, Bit(Measurement::VALID_BILLET_TEMPERATURE), m.billet_temperature_K, lo, hi,
               counts_.missing_billet_temperature, v);
  if (!std::isnan(billet)) sample_.billet_temperature_K = billet;
  const double top = Optional(m, Bit(Measurement::VALID_TOP_DIE_TEMPERATURE),
                              m.top_die_temperature_K, lo, hi, counts_.missing_die_temperature, v);
  if (!std::isnan(top)) sample_.top_die_temperature_K = top;
  const double bottom =
      Optional(m, Bit(Measurement::VALID_BOTTOM_DIE_TEMPERATURE), m.bottom_die_temperature_K, lo,
               hi, counts_.missing_die_temperature, v);
  if (!std::isnan(bottom)) sample_.bottom_die_temperature_K = bottom;
}

// The value of an optional quantity, or NaN when it is flagged invalid (counted in `missing`),
// not finite (dropped_nan) or outside [lo, hi] (dropped_out_of_range).
double InputValidator::Optional(const Measurement& m, std::uint16_t bit, double value, double lo,
                                double hi, std::int64_t& missing, Verdict& v) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!HasBit(m, bit)) {
    ++missing;
    v.missing = static_cast<std::uint16_t>(v.missing | bit);
    return nan;
  }
  if (!std::isfinite(value)) {
    ++counts_.dropped_nan;
  } else if (value < lo || value > hi) {
    ++counts_.dropped_out_of_range;
  } else {
    return value;
  }
  v.dropped = static_cast<std::uint16_t>(v.dropped | bit);
  return nan;
}

}  // namespace forgetwin::twin
