#include "twin/stroke_tracker.hpp"

#include <stdexcept>
#include <string>

namespace forgetwin::twin {

const char* ToString(Phase phase) {
  switch (phase) {
    case Phase::kWaiting:
      return "waiting";
    case Phase::kApproach:
      return "approach";
    case Phase::kContact:
      return "contact";
    case Phase::kForming:
      return "forming";
    case Phase::kRetraction:
      return "retraction";
  }
  return "unknown";
}

StrokeTracker::StrokeTracker(double moving_speed_m_per_s) : moving_speed_(moving_speed_m_per_s) {
  if (!(moving_speed_m_per_s > 0.0)) {
    throw std::invalid_argument(
        "stroke tracker: moving speed = " + std::to_string(moving_speed_m_per_s) +
        " m/s; expected a speed > 0 m/s");
  }
}

StrokeEvent StrokeTracker::Update(double position_m, double velocity_m_per_s) {
  StrokeEvent event;
  const Phase next = Next(position_m, velocity_m_per_s, event);
  if (next == Phase::kApproach && phase_ != Phase::kApproach) {
    event.approach_started = true;
    tracked_ = true;
  }
  if (event.contact) {
    ++stroke_;
    tracked_ = true;
    const double span = position_m - previous_position_;
    event.contact_fraction = span > 0.0 ? (0.0 - previous_position_) / span : 1.0;
  }
  phase_ = next;
  event.phase = next;
  previous_position_ = position_m;
  return event;
}

Phase StrokeTracker::Next(double x, double v, StrokeEvent& event) {
  const bool up = v < -moving_speed_;
  const bool down = v > moving_speed_;
  switch (phase_) {
    case Phase::kWaiting:
      if (x < 0.0) return Phase::kApproach;
      tracked_ = false;  // joined mid-stroke
      return up ? Phase::kRetraction : Phase::kForming;
    case Phase::kApproach:
      if (x < 0.0) return Phase::kApproach;
      event.contact = true;
      return Phase::kContact;
    case Phase::kContact:
    case Phase::kForming:
      if (up) return Phase::kRetraction;
      if (x < 0.0) return Phase::kApproach;  // backed off without a clear upward speed
      return Phase::kForming;
    case Phase::kRetraction:
      if (x < 0.0) return up ? Phase::kRetraction : Phase::kApproach;
      if (previous_position_ < 0.0) {  // came back down through 0 without stopping above it
        event.contact = true;
        return Phase::kContact;
      }
      return down ? Phase::kForming : Phase::kRetraction;
  }
  return phase_;
}

}  // namespace forgetwin::twin
