// twin/stroke_tracker: the phases of a press stroke from the filtered ram motion, the numbering
// of strokes, the contact instant, and a twin that joins in the middle of a stroke.
#include "twin/stroke_tracker.hpp"

#include <vector>

#include <gtest/gtest.h>

namespace forgetwin::twin {
namespace {

constexpr double kMoving = 0.254e-3;  // 10 % of 2.54 mm/s [m/s]
constexpr double kDown = 2.54e-3;     // [m/s]

TEST(StrokeTracker, OneStrokeGoesThroughApproachContactFormingRetraction) {
  StrokeTracker t(kMoving);
  std::vector<Phase> phases;
  for (double x : {-1e-3, -0.5e-3, 0.2e-3, 1e-3, 2e-3})
    phases.push_back(t.Update(x, kDown).phase);
  for (double x : {1.9e-3, 1.0e-3})
    phases.push_back(t.Update(x, -kDown).phase);
  EXPECT_EQ(phases, (std::vector<Phase>{Phase::kApproach, Phase::kApproach, Phase::kContact,
                                        Phase::kForming, Phase::kForming, Phase::kRetraction,
                                        Phase::kRetraction}));
  EXPECT_EQ(t.stroke(), 1);
}

TEST(StrokeTracker, ContactFractionInterpolatesTheZeroCrossing) {
  StrokeTracker t(kMoving);
  t.Update(-0.3e-3, kDown);
  const StrokeEvent e = t.Update(0.1e-3, kDown);
  EXPECT_TRUE(e.contact);
  EXPECT_NEAR(e.contact_fraction, 0.75, 1e-12);  // 0.3 of 0.4 mm
}

TEST(StrokeTracker, RetractionAboveContactThenDownAgainIsTheNextStroke) {
  StrokeTracker t(kMoving);
  t.Update(-1e-3, kDown);
  t.Update(1e-3, kDown);
  t.Update(0.5e-3, -kDown);
  EXPECT_EQ(t.Update(-0.5e-3, -kDown).phase, Phase::kRetraction);  // still going up
  const StrokeEvent approach = t.Update(-0.6e-3, 0.0);             // stopped above the billet
  EXPECT_EQ(approach.phase, Phase::kApproach);
  EXPECT_TRUE(approach.approach_started);
  t.Update(-0.2e-3, kDown);
  const StrokeEvent contact = t.Update(0.1e-3, kDown);
  EXPECT_TRUE(contact.contact);
  EXPECT_EQ(t.stroke(), 2);
}

TEST(StrokeTracker, RamTurningDownAgainDuringRetractionIsTheSameStroke) {
  StrokeTracker t(kMoving);
  t.Update(-1e-3, kDown);
  t.Update(1e-3, kDown);
  t.Update(0.9e-3, -kDown);
  EXPECT_EQ(t.Update(1.2e-3, kDown).phase, Phase::kForming);
  EXPECT_EQ(t.stroke(), 1);
}

TEST(StrokeTracker, JoiningInTheMiddleOfAStrokeIsUntrackedUntilTheNextApproach) {
  StrokeTracker t(kMoving);
  EXPECT_EQ(t.Update(3e-3, kDown).phase, Phase::kForming);
  EXPECT_FALSE(t.tracked());
  EXPECT_EQ(t.stroke(), 0);
  t.Update(2e-3, -kDown);
  t.Update(-0.5e-3, -kDown);
  EXPECT_TRUE(t.Update(-0.5e-3, 0.0).approach_started);
  EXPECT_TRUE(t.tracked());
}

TEST(StrokeTracker, NonPositiveMovingSpeedIsRejected) {
  EXPECT_THROW(StrokeTracker{0.0}, std::invalid_argument);
}

}  // namespace
}  // namespace forgetwin::twin
