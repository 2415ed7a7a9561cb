// Smoothing of the measured ram position before it drives the mass-scaled press model (issue 6).
//
// Why: the model is quasi-static only because its density is scaled up (wave speed c' = 200 to
// 1000 x the ram speed). Its contact layer answers a change of die velocity dv with an inertial
// stress of about rho' c' dv, i.e. a load of (M / c') A0 dv (M the p-wave modulus): 1e8 N per m/s
// at c' = 0.5 m/s, 2e7 N per m/s at 2.5 m/s. A raw 1 um sensor noise at 100 Hz gives
// sample-to-sample velocity noise of sqrt(2) x 1 um / 10 ms = 140 um/s: kilonewtons of spurious
// load, and it rings the model's lightly damped axial mode. The process itself is slow (the ram
// speed is constant over a stroke), so the die is driven by a smooth VELOCITY and only pulled
// gently towards the measured position.
//
// How, per accepted sample k at time t_k (deterministic, allocation-free, O(window) per sample):
//   1. a weighted least-squares line x = a + b (t - t_k) through the samples of the last
//      window_s (at least kMinFitSamples, reaching back up to hold_s to bridge a dropout), with
//      Hann weights over the samples' ages; its slope b_k is the ram velocity and a_k the
//      position at t_k;
//   2. the die position integrates the fitted velocity and relaxes towards the fitted position:
//        s_k = p_k + g (a_k - p_k),  p_k = s_(k-1) + b_k dt,  g = dt / (tau + dt),
//      with tau = position_time_constant_s and dt = t_k - t_(k-1).
// The twin's defaults (twin/twin_core.hpp): window_s = 0.5 mm of ram travel at the case's ram
// speed (0.2 s at 2.54 mm/s, 20 ms at 25.4 mm/s), tau = one window. With them, measured
// (tests/twin/ram_filter_test.cpp, twin_core_test.cpp):
//   - a ramp (constant ram speed) passes with no lag, exact to 1e-12 m, once the window is full;
//   - 1 um white noise at 100 Hz leaves a die-velocity noise below 10 um/s (from 141 um/s) and a
//     die position within 1.5 um of the true ramp; on the 673 K test case the predicted load then
//     stays within 0.15 % of the noise-free ramp's (about 15 % with the raw position);
//   - bandwidth (0.2 s window at 100 Hz, sinusoidal ram motion): the velocity estimate is down
//     3 dB at 3.9 Hz, 28 dB at 10 Hz, 55 dB at 20 Hz; the die position peaks at +2 dB near
//     1.5 Hz (the pull acting on the slope's delay), is down 3 dB at about 4.5 Hz and 25 dB at
//     10 Hz. Ram motion of a forging stroke is well inside that, sensor noise well outside;
//   - lag: none at constant speed. When the ram speed changes, the velocity follows with a delay
//     of about window_s / 2 (0.1 s): at the reversal at the end of forming the die goes 0.15 mm
//     deeper than the ram's bottom dead centre, turns within 0.12 s and trails the returning ram
//     by up to 0.39 mm (5.08 mm/s of velocity change); the predicted load therefore drops about
//     0.1 s after the measured one, and the predicted peak load is that of 0.15 mm more travel
//     (under 1 % at 673 K). The die is back on the ram within 5 um 1.5 s later.
// Times enter only as differences of integer utimes, so shifting a whole log in time gives
// identical outputs (the multi-stroke test relies on this).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace forgetwin::twin {

struct RamFilterConfig {
  double window_s = 0.2;                  // least-squares window, s
  double hold_s = 0.2;                    // dropouts up to this long are bridged by the fit, s
  double position_time_constant_s = 0.2;  // tau of the pull towards the fitted position, s
};

struct RamEstimate {
  double die_position_m = 0;    // s_k: what drives the model's top die, m (downwards +)
  double fit_position_m = 0;    // a_k: least-squares position at the sample's time, m
  double velocity_m_per_s = 0;  // b_k: least-squares ram velocity, m/s (downwards +); 0 if
                                // only one sample is in the window
  int samples = 0;              // samples in the fit, 1
};

class RamFilter {
 public:
  // Ring-buffer size: the window at up to 20 kHz for window_s = 0.1 s.
  static constexpr std::size_t kCapacity = 2048;
  // Fewest samples the fit reaches back for (within hold_s) when the window holds fewer.
  static constexpr int kMinFitSamples = 3;

  // Throws std::invalid_argument if window_s, hold_s or the time constant are not > 0.
  explicit RamFilter(const RamFilterConfig& config);

  // Forgets every sample: the next one starts afresh (after stale input, a clock restart).
  void Reset();

  // Adds an accepted sample (utime increasing) and returns the estimate at its time.
  RamEstimate Add(std::int64_t utime, double position_m);

  const RamEstimate& last() const { return last_; }
  const RamFilterConfig& config() const { return config_; }

 private:
  struct Point {
    std::int64_t utime = 0;  // us
    double x = 0;            // m
  };
  int FitSamples(std::int64_t now) const;
  void Fit(int n, double& position_m, double& velocity_m_per_s) const;
  const Point& Recent(std::size_t age) const;  // age 0 = newest

  RamFilterConfig config_;
  std::int64_t window_us_ = 0;
  std::int64_t hold_us_ = 0;
  std::array<Point, kCapacity> ring_{};
  std::size_t newest_ = 0;  // index of the newest point in ring_
  std::size_t count_ = 0;   // points held, <= kCapacity
  RamEstimate last_;
  std::int64_t last_utime_ = 0;
};

}  // namespace forgetwin::twin
