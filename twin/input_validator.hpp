// Input validation of press measurements (issue 6): every message is either accepted (its ram
// position may drive the press model) or rejected under exactly one reason, counted as in
// lcmt_twin_status. A rejected sample never reaches the solver. Allocation-free after
// construction; message time (utime) is the only clock.
//
// Checks, in this order, on a decoded message:
//   0. |utime| above max_abs_utime_us (2^62 us, 146,000 years) -> kOutOfRange: so every
//      difference and sum of the utimes the twin keeps fits an int64 (a source may send any);
//   1. time: utime earlier than the last accepted one -> kTimeBackwards; the same utime or the
//      same sequence number as the last accepted one -> kDuplicate (both dropped).
//   2. the needed quantity, the ram position: flagged invalid or not finite -> kNaN; outside
//      [ram_position_min_m, ram_position_max_m] -> kOutOfRange.
//   3. a one-sample glitch: |x - x_last| / (t - t_last) above max_ram_speed_m_per_s against the
//      last accepted sample -> kGlitch.
// An accepted sample's optional quantities (load, billet and die temperatures) are judged one by
// one: a value flagged invalid is counted as missing; a value flagged valid but not finite, or
// outside its range, is dropped and counted (dropped_nan / dropped_out_of_range) while the rest
// of the sample is used. Every message is counted once in `received` and once as accepted or
// under one rejected_* reason, so accepted + rejected = received; dropped values are counted
// apart. A dropped load gives no residual; a dropped temperature keeps the last
// valid one. So an open thermocouple blinds the twin to that temperature, not to the ram.
//
// Gaps: a sequence number that skips ahead of the last received one, or a time gap of more than
// dropout_periods typical sample periods, counts one sequence gap (a dropout). When a message
// arrives more than hold_s after the last accepted sample, the input is stale (counted once per
// episode): the rate limit has no valid reference any more and the next valid sample is taken as
// a fresh start. A source that restarts its clock (a run of backward timestamps that itself spans
// hold_s) is re-anchored the same way instead of being rejected forever.
#pragma once

#include <cstdint>
#include <limits>

#include "forgetwin/lcmt_press_measurement.hpp"

namespace forgetwin::twin {

enum class Rejection : std::uint8_t {
  kNone = 0,        // accepted
  kBadFingerprint,  // payload did not decode as lcmt_press_measurement
  kNaN,             // ram position flagged invalid, NaN or Inf
  kOutOfRange,      // ram position (or utime) outside its plausible range
  kTimeBackwards,   // utime earlier than the last accepted sample's
  kDuplicate,       // same utime or sequence as the last accepted sample
  kGlitch,          // ram position jump faster than the rate limit
};

// Short lower-case name of a rejection reason ("time backwards"), for messages.
const char* ToString(Rejection rejection);

struct ValidatorConfig {
  double ram_position_min_m = -0.1;    // plausible ram position range, m (0 at contact)
  double ram_position_max_m = 0.1;     // m
  double temperature_min_K = 0.0;      // below absolute zero: impossible, K
  double temperature_max_K = 1200.0;   // above: an open thermocouple (type K: 1372 C), K
  double load_limit_N = 1e7;           // |load| above this is out of range, N
  double max_ram_speed_m_per_s = 0.5;  // rate limit of the glitch check, m/s
  double hold_s = 0.2;                 // no accepted sample for longer: stale, s
  double dropout_periods = 2.5;        // time gap above this many typical periods: dropout, 1
  std::int64_t max_abs_utime_us = std::int64_t{1} << 62;  // |utime| beyond: out of range, us
};

// Counts since start. Those of lcmt_twin_status's names are its fields; received = accepted +
// the six rejected_* (Received() checks it).
struct ValidatorCounts {
  std::int64_t received = 0;                  // messages judged (decoded or not), 1
  std::int64_t accepted = 0;                  // samples passed on to the model, 1
  std::int64_t rejected_nan = 0;              // ram position invalid/NaN: sample dropped, 1
  std::int64_t rejected_out_of_range = 0;     // ram position out of range: sample dropped, 1
  std::int64_t rejected_time_backwards = 0;   // samples dropped, 1
  std::int64_t rejected_duplicate = 0;        // samples dropped, 1
  std::int64_t rejected_glitch = 0;           // samples dropped, 1
  std::int64_t rejected_bad_fingerprint = 0;  // messages dropped, 1
  std::int64_t sequence_gaps = 0;             // dropouts seen (sequence or time gap), 1
  std::int64_t stale_events = 0;              // times the input became stale, 1
  // Optional values of accepted samples (load, temperatures) flagged valid but not finite, and
  // outside their range: dropped, the rest of the sample used, 1.
  std::int64_t dropped_nan = 0;
  std::int64_t dropped_out_of_range = 0;
  // Not in the status message (their sum is its missing_values):
  std::int64_t missing_load = 0;                // accepted samples with the load flagged invalid, 1
  std::int64_t missing_billet_temperature = 0;  // ... billet temperature flagged invalid, 1
  std::int64_t missing_die_temperature = 0;     // die temperatures flagged invalid (each), 1
  std::int64_t time_resets = 0;                 // source clock restarts re-anchored, 1

