// What calibrate advises when the data fall short (app/estimate_advice.h): the axis to turn
// about, rotations or translations to add, or what to check; nothing for a full verdict.
#include "app/estimate_advice.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace eyeloop::app {
namespace {

using ::testing::HasSubstr;

TEST(EstimateAdviceTest, EachVerdictSaysWhatToDoNext) {
  calib::HandEyeEstimate estimate;
  EstimateJsonContext context;
  estimate.observability = calib::Observability::kFull;
  EXPECT_EQ(Advice(estimate, context), "");
  estimate.observability = calib::Observability::kTranslationUpToLine;
  estimate.free_translation_axis = Eigen::Vector3d(0.0, 0.6, 0.8);
  EXPECT_THAT(Advice(estimate, context),
              HasSubstr("rotate about an axis not parallel to (0.00, 0.60, 0.80) (the flange "
                        "frame) to determine the translation along it"));
  context.eye_to_hand = true;
  EXPECT_THAT(Advice(estimate, context), HasSubstr("(the robot's base frame)"));
  context.eye_to_hand = false;
  estimate.observability = calib::Observability::kRotationOnly;
  EXPECT_THAT(Advice(estimate, context), HasSubstr("about at least two different axes"));
  context.scale_requested = true;
  EXPECT_THAT(Advice(estimate, context), HasSubstr("the robot must translate too"));
  estimate.observability = calib::Observability::kUnobservable;
  EXPECT_THAT(Advice(estimate, context), HasSubstr("at least 3 stations"));
  estimate.observability = calib::Observability::kInconsistent;
  EXPECT_THAT(Advice(estimate, context), HasSubstr("paired"));
}

}  // namespace
}  // namespace eyeloop::app
