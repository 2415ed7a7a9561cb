#include "replay/calibrate/press_log_curve.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <sstream>

#include "replay/presslog/csv_reader.hpp"
#include "twin/input_validator.hpp"
#include "twin/measurement_conversion.hpp"

namespace forgetwin::replay {
namespace {

constexpr double kPi = 3.14159265358979323846;

// An accepted sample, with what a point needs of it.
struct Accepted {
  double time_s{};         // s
  double position_m{};     // m, downwards positive
  double load_N{};         // N; NaN when the sample had none of its own
  double temperature_K{};  // K; NaN when the sample had none of its own
  bool moving_down{};      // position above the previous accepted sample's
};

std::vector<Accepted> Validate(const std::vector<twin::PressSample>& samples) {
  twin::InputValidator validator(twin::ValidatorConfig{}, std::numeric_limits<double>::quiet_NaN(),
                                 std::numeric_limits<double>::quiet_NaN());
  std::vector<Accepted> out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const twin::Verdict v =
        validator.Validate(twin::ToMeasurement(samples[i], static_cast<std::int64_t>(i)));
    if (v.rejection != twin::Rejection::kNone) continue;
    const twin::ValidSample& s = validator.sample();
    const auto lost = static_cast<std::uint16_t>(v.dropped | v.missing);
    Accepted a;
    a.time_s = twin::UtimeToTime(s.utime);
    a.position_m = s.ram_position_m;
    a.load_N = (lost & twin::kValidLoad) != 0 ? std::numeric_limits<double>::quiet_NaN() : s.load_N;
    a.temperature_K = (lost & twin::kValidBilletTemperature) != 0
                          ? std::numeric_limits<double>::quiet_NaN()
                          : s.billet_temperature_K;
    a.moving_down = !out.empty() && a.position_m > out.back().position_m;
    out.push_back(a);
  }
  return out;
}

// Least-squares slope of position against time over the accepted samples [first, last], m/s.
double Slope(const std::vector<Accepted>& a, std::size_t first, std::size_t last) {
  const double n = static_cast<double>(last - first + 1);
  double mt = 0.0, mx = 0.0;
  for (std::size_t k = first; k <= last; ++k) {
    mt += a[k].time_s / n;
    mx += a[k].position_m / n;
  }
  double stx = 0.0, stt = 0.0;
  for (std::size_t k = first; k <= last; ++k) {
    stx += (a[k].time_s - mt) * (a[k].position_m - mx);
    stt += (a[k].time_s - mt) * (a[k].time_s - mt);
  }
  return stx / stt;
}

// Ram speed at accepted sample i (see the header), m/s; NaN with fewer than three samples.
double RamSpeed(const std::vector<Accepted>& a, std::size_t i, double half_travel_m) {
  std::size_t first = i, last = i;
  // a[k].moving_down: a[k] continues the downward run of a[k - 1].
  while (first > 0 && a[first].moving_down &&
         a[i].position_m - a[first - 1].position_m <= half_travel_m) {
    --first;
  }
  while (last + 1 < a.size() && a[last + 1].moving_down &&
         a[last + 1].position_m - a[i].position_m <= half_travel_m) {
    ++last;
  }
  if (last - first < 2) return std::numeric_limits<double>::quiet_NaN();
  return Slope(a, first, last);
}

void CheckOptions(const PressLogCurveOptions& o) {
  const auto bad = [](const std::string& what) { throw std::invalid_argument(what); };
  if (!(o.billet_height_m > 0.0)) bad("billet height must be > 0 mm");
  if (!(o.billet_diameter_m > 0.0)) bad("billet diameter must be > 0 mm");
  if (!(o.load_fraction > 0.0 && o.load_fraction < 1.0)) bad("load fraction must be in (0, 1)");
  if (!(o.rate_half_travel_m > 0.0)) bad("ram-speed fit travel must be > 0 mm");
}

}  // namespace

std::vector<PressLogPoint> FlowCurveFromPressLog(const std::vector<twin::PressSample>& samples,
                                                 const PressLogCurveOptions& options,
                                                 const std::string& source_name) {
  CheckOptions(options);
  const std::vector<Accepted> accepted = Validate(samples);
  double max_load_N = 0.0;
  for (const Accepted& a : accepted) {
    if (std::isfinite(a.load_N)) max_load_N = std::max(max_load_N, a.load_N);
  }
  const double threshold_N = options.load_fraction * max_load_N;
  const double h0 = options.billet_height_m;
  const double a0 = 0.25 * kPi * options.billet_diameter_m * options.billet_diameter_m;
  std::vector<PressLogPoint> points;
  for (std::size_t i = 0; i < accepted.size(); ++i) {
    const Accepted& a = accepted[i];
    const double h = h0 - a.position_m;
    if (!a.moving_down || !(a.load_N > threshold_N) || !std::isfinite(a.temperature_K) ||
        !(a.position_m > 0.0) || !(h > 0.0)) {
      continue;
    }
    const double v = RamSpeed(accepted, i, options.rate_half_travel_m);
    const double strain = std::log(h0 / h);
    // Past the deepest point already reached (noise at the bottom of the stroke, a second
    // stroke): no point, so that the curve's strain increases.
    if (!(v > 0.0) || (!points.empty() && !(strain > points.back().true_strain))) continue;
    points.push_back({a.time_s, a.temperature_K, v / h, strain, a.load_N * h / (a0 * h0)});
  }
  if (points.empty()) {
    std::ostringstream out;
    out << source_name << ": no sample in the compression window (ram moving down, past first "
        << "contact, load above " << options.load_fraction << " x the largest load of "
        << max_load_N * 1e-3 << " kN, with its own load and billet temperature); expected a "
        << "press log of a compression test";
    throw PressLogError(out.str());
  }
  return points;
}

std::vector<PressLogPoint> FlowCurveFromPressLogFile(const std::filesystem::path& path,
                                                     const PressLogCurveOptions& options) {
  std::vector<twin::PressSample> samples;
  try {
    samples = presslog::ReadPressCsv(path);
  } catch (const std::runtime_error& e) {
    throw PressLogError(e.what());
  }
  return FlowCurveFromPressLog(samples, options, path.string());
}

std::string FlowCurveCsv(const std::vector<PressLogPoint>& points, std::string_view comment) {
  std::ostringstream out;
  std::istringstream lines{std::string(comment)};
  for (std::string line; std::getline(lines, line);)
    out << (line.empty() ? "#" : "# " + line) << "\n";
  out << "temperature_K,strain_rate_per_s,true_strain,true_stress_MPa\n";
  for (const PressLogPoint& p : points) {
    out << std::fixed << std::setprecision(2) << p.temperature_K << "," << std::defaultfloat
        << std::setprecision(9) << p.strain_rate_per_s << "," << std::fixed << std::setprecision(6)
        << p.true_strain << "," << std::setprecision(4) << p.true_stress_Pa * 1e-6 << "\n";
  }
  return out.str();
}

}  // namespace forgetwin::replay