  // Samples rejected, under any reason, 1.
  std::int64_t rejected() const {
    return rejected_nan + rejected_out_of_range + rejected_time_backwards + rejected_duplicate +
           rejected_glitch + rejected_bad_fingerprint;
  }
  // Optional values the source flagged invalid, 1.
  std::int64_t missing_values() const {
    return missing_load + missing_billet_temperature + missing_die_temperature;
  }
};

// The values of an accepted sample that the twin may use.
struct ValidSample {
  std::int64_t utime = 0;               // press time, us
  std::int64_t sequence = 0;            // source's sample counter, 1
  double ram_position_m = 0;            // m, downwards positive, 0 at contact
  double load_N = 0;                    // measured load, N; NaN when dropped or missing
  double billet_temperature_K = 0;      // latest valid billet temperature, K
  double top_die_temperature_K = 0;     // latest valid top die temperature, K
  double bottom_die_temperature_K = 0;  // latest valid bottom die temperature, K
};

// What one message did to the validator.
struct Verdict {
  Rejection rejection = Rejection::kNone;
  bool dropout = false;        // a sequence or time gap came before this message
  bool stale_entered = false;  // the input became stale at this message
  bool fresh_start = false;    // accepted with no valid predecessor (first, after stale/restart)
  bool time_reset = false;     // the source's clock restarted: re-anchored at this message
  // Optional quantities dropped from an accepted sample (bits of lcmt_press_measurement::VALID_*)
  // because they were not finite or out of range; and those the source flagged invalid.
  std::uint16_t dropped = 0;
  std::uint16_t missing = 0;
  double gap_s = 0;  // press time since the last accepted sample (0 if none), s
};

class InputValidator {
 public:
  // `initial_billet_temperature_K` (and the die temperatures) stand until a valid one arrives.
  InputValidator(const ValidatorConfig& config, double initial_billet_temperature_K,
                 double initial_die_temperature_K);

  // Judges one decoded message. On acceptance, sample() holds its usable values.
  Verdict Validate(const lcmt_press_measurement& m);
  // Counts a message that did not decode (wrong fingerprint or truncated).
  Verdict RejectUndecodable();

  const ValidatorCounts& counts() const { return counts_; }
  const ValidSample& sample() const { return sample_; }
  const ValidatorConfig& config() const { return config_; }
  // True while no sample has been accepted for longer than hold_s (press time).
  bool stale() const { return stale_; }
  // True once a sample has been accepted.
  bool has_accepted() const { return has_last_; }
  std::int64_t last_accepted_utime() const { return last_utime_; }
  double last_accepted_position_m() const { return last_position_m_; }

 private:
  Rejection CheckTime(const lcmt_press_measurement& m, Verdict& v);
  Rejection CheckRam(const lcmt_press_measurement& m) const;
  void CheckGaps(const lcmt_press_measurement& m, Verdict& v);
  void Accept(const lcmt_press_measurement& m, Verdict& v);
  double Optional(const lcmt_press_measurement& m, std::uint16_t bit, double value, double lo,
                  double hi, std::int64_t& missing, Verdict& v);
  bool Reanchor(const lcmt_press_measurement& m);

  ValidatorConfig config_;
  ValidatorCounts counts_;
  ValidSample sample_;
  bool has_last_ = false;  // a reference sample for time, duplicate and rate checks
  bool stale_ = false;
  std::int64_t last_utime_ = 0;     // last accepted, us
  std::int64_t last_sequence_ = 0;  // last accepted
  double last_position_m_ = 0;      // last accepted, m
  bool has_received_ = false;
  std::int64_t last_received_sequence_ = 0;  // last decoded message, accepted or not
  bool has_received_time_ = false;
  std::int64_t last_received_utime_ = 0;  // last message whose time was in order, us
  double typical_period_s_ = 0;           // running mean of gap-free sample intervals, s
  bool in_backward_run_ = false;
  std::int64_t backward_run_start_utime_ = 0;  // first utime of a run of backward timestamps, us
  std::int64_t backward_run_last_utime_ = 0;   // latest utime of that run, us
};

}  // namespace forgetwin::twin
