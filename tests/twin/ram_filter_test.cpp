// twin/ram_filter: the smoothing that keeps sensor noise out of the mass-scaled model's load. A
// constant ram speed passes without lag; white position noise is cut to a small die-velocity
// noise; a reversal is followed within a bounded run-on; a time shift changes nothing; no
// allocation.
#include "twin/ram_filter.hpp"

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/heap_guard.hpp"

namespace forgetwin::twin {
namespace {

constexpr double kSpeed = 2.54e-3;        // ram speed of the 673 K log [m/s]
constexpr std::int64_t kPeriod = 10'000;  // 100 Hz [us]

RamFilterConfig Config() {
  RamFilterConfig c;
  c.window_s = 0.2;                  // 0.5 mm of travel at 2.54 mm/s (the twin's default)
  c.position_time_constant_s = 0.2;  // one window (the twin's default)
  return c;
}

double Ramp(std::int64_t k) {
  return -1.27e-3 + kSpeed * static_cast<double>(k * kPeriod) * 1e-6;
}

// Once the window is full, a ramp comes out exact: position to 1e-12 m (round-off of the sums
// over 20 samples of ~1e-3 m), velocity to 1e-9 m/s.
TEST(RamFilter, ConstantSpeedPassesWithoutLag) {
  RamFilter f(Config());
  for (std::int64_t k = 0; k < 200; ++k) {
    const RamEstimate e = f.Add(k * kPeriod, Ramp(k));
    if (k < 60) continue;  // window full (20 samples) and the start-up pull settled
    EXPECT_NEAR(e.die_position_m, Ramp(k), 1e-12) << k;
    EXPECT_NEAR(e.velocity_m_per_s, kSpeed, 1e-9) << k;
  }
}

// 1 um of white noise (the press logs' sensor noise) at 100 Hz: unfiltered, the die velocity
// from sample to sample would scatter by sqrt(2) x 1 um / 10 ms = 141 um/s. After the filter the
// standard deviation of (s_k - s_(k-1)) / dt - v must be below 10 um/s (0.4 % of the ram speed;
// the estimate of the 20-point Hann-weighted slope plus the pull is about 5 um/s), and the die
// position stays within 1.5 um of the true ramp.
TEST(RamFilter, MicrometreNoiseBecomesSmallVelocityNoise) {
  RamFilter f(Config());
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-6);
  double previous = 0, sum2 = 0, worst = 0;
  int n = 0;
  for (std::int64_t k = 0; k < 3000; ++k) {
    const RamEstimate e = f.Add(k * kPeriod, Ramp(k) + noise(rng));
    if (k > 100) {
      const double dv = (e.die_position_m - previous) / (kPeriod * 1e-6) - kSpeed;
      sum2 += dv * dv;
      ++n;
      worst = std::max(worst, std::abs(e.die_position_m - Ramp(k)));
    }
    previous = e.die_position_m;
  }
  EXPECT_LT(std::sqrt(sum2 / n), 10e-6);
  EXPECT_LT(worst, 1.5e-6);
}

// At a reversal (down at 2.54 mm/s, then up at the same speed) the die runs on: it must turn
// within 0.12 s (the slope's delay is about half the 0.2 s window), trail the true ram by less
// than 0.5 mm (5.08 mm/s of velocity change times about 0.085 s), and be back within 5 um of it
// 1.5 s later (the slope settles after one window, the position then with tau = 0.2 s).
TEST(RamFilter, ReversalIsFollowedWithBoundedRunOn) {
  RamFilter f(Config());
  const std::int64_t k_rev = 300;
  double peak = -1, overshoot = 0;
  std::int64_t k_peak = 0;
  RamEstimate e;
  for (std::int64_t k = 0; k <= k_rev + 150; ++k) {
    const double x = k <= k_rev ? Ramp(k) : 2 * Ramp(k_rev) - Ramp(k);
    e = f.Add(k * kPeriod, x);
    if (e.die_position_m > peak) {
      peak = e.die_position_m;
      k_peak = k;
    }
    overshoot = std::max(overshoot, e.die_position_m - x);
  }
  EXPECT_LE((k_peak - k_rev) * kPeriod, 120'000);
  EXPECT_LT(overshoot, 0.5e-3);
  RecordProperty("overshoot_m", std::to_string(overshoot));
  RecordProperty("turn_s", std::to_string(static_cast<double>((k_peak - k_rev) * kPeriod) * 1e-6));
  EXPECT_NEAR(e.die_position_m, 2 * Ramp(k_rev) - Ramp(k_rev + 150), 5e-6);
}

TEST(RamFilter, ShiftingAllTimesChangesNothing) {
  RamFilter a(Config()), b(Config());
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-6);
  const std::int64_t shift = 123'456'789'012;  // 34 h of press time [us]
  for (std::int64_t k = 0; k < 500; ++k) {
    const double x = Ramp(k) + noise(rng);
    const RamEstimate ea = a.Add(k * kPeriod, x);
    const RamEstimate eb = b.Add(shift + k * kPeriod, x);
    ASSERT_EQ(ea.die_position_m, eb.die_position_m) << k;  // bit for bit
    ASSERT_EQ(ea.velocity_m_per_s, eb.velocity_m_per_s) << k;
  }
}

// A 0.15 s dropout (shorter than the 0.2 s hold) inside a 0.2 s window: the samples before it
// carry the speed across, and a ramp still comes out exact (1e-12 m).
TEST(RamFilter, DropoutShorterThanTheHoldIsBridged) {
  RamFilter f(Config());
  RamEstimate e;
  for (std::int64_t k = 0; k < 100; ++k)
    f.Add(k * kPeriod, Ramp(k));
  e = f.Add(115 * kPeriod, Ramp(115));
  EXPECT_GE(e.samples, RamFilter::kMinFitSamples);
  EXPECT_NEAR(e.die_position_m, Ramp(115), 1e-12);
  EXPECT_NEAR(e.velocity_m_per_s, kSpeed, 1e-9);
}

TEST(RamFilter, ResetStartsAfreshFromTheNextSample) {
  RamFilter f(Config());
  for (std::int64_t k = 0; k < 50; ++k)
    f.Add(k * kPeriod, Ramp(k));
  f.Reset();
  const RamEstimate e = f.Add(10'000'000, 5e-3);
  EXPECT_EQ(e.samples, 1);
  EXPECT_EQ(e.die_position_m, 5e-3);
  EXPECT_EQ(e.velocity_m_per_s, 0.0);
}

TEST(RamFilter, NonPositiveSettingIsRejectedNamingIt) {
  RamFilterConfig c = Config();
  c.window_s = 0;
  EXPECT_THROW(RamFilter{c}, std::invalid_argument);
  c = Config();
  c.position_time_constant_s = -1;
  EXPECT_THROW(RamFilter{c}, std::invalid_argument);
}

TEST(RamFilter, AddingSamplesAllocatesNothing) {
  RamFilter f(Config());
  forgetwin::test::HeapGuard guard("RamFilter::Add");
  // More samples than the ring holds, so that it wraps.
  for (std::int64_t k = 0; k < 3 * static_cast<std::int64_t>(RamFilter::kCapacity); ++k) {
    f.Add(k * kPeriod, Ramp(k));
  }
}

}  // namespace
}  // namespace forgetwin::twin
