#include "twin/ram_filter.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace forgetwin::twin {

namespace {

constexpr double kMicrosecond_s = 1e-6;
constexpr double kPi = 3.14159265358979323846;

void RequirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("ram filter: ") + name + " = " + std::to_string(value) +
                                " s; expected a finite value > 0 s");
  }
}

}  // namespace

RamFilter::RamFilter(const RamFilterConfig& config) : config_(config) {
  RequirePositive(config.window_s, "window_s");
  RequirePositive(config.hold_s, "hold_s");
  RequirePositive(config.position_time_constant_s, "position_time_constant_s");
  window_us_ = static_cast<std::int64_t>(std::llround(config.window_s * 1e6));
  hold_us_ = static_cast<std::int64_t>(std::llround(config.hold_s * 1e6));
}

void RamFilter::Reset() {
  count_ = 0;
  last_ = RamEstimate{};
}

const RamFilter::Point& RamFilter::Recent(std::size_t age) const {
  return ring_[(newest_ + kCapacity - age) % kCapacity];
}

// Samples in the fit: those within window_s of the newest; if fewer than kMinFitSamples, the
// most recent older ones within hold_s (bridging a dropout with the speed before it).
int RamFilter::FitSamples(std::int64_t now) const {
  std::size_t n = 1;
  while (n < count_ && now - Recent(n).utime <= window_us_)
    ++n;
  while (n < count_ && n < static_cast<std::size_t>(kMinFitSamples) &&
         now - Recent(n).utime <= hold_us_) {
    ++n;
  }
  return static_cast<int>(n);
}

// Weighted least-squares line through the n newest points, in times relative to the newest (so
// that a shift of the whole log changes nothing), evaluated at the newest time. The weights are a
// Hann window over the points' ages, w_j = sin^2(pi (j + 1) / (n + 1)) for equally spaced
// points: tapering both ends makes the fit's slope a smooth FIR whose response falls as 1/f^3
// beyond its main lobe, where a plain (rectangular) fit falls only as 1/f. Any weights keep the
// fit exact for a straight line, so a constant ram speed still passes without lag. Two passes
// (weighted means, then centred sums) keep the sums well conditioned; fixed order, reproducible.
void RamFilter::Fit(int n, double& position_m, double& velocity_m_per_s) const {
  const std::int64_t now = Recent(0).utime;
  const double span = static_cast<double>(now - Recent(static_cast<std::size_t>(n - 1)).utime);
  const double pad = n > 1 ? span / (n - 1) : 1.0;  // one mean spacing beyond each end, us
  double sw = 0, mean_t = 0, mean_x = 0;
  for (int j = 0; j < n; ++j) {
    const Point& p = Recent(static_cast<std::size_t>(j));
    const double age = static_cast<double>(now - p.utime);
    const double s = std::sin(kPi * (age + pad) / (span + 2.0 * pad));
    const double w = s * s;
    sw += w;
    mean_t += w * static_cast<double>(p.utime - now) * kMicrosecond_s;
    mean_x += w * p.x;
  }
  mean_t /= sw;
  mean_x /= sw;
  double stt = 0, stx = 0;
  for (int j = 0; j < n; ++j) {
    const Point& p = Recent(static_cast<std::size_t>(j));
    const double age = static_cast<double>(now - p.utime);
    const double s = std::sin(kPi * (age + pad) / (span + 2.0 * pad));
    const double w = s * s;
    const double dt = static_cast<double>(p.utime - now) * kMicrosecond_s - mean_t;
    stt += w * dt * dt;
    stx += w * dt * (p.x - mean_x);
  }
  velocity_m_per_s = stt > 0 ? stx / stt : 0.0;
  position_m = mean_x - velocity_m_per_s * mean_t;
}

RamEstimate RamFilter::Add(std::int64_t utime, double position_m) {
  const bool first = count_ == 0;
  const double dt = first ? 0.0 : static_cast<double>(utime - last_utime_) * kMicrosecond_s;
  newest_ = (newest_ + 1) % kCapacity;
  ring_[newest_] = Point{utime, position_m};
  if (count_ < kCapacity) ++count_;
  last_utime_ = utime;

  RamEstimate e;
  e.samples = FitSamples(utime);
  Fit(e.samples, e.fit_position_m, e.velocity_m_per_s);
  if (first) {
    e.die_position_m = e.fit_position_m;
  } else {
    // Integrate the fitted velocity, then relax towards the fitted position (implicit in tau:
    // stable for any dt, g -> 1 for a long gap).
    const double predicted = last_.die_position_m + e.velocity_m_per_s * dt;
    const double g = dt / (config_.position_time_constant_s + dt);
    e.die_position_m = predicted + g * (e.fit_position_m - predicted);
  }
  last_ = e;
  return e;
}

}  // namespace forgetwin::twin
