// twin/input_validator: each kind of bad input is counted under its reason, and only that one;
// the faulty shared press log's injected faults are all found; validation allocates nothing.
#include "twin/input_validator.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/heap_guard.hpp"
#include "tests/twin/twin_test_support.hpp"

namespace forgetwin::twin {
namespace {

using test::Sample;
using M = lcmt_press_measurement;

constexpr double kT0 = 673.15;  // initial billet and die temperature [K]

ValidatorConfig Config() {
  ValidatorConfig c;
  c.max_ram_speed_m_per_s = 0.0254;  // 10 x 2.54 mm/s
  return c;
}

// Samples every 10 ms on a 2.54 mm/s ramp from -1 mm.
M Ramp(std::int64_t k) {
  return Sample(k * 10'000, -1e-3 + 2.54e-3 * static_cast<double>(k) * 0.01, k);
}

// Feeds `n` clean ramp samples 0..n-1.
void Feed(InputValidator& v, std::int64_t n) {
  for (std::int64_t k = 0; k < n; ++k)
    ASSERT_EQ(v.Validate(Ramp(k)).rejection, Rejection::kNone);
}

// The faulty log (shared/data/README.md): 587 rows; nan in 2 ram positions (rows at 1.96 s and
// 4.10 s) and 3 loads; a +5 mm glitch at 3.07 s; the billet thermocouple open (1372 C) from 4.00
// to 4.19 s, 20 rows of which the 4.10 s one is rejected anyway for its nan ram position; rows
// 2.01 and 2.02 s swapped; the 2.10 s row duplicated; a dropout of 15 rows (3.59-3.73 s). Exact
// counts: the 19 open-thermocouple readings are values dropped from accepted samples, not
// rejected samples (before issue 17 they were counted as out-of-range rejections, so that the
// status said 582 accepted and 24 rejected of 587).
TEST(InputValidator, FaultyLogCountsEachInjectedFaultUnderItsReason) {
  InputValidator v(Config(), kT0, kT0);
  for (const M& m : test::ReadLog(test::kFaultyLog))
    v.Validate(m);
  const ValidatorCounts& c = v.counts();
  EXPECT_EQ(c.received, 587);
  EXPECT_EQ(c.rejected_nan, 2);
  EXPECT_EQ(c.rejected_glitch, 1);
  EXPECT_EQ(c.rejected_out_of_range, 0);
  EXPECT_EQ(c.dropped_out_of_range, 19);  // billet temperatures dropped; the samples are used
  EXPECT_EQ(c.dropped_nan, 0);
  EXPECT_EQ(c.rejected_time_backwards, 1);
  EXPECT_EQ(c.rejected_duplicate, 1);
  EXPECT_EQ(c.sequence_gaps, 1);
  EXPECT_EQ(c.stale_events, 0);  // the 0.16 s dropout is shorter than the 0.2 s hold
  EXPECT_EQ(c.missing_load, 3);
  EXPECT_EQ(c.rejected_bad_fingerprint, 0);
  EXPECT_EQ(c.accepted, 587 - 2 - 1 - 1 - 1);
  EXPECT_EQ(c.accepted + c.rejected(), c.received);
}

// A NaN load flagged valid and an out-of-range die temperature in accepted samples: each value
// dropped and counted once, the samples accepted, and the counts still add up.
TEST(InputValidator, DroppedValuesAreCountedApartFromRejectedSamples) {
  InputValidator v(Config(), kT0, kT0);
  Feed(v, 3);
  M nan_load = Ramp(3);
  nan_load.measured_load_N = std::numeric_limits<double>::quiet_NaN();
  M hot_die = Ramp(4);
  hot_die.top_die_temperature_K = 1645.15;  // an open type K thermocouple
  EXPECT_EQ(v.Validate(nan_load).rejection, Rejection::kNone);
  EXPECT_EQ(v.Validate(hot_die).rejection, Rejection::kNone);
  M glitch = Ramp(5);
  glitch.ram_position_m += 0.05;
  EXPECT_EQ(v.Validate(glitch).rejection, Rejection::kGlitch);
  const ValidatorCounts& c = v.counts();
  EXPECT_EQ(c.dropped_nan, 1);
  EXPECT_EQ(c.dropped_out_of_range, 1);
  EXPECT_EQ(c.rejected_nan + c.rejected_out_of_range, 0);
  EXPECT_EQ(c.accepted, 5);
  EXPECT_EQ(c.received, 6);
  EXPECT_EQ(c.accepted + c.rejected(), c.received);
}

// Any utime and sequence a source may send, without signed overflow (the sanitizer build would
// stop on one): sequence numbers at both ends of int64, utimes beyond +-2^62 us rejected as out
// of range, and a jump to just under 2^62 us taken as a fresh start from which time goes on.
TEST(InputValidator, ExtremeTimesAndSequencesDoNotOverflow) {
  InputValidator v(Config(), kT0, kT0);
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
  M a = Ramp(0);
  a.sequence = kMax;
  EXPECT_EQ(v.Validate(a).rejection, Rejection::kNone);
  M b = Ramp(1);
  b.sequence = kMin;
  EXPECT_EQ(v.Validate(b).rejection, Rejection::kNone);
  M far = Ramp(2);
  far.utime = kMax;
  EXPECT_EQ(v.Validate(far).rejection, Rejection::kOutOfRange);
  far.utime = kMin;
  EXPECT_EQ(v.Validate(far).rejection, Rejection::kOutOfRange);
  M late = Ramp(2);
  late.utime = (std::int64_t{1} << 62) - 10'000;
  const Verdict jump = v.Validate(late);
  EXPECT_EQ(jump.rejection, Rejection::kNone);
  EXPECT_TRUE(jump.stale_entered);
  M next = Ramp(3);
  next.utime = late.utime + 10'000;
  EXPECT_EQ(v.Validate(next).rejection, Rejection::kNone);
  EXPECT_EQ(v.counts().rejected_out_of_range, 2);
  EXPECT_EQ(v.counts().accepted + v.counts().rejected(), v.counts().received);
}

TEST(InputValidator, NominalLogIsAcceptedWhole) {
  InputValidator v(Config(), kT0, kT0);
  const std::vector<M> log = test::ReadLog(test::kNominalLog);
  for (const M& m : log)
    EXPECT_EQ(v.Validate(m).rejection, Rejection::kNone) << m.utime;
  EXPECT_EQ(v.counts().accepted, static_cast<std::int64_t>(log.size()));
  EXPECT_EQ(v.counts().sequence_gaps, 0);
}

TEST(InputValidator, NanOrInfOrInvalidRamPositionIsRejectedAsNan) {
  InputValidator v(Config(), kT0, kT0);
  Feed(v, 3);
  M nan = Ramp(3);
  nan.ram_position_m = std::numeric_limits<double>::quiet_NaN();
  M inf = Ramp(4);
  inf.ram_position_m = std::numeric_limits<double>::infinity();
  M flagged = Ramp(5);
  flagged.validity = static_cast<std::int16_t>(M::VALID_ALL & ~M::VALID_RAM_POSITION);
  EXPECT_EQ(v.Validate(nan).rejection, Rejection::kNaN);
  EXPECT_EQ(v.Validate(inf).rejection, Rejection::kNaN);
  EXPECT_EQ(v.Validate(flagged).rejection, Rejection::kNaN);
  EXPECT_EQ(v.counts().rejected_nan, 3);
  EXPECT_EQ(v.counts().accepted, 3);
}

TEST(InputValidator, RamPositionOutsideItsRangeIsRejected) {
  InputValidator v(Config(), kT0, kT0);
  EXPECT_EQ(v.Validate(Sample(0, 0.1001, 0)).rejection, Rejection::kOutOfRange);
  EXPECT_EQ(v.Validate(Sample(10'000, -0.1001, 1)).rejection, Rejection::kOutOfRange);
  EXPECT_EQ(v.counts().rejected_out_of_range, 2);
  EXPECT_EQ(v.counts().accepted, 0);
}

TEST(InputValidator, ImpossibleTemperatureIsDroppedAndTheLastValidOneKept) {
  InputValidator v(Config(), kT0, kT0);
  M m = Ramp(0);
  m.billet_temperature_K = 700.0;
  v.Validate(m);
  M open = Ramp(1);
  open.billet_temperature_K = 1372.0 + 273.15;  // open type-K thermocouple
  M negative = Ramp(2);
  negative.top_die_temperature_K = -5.0;
  const Verdict a = v.Validate(open);
  EXPECT_EQ(a.rejection, Rejection::kNone);  // the ram position still drives the model
  EXPECT_EQ(a.dropped, static_cast<std::uint16_t>(M::VALID_BILLET_TEMPERATURE));
  EXPECT_EQ(v.sample().billet_temperature_K, 700.0);
  EXPECT_EQ(v.Validate(negative).rejection, Rejection::kNone);
  EXPECT_EQ(v.sample().top_die_temperature_K, 673.15);
  EXPECT_EQ(v.counts().dropped_out_of_range, 2);
  EXPECT_EQ(v.counts().rejected_out_of_range, 0);
  EXPECT_EQ(v.counts().accepted, 3);
}

TEST(InputValidator, LoadFlaggedInvalidLeavesTheSampleUsableWithoutALoad) {
  InputValidator v(Config(), kT0, kT0);
  M m = Ramp(0);
  m.validity = static_cast<std::int16_t>(M::VALID_ALL & ~M::VALID_LOAD);
  const Verdict verdict = v.Validate(m);
  EXPECT_EQ(verdict.rejection, Rejection::kNone);
  EXPECT_EQ(verdict.missing, static_cast<std::uint16_t>(M::VALID_LOAD));
  EXPECT_TRUE(std::isnan(v.sample().load_N));
  EXPECT_EQ(v.counts().missing_load, 1);
  EXPECT_EQ(v.counts().rejected_nan, 0);
}

TEST(InputValidator, LoadBeyondTheLimitIsDropped) {
  InputValidator v(Config(), kT0, kT0);
  M m = Ramp(0);
  m.measured_load_N = -2e7;
  EXPECT_EQ(v.Validate(m).rejection, Rejection::kNone);
  EXPECT_TRUE(std::isnan(v.sample().load_N));
  EXPECT_EQ(v.counts().dropped_out_of_range, 1);
  EXPECT_EQ(v.counts().rejected_out_of_range, 0);
}

TEST(InputValidator, TimestampGoingBackwardsIsDropped) {
  InputValidator v(Config(), kT0, kT0);
  Feed(v, 3);
  M late = Ramp(1);
  late.sequence = 3;
  EXPECT_EQ(v.Validate(late).rejection, Rejection::kTimeBackwards);
  EXPECT_EQ(v.Validate(Ramp(3)).rejection, Rejection::kNone);
  EXPECT_EQ(v.counts().rejected_time_backwards, 1);
}

TEST(InputValidator, RepeatedTimestampOrSequenceIsADuplicate) {
  InputValidator v(Config(), kT0, kT0);
  Feed(v, 2);
  M same_time = Ramp(1);
  same_time.sequence = 2;
  M same_sequence = Ramp(2);
  same_sequence.sequence = 1;
  EXPECT_EQ(v.Validate(same_time).rejection, Rejection::kDuplicate);
  EXPECT_EQ(v.Validate(same_sequence).rejection, Rejection::kDuplicate);
  EXPECT_EQ(v.counts().rejected_duplicate, 2);
}

TEST(InputValidator, OneSampleJumpFasterThanTheRateLimitIsAGlitch) {
  InputValidator v(Config(), kT0, kT0);
  Feed(v, 3);
  M glitch = Ramp(3);
  glitch.ram_position_m += 5e-3;  // 0.5 m/s over 10 ms, against a 0.0254 m/s limit
  EXPECT_EQ(v.Validate(glitch).rejection, Rejection::kGlitch);
  EXPECT_EQ(v.Validate(Ramp(4)).rejection, Rejection::kNone);  // judged against sample 2
  EXPECT_EQ(v.counts().rejected_glitch, 1);
}

TEST(InputValidator, SequenceSkippingAheadIsADropout) {
  InputValidator v(Config(), kT0, kT0);
  Feed(v, 3);
  M next = Ramp(3);
  next.sequence = 7;  // four messages lost on the bus, time still regular
  const Verdict verdict = v.Validate(next);
  EXPECT_TRUE(verdict.dropout);
  EXPECT_EQ(verdict.rejection, Rejection::kNone);
  EXPECT_EQ(v.counts().sequence_gaps, 1);
}

TEST(InputValidator, TimeGapOfSeveralPeriodsIsADropoutButNotStale) {
  InputValidator v(Config(), kT0, kT0);
  Feed(v, 10);
  M after = Ramp(25);  // 0.15 s gap, sequence contiguous (a CSV with rows missing)
  after.sequence = 10;
  const Verdict verdict = v.Validate(after);
  EXPECT_TRUE(verdict.dropout);
  EXPECT_FALSE(verdict.stale_entered);
  EXPECT_FALSE(v.stale());
}

TEST(InputValidator, NoAcceptedSampleForLongerThanTheHoldIsStaleOnceAndRestartsFresh) {
  InputValidator v(Config(), kT0, kT0);
  Feed(v, 10);
  M bad = Ramp(31);  // 0.22 s after the last accepted one, and itself invalid
  bad.validity = 0;
  const Verdict first = v.Validate(bad);
  EXPECT_TRUE(first.stale_entered);
  EXPECT_TRUE(v.stale());
  bad.utime += 10'000;
  bad.sequence += 1;
  EXPECT_FALSE(v.Validate(bad).stale_entered);  // still the same stale episode
  M far = Ramp(40);
  far.ram_position_m += 20e-3;  // would be a glitch against sample 9: no reference when stale
  const Verdict resumed = v.Validate(far);
  EXPECT_EQ(resumed.rejection, Rejection::kNone);
  EXPECT_TRUE(resumed.fresh_start);
  EXPECT_FALSE(v.stale());
  EXPECT_EQ(v.counts().stale_events, 1);
}

TEST(InputValidator, SourceClockRestartIsReanchoredAfterTheHold) {
  InputValidator v(Config(), kT0, kT0);
  Feed(v, 100);  // up to 0.99 s
  // The source restarts at utime 0: 0.2 s of backward timestamps, then re-anchored.
  std::int64_t rejected = 0;
  Verdict last;
  for (std::int64_t k = 0; k <= 20; ++k) {
    M m = Ramp(k);
    m.sequence = 1000 + k;
    last = v.Validate(m);
    if (last.rejection == Rejection::kTimeBackwards) ++rejected;
  }
  EXPECT_EQ(rejected, 20);
  EXPECT_TRUE(last.time_reset);
  EXPECT_EQ(last.rejection, Rejection::kNone);
  EXPECT_EQ(v.counts().time_resets, 1);
  M next = Ramp(21);
  next.sequence = 1021;
  EXPECT_EQ(v.Validate(next).rejection, Rejection::kNone);
}

TEST(InputValidator, UndecodableMessageIsCountedAsBadFingerprint) {
  InputValidator v(Config(), kT0, kT0);
  EXPECT_EQ(v.RejectUndecodable().rejection, Rejection::kBadFingerprint);
  EXPECT_EQ(v.counts().rejected_bad_fingerprint, 1);
  EXPECT_EQ(v.counts().accepted, 0);
}

TEST(InputValidator, ValidatingAllocatesNothing) {
  InputValidator v(Config(), kT0, kT0);
  const std::vector<M> log = test::ReadLog(test::kFaultyLog);
  forgetwin::test::HeapGuard guard("InputValidator::Validate over the faulty log");
  for (const M& m : log)
    v.Validate(m);
  v.RejectUndecodable();
}

}  // namespace
}  // namespace forgetwin::twin
