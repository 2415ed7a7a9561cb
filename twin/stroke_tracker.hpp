// Recognition of the press's strokes from the filtered ram position and velocity (issue 6).
//
// The ram position is 0 at first contact with the billet and positive downwards. Phases:
//   approach    position < 0 (the die above the billet), before contact;
//   contact     the sample at which the position crosses 0 downwards: a new stroke (a new billet);
//   forming     position >= 0 and not moving up;
//   retraction  moving up (velocity below -moving_speed) after contact, at any position; it stays
//               retraction while the position is < 0 and the ram still goes up.
// A retraction that has come back above the contact point (position < 0) and stops or turns
// down again is the approach of the next billet. A forming stroke that is resumed during
// retraction (the ram turns down again, position >= 0) is the same stroke. A twin that joins in
// the middle of a stroke (the first position >= 0) cannot know the billet's history: that stroke
// is not tracked (untracked() is true) until the next approach.
#pragma once

#include <cstdint>

namespace forgetwin::twin {

enum class Phase : std::uint8_t { kWaiting, kApproach, kContact, kForming, kRetraction };

// Short lower-case name ("forming").
const char* ToString(Phase phase);

// What one sample did.
struct StrokeEvent {
  Phase phase = Phase::kWaiting;
  bool approach_started = false;  // this sample began an approach: the next billet is loaded
  bool contact = false;           // this sample crossed 0: a new stroke starts
  // For `contact`: the fraction (0, 1] of the interval from the previous sample at which the
  // position crossed 0, by linear interpolation, 1.
  double contact_fraction = 1.0;
};

class StrokeTracker {
 public:
  // `moving_speed_m_per_s` > 0: a velocity below minus this is "moving up" and above it
  // "moving down" (filtered velocity; about 10 % of the ram speed).
  explicit StrokeTracker(double moving_speed_m_per_s);

  // Advances by one accepted sample: die position [m, downwards +] and velocity [m/s].
  StrokeEvent Update(double position_m, double velocity_m_per_s);

  Phase phase() const { return phase_; }
  // Strokes (contacts) seen since start; 0 before the first contact, 1.
  std::int32_t stroke() const { return stroke_; }
  // False while in a stroke the twin joined in the middle of, or abandoned.
  bool tracked() const { return tracked_; }
  // Gives up the stroke in progress (its billet's history is lost, e.g. the input stopped for
  // longer than a plausible dwell): untracked until the next approach, like a stroke joined in
  // the middle.
  void Abandon() { tracked_ = false; }

 private:
  Phase Next(double position_m, double velocity_m_per_s, StrokeEvent& event);

  double moving_speed_;
  Phase phase_ = Phase::kWaiting;
  std::int32_t stroke_ = 0;
  bool tracked_ = true;
  double previous_position_ = 0;  // m
};

}  // namespace forgetwin::twin
