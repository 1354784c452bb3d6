#include "core/units.h"
#include "servo/tag_tracker.h"

#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eyeloop::servo {
namespace {

Eigen::Isometry3d Tilted(double tilt_deg) {
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal() *
                 Eigen::AngleAxisd(tilt_deg * kDegree, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cMo.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  return cMo;
}

// The estimator's view of a tag tilted by +tilt: its best fit and the mirror pose at -tilt.
vision::TargetObservation Ambiguous(double best_tilt_deg, double best_rms, double other_tilt_deg,
                                    double other_rms) {
  vision::TargetObservation observation;
  observation.detected = true;
  observation.cMo = Tilted(best_tilt_deg);
  observation.reprojection_rms_px = best_rms;
  observation.alternative_cMo = Tilted(other_tilt_deg);
  observation.alternative_reprojection_rms_px = other_rms;
  return observation;
}

TEST(TagTrackerTest, WithoutHistoryTheBetterFitIsTaken) {
  TagTracker tracker;
  const TrackedTag tag = tracker.Choose(Ambiguous(-5.0, 0.10, 5.0, 0.11), 1'000'000);
  EXPECT_TRUE(test::PosesNear(tag.cMo, Tilted(-5.0), 1e-12, 1e-12));
  EXPECT_FALSE(tag.took_alternative);
}

TEST(TagTrackerTest, KeepsThePoseThatContinuesTheHistoryWhenTheFitsAreClose) {
  TagTracker tracker;
  tracker.Choose(Ambiguous(5.0, 0.10, -5.0, 0.30), 1'000'000);
  // The next image's noise makes the mirror pose fit slightly better: the tracker stays.
  const TrackedTag tag = tracker.Choose(Ambiguous(-5.2, 0.10, 5.1, 0.12), 1'033'000);
  EXPECT_TRUE(tag.took_alternative);
  EXPECT_TRUE(test::PosesNear(tag.cMo, Tilted(5.1), 1e-12, 1e-12));
  EXPECT_DOUBLE_EQ(tag.reprojection_rms_px, 0.12);
  EXPECT_EQ(tracker.alternatives_taken(), 1);
}

TEST(TagTrackerTest, CandidatesCloserThanAFlipAreOnePoseAndTheBetterFitIsKept) {
  TagTracker tracker;
  tracker.Choose(Ambiguous(0.3, 0.10, -0.3, 0.11), 1'000'000);
  // A nearly frontal tag: the two candidates are 0.6 deg apart; continuity would keep +0.3.
  const TrackedTag tag = tracker.Choose(Ambiguous(-0.3, 0.10, 0.3, 0.11), 1'033'000);
  EXPECT_FALSE(tag.took_alternative);
  EXPECT_TRUE(test::PosesNear(tag.cMo, Tilted(-0.3), 1e-12, 1e-12));
}

TEST(TagTrackerTest, TheImagesWinWhenTheAlternativeFitsFarWorse) {
  TagTracker tracker;
  tracker.Choose(Ambiguous(5.0, 0.10, -5.0, 0.30), 1'000'000);
  const TrackedTag tag = tracker.Choose(Ambiguous(-5.0, 0.10, 5.0, 2.0), 1'033'000);
  EXPECT_FALSE(tag.took_alternative);
  EXPECT_TRUE(test::PosesNear(tag.cMo, Tilted(-5.0), 1e-12, 1e-12));
}

TEST(TagTrackerTest, HistoryIsForgottenAfterTheMemoryTime) {
  TagTrackerOptions options;
  options.memory_s = 0.5;
  TagTracker tracker(options);
  tracker.Choose(Ambiguous(5.0, 0.10, -5.0, 0.30), 1'000'000);
  EXPECT_FALSE(tracker.Choose(Ambiguous(-5.0, 0.10, 5.0, 0.11), 1'600'000).took_alternative);
  tracker.Reset();
  EXPECT_FALSE(tracker.Choose(Ambiguous(5.0, 0.10, -5.0, 0.11), 1'610'000).took_alternative);
}

TEST(TagTrackerTest, AnUnambiguousObservationIsTakenAsItIs) {
  TagTracker tracker;
  tracker.Choose(Ambiguous(5.0, 0.10, -5.0, 0.30), 1'000'000);
  vision::TargetObservation observation = Ambiguous(-5.0, 0.10, 5.0, 0.11);
  observation.alternative_cMo.reset();
  EXPECT_TRUE(
      test::PosesNear(tracker.Choose(observation, 1'033'000).cMo, Tilted(-5.0), 1e-12, 1e-12));
}

}  // namespace
}  // namespace eyeloop::servo
