// PressSample <-> lcmt_press_measurement. Header-only, with no dependency beyond the generated
// message type (target ft_press_sample, part of twin/), so that the twin converts without the CSV
// reader or the LCM transport.
//
// Times: utime = round(time_s * 1e6) and back time_s = utime / 1e6. The division is correctly
// rounded, so a time written in decimal with at most 6 fractional digits (|t| < 2^53 us) comes
// back as exactly the double that parsing its text gave: the CSV -> LCM -> sample round trip is
// bit-exact for press logs sampled on whole microseconds.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "forgetwin/lcmt_press_measurement.hpp"
#include "twin/press_sample.hpp"

namespace forgetwin::twin {

using Measurement = ::forgetwin::lcmt_press_measurement;

static_assert(Measurement::VALID_RAM_POSITION == kValidRamPosition);
static_assert(Measurement::VALID_LOAD == kValidLoad);
static_assert(Measurement::VALID_BILLET_TEMPERATURE == kValidBilletTemperature);
static_assert(Measurement::VALID_TOP_DIE_TEMPERATURE == kValidTopDieTemperature);
static_assert(Measurement::VALID_BOTTOM_DIE_TEMPERATURE == kValidBottomDieTemperature);
static_assert(Measurement::VALID_ALL == kValidAll);

// Press time in s to LCM utime in us, rounded to the nearest microsecond (halves away from 0).
// `time_s` must be finite with |time_s| < 9.2e12 s (the CSV reader refuses anything else).
inline std::int64_t TimeToUtime(double time_s) {
  return static_cast<std::int64_t>(std::llround(time_s * 1e6));
}

// LCM utime in us to press time in s.
inline double UtimeToTime(std::int64_t utime) {
  return static_cast<double>(utime) / 1e6;
}

// The message for `sample`; `sequence` is the source's sample counter (the row index of a CSV).
inline Measurement ToMeasurement(const PressSample& sample, std::int64_t sequence) {
  Measurement m{};
  m.utime = TimeToUtime(sample.time_s);
  m.sequence = sequence;
  m.ram_position_m = sample.ram_position_m;
  m.measured_load_N = sample.load_N;
  m.billet_temperature_K = sample.billet_temperature_K;
  m.top_die_temperature_K = sample.top_die_temperature_K;
  m.bottom_die_temperature_K = sample.bottom_die_temperature_K;
  m.validity = static_cast<std::int16_t>(sample.validity & kValidAll);
  return m;
}

namespace detail {
// The message's value where its validity bit is set, else NaN (PressSample's convention).
inline double ValueIf(const Measurement& m, std::uint16_t bit, double value) {
  const auto validity = static_cast<std::uint16_t>(m.validity);
  return (validity & bit) != 0 ? value : std::numeric_limits<double>::quiet_NaN();
}
}  // namespace detail

// The sample a message carries. Quantities flagged invalid become NaN whatever the message held;
// bits outside kValidAll are dropped. Values flagged valid are kept as sent (even NaN): judging
// them is the twin's validator's job.
inline PressSample ToSample(const Measurement& m) {
  PressSample s{};
  s.time_s = UtimeToTime(m.utime);
  s.ram_position_m = detail::ValueIf(m, kValidRamPosition, m.ram_position_m);
  s.load_N = detail::ValueIf(m, kValidLoad, m.measured_load_N);
  s.billet_temperature_K = detail::ValueIf(m, kValidBilletTemperature, m.billet_temperature_K);
  s.top_die_temperature_K = detail::ValueIf(m, kValidTopDieTemperature, m.top_die_temperature_K);
  s.bottom_die_temperature_K =
      detail::ValueIf(m, kValidBottomDieTemperature, m.bottom_die_temperature_K);
  s.validity = static_cast<std::uint16_t>(static_cast<std::uint16_t>(m.validity) & kValidAll);
  return s;
}

}  // namespace forgetwin::twin
