// vision/intrinsics_agreement.h: models agree by what they do to pixels, not by their digits.
#include "vision/intrinsics_agreement.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eyeloop::vision {
namespace {

CameraIntrinsics Camera(double px, unsigned width = 640, unsigned height = 480) {
  CameraIntrinsics intrinsics = MakeIntrinsicsWithoutDistortion(px, px, 320.0, 240.0);
  intrinsics.image_width = width;
  intrinsics.image_height = height;
  return intrinsics;
}

CameraIntrinsics WithK1(double k1) {
  CameraIntrinsics intrinsics = Camera(600.0);
  intrinsics.distortion.model = DistortionModel::kRadialTangential;
  intrinsics.distortion.coefficients[0] = k1;
  return intrinsics;
}

TEST(IntrinsicsAgreementTest, AModelAgreesWithItselfAndWithItsRoundedPrint) {
  EXPECT_FALSE(IntrinsicsDisagreement(WithK1(-0.3), WithK1(-0.3)));
  // A file printing 4 decimals of k1 and px: far below 0.05 px over the image.
  CameraIntrinsics rounded = WithK1(-0.30004);
  rounded.px = rounded.py = 600.0004;
  EXPECT_FALSE(IntrinsicsDisagreement(WithK1(-0.3), rounded));
  // A servo whose intrinsics state no size agrees with any size.
  CameraIntrinsics sizeless = Camera(600.0, 0, 0);
  EXPECT_FALSE(IntrinsicsDisagreement(sizeless, Camera(600.0)));
}

TEST(IntrinsicsAgreementTest, ADifferentFocalLengthLensOrSizeDisagrees) {
  // 10 px of focal length: (320, 240) 10 / 600 = (5.3, 4.0) px, 6.7 px, at the corners.
  const auto focal = IntrinsicsDisagreement(Camera(600.0), Camera(610.0));
  ASSERT_TRUE(focal);
  EXPECT_NE(focal->find("differ by up to 6.66"), std::string::npos) << *focal;
  EXPECT_NE(focal->find("at pixel (0, 0)"), std::string::npos) << *focal;
  // The distortion ignored: tens of pixels at the corners.
  const auto lens = IntrinsicsDisagreement(Camera(600.0), WithK1(-0.3));
  ASSERT_TRUE(lens);
  EXPECT_NE(lens->find("radial-tangential distortion k1 -0.3"), std::string::npos) << *lens;
  const auto size = IntrinsicsDisagreement(Camera(600.0, 1280, 720), Camera(600.0));
  ASSERT_TRUE(size);
  EXPECT_NE(size->find("the camera's images are 640x480 but this node's intrinsics are for "
                       "1280x720"),
            std::string::npos)
      << *size;
}

TEST(IntrinsicsAgreementTest, JustBelowAndJustAboveTheThreshold) {
  // At the image's left edge (u = 0), a focal length px' moves the pixel by 320 (px' / px - 1).
  const double below = 600.0 * (1.0 + 0.8 * kIntrinsicsAgreementPx / 320.0);
  const double above = 600.0 * (1.0 + 1.2 * kIntrinsicsAgreementPx / 320.0);
  EXPECT_FALSE(IntrinsicsDisagreement(Camera(600.0), Camera(below)));
  EXPECT_TRUE(IntrinsicsDisagreement(Camera(600.0), Camera(above)));
}

}  // namespace
}  // namespace eyeloop::vision
