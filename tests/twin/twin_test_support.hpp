// Shared helpers of the twin's tests: the test case, the shared press logs as measurement
// messages, and synthetic ramps.
#pragma once

#include <cstdint>
#include <filesystem>
#include <random>
#include <vector>

#include "forgetwin/lcmt_press_measurement.hpp"
#include "replay/presslog/csv_reader.hpp"
#include "solver/sim/case.hpp"
#include "twin/measurement_conversion.hpp"

namespace forgetwin::twin::test {

inline const std::filesystem::path kSourceDir = FORGETWIN_SOURCE_DIR;
inline const std::filesystem::path kLogDir = kSourceDir / "tests/data/press-logs";
inline const std::filesystem::path kNominalLog = kLogDir / "axial-7075-673K-2.54mm_s.csv";
inline const std::filesystem::path kFaultyLog = kLogDir / "axial-7075-673K-2.54mm_s-faulty.csv";
// The seed's 673 K axial test, coarse (4 particles across the radius) so that a log runs fast.
inline const std::filesystem::path kTestCase = kSourceDir / "tests/twin/data/twin-673K.toml";

inline const sim::Case& TestCase() {
  static const sim::Case c = sim::ReadCase(kTestCase);
  return c;
}

// The rows of a CSV press log as messages, sequence = row index.
inline std::vector<lcmt_press_measurement> ReadLog(const std::filesystem::path& csv) {
  std::vector<lcmt_press_measurement> out;
  const std::vector<PressSample> rows = presslog::ReadPressCsv(csv);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    out.push_back(ToMeasurement(rows[i], static_cast<std::int64_t>(i)));
  }
  return out;
}

// A measurement with every quantity valid: ram position [m] at press time [us], 50 kN, 673.15 K.
inline lcmt_press_measurement Sample(std::int64_t utime, double ram_position_m,
                                     std::int64_t sequence) {
  lcmt_press_measurement m{};
  m.utime = utime;
  m.sequence = sequence;
  m.ram_position_m = ram_position_m;
  m.measured_load_N = 50e3;
  m.billet_temperature_K = 673.15;
  m.top_die_temperature_K = 673.15;
  m.bottom_die_temperature_K = 673.15;
  m.validity = lcmt_press_measurement::VALID_ALL;
  return m;
}

// The press log's motion as an exact ramp: from x0 [m] down at `speed` [m/s] to `end_stroke`
// [m], then back up at the same speed, sampled every `period_us` for `duration_s`; plus
// Gaussian noise of `noise_m` [m] standard deviation from a fixed seed (0: none).
inline std::vector<lcmt_press_measurement> Ramp(double x0, double speed, double end_stroke,
                                                std::int64_t period_us, double duration_s,
                                                double noise_m, std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double t_reverse = (end_stroke - x0) / speed;
  std::vector<lcmt_press_measurement> out;
  for (std::int64_t k = 0; static_cast<double>(k * period_us) * 1e-6 <= duration_s + 1e-9; ++k) {
    const double t = static_cast<double>(k * period_us) * 1e-6;
    const double x = t <= t_reverse ? x0 + speed * t : end_stroke - speed * (t - t_reverse);
    const double noise = noise_m > 0.0 ? noise_m * gauss(rng) : 0.0;
    out.push_back(Sample(k * period_us, x + noise, k));
  }
  return out;
}

}  // namespace forgetwin::twin::test
