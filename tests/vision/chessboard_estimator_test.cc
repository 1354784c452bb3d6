#include "vision/chessboard_estimator.h"

#include "core/input_error.h"
#include "core/units.h"
#include "test_utilities/eigen_compare.h"
#include "vision/synthetic_camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <iostream>
#include <random>

namespace eyeloop::vision {
namespace {

using test::kHeight;
using test::kWidth;
using test::PosesNear;
using test::TestIntrinsics;
constexpr int kCols = 9;
constexpr int kRows = 6;
constexpr double kSquare = 0.025;

ChessboardOptions Board() {
  ChessboardOptions options;
  options.cols = kCols;
  options.rows = kRows;
  options.square_size_m = kSquare;
  return options;
}

// cMo with the board centre near the optical axis at depth 0.5..0.6 m, tilted up to `max_tilt`
// and turned by any angle in its plane; the board and its margin inside the image.
Eigen::Isometry3d RandomBoardPose(std::mt19937& rng, const CameraIntrinsics& intrinsics,
                                  double max_tilt) {
  std::uniform_real_distribution<double> depth(0.5, 0.6);
  std::uniform_real_distribution<double> offset(-0.03, 0.03);
  std::uniform_real_distribution<double> spin(-M_PI, M_PI);
  std::uniform_real_distribution<double> tilt(0.0, max_tilt);
  const Eigen::Vector3d o_centre((kCols - 1) * kSquare / 2.0, (kRows - 1) * kSquare / 2.0, 0.0);
  for (;;) {
    Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
    const Eigen::Matrix3d spun =
        Eigen::AngleAxisd(spin(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    cMo.linear() = spun * test::TiltAboutRandomInPlaneAxis(rng, tilt(rng));
    const Eigen::Vector3d c_centre{offset(rng), offset(rng), depth(rng)};
    cMo.translation() = c_centre - cMo.linear() * o_centre;
    if (test::AllInImage(intrinsics, kWidth, kHeight, cMo,
                         test::ChessboardOutline(kCols, kRows, kSquare), 3.0)) {
      return cMo;
    }
  }
}

struct Accuracy {
  double angle = 0.0, distance = 0.0, rms = 0.0;
  void Add(const TargetObservation& observation, const Eigen::Isometry3d& cMo) {
    angle = std::max(angle, test::RotationErrorRad(observation.cMo.linear(), cMo.linear()));
    distance = std::max(distance, (observation.cMo.translation() - cMo.translation()).norm());
    rms = std::max(rms, observation.reprojection_rms_px);
  }
  void Print(const std::string& what) const {
    std::cout << what << ": worst rotation error " << angle / kDegree
              << " deg, worst translation error " << distance * 1e3
              << " mm, worst reprojection RMS " << rms << " px\n";
  }
};

TEST(ChessboardEstimatorTest, FrontalBoardHasTheDocumentedFrameAndCornerOrder) {
  std::mt19937 rng(1);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();  // rows horizontal, z into the board
  cMo.translation() = Eigen::Vector3d(-0.1, -0.06, 0.55);
  const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                            test::ChessboardTexture(kCols, kRows, kSquare), &rng);
  const TargetObservation observation = EstimateChessboardPose(image, intrinsics, Board());
  ASSERT_TRUE(observation.detected) << observation.reason;
  EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.2 * kDegree, 1e-3));
  ASSERT_EQ(observation.image_points_px.size(), static_cast<size_t>(kCols * kRows));
  // Point 0 is the top-left inner corner, point 1 right of it, point kCols below it.
  const Eigen::Vector2d first = ProjectToPixel(intrinsics, cMo.translation());
  EXPECT_LT((observation.image_points_px[0] - first).norm(), 0.1);
  EXPECT_GT(observation.image_points_px[1].x(), observation.image_points_px[0].x() + 20.0);
  EXPECT_GT(observation.image_points_px[kCols].y(), observation.image_points_px[0].y() + 20.0);
}

// 12 seeded poses turned by any angle in the board plane: the corner order (and so frame o)
// must follow the board, not OpenCV's choice of starting corner.
TEST(ChessboardEstimatorTest, RecoversSyntheticPosesWithinAMillimetreAndAFifthOfADegree) {
  std::mt19937 rng(424242);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  Accuracy accuracy;
  for (int trial = 0; trial < 12; ++trial) {
    const Eigen::Isometry3d cMo = RandomBoardPose(rng, intrinsics, 40.0 * kDegree);
    const GrayImage image =
        test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                          test::ChessboardTexture(kCols, kRows, kSquare), &rng, 2.0, 0.7);
    const TargetObservation observation = EstimateChessboardPose(image, intrinsics, Board());
    ASSERT_TRUE(observation.detected) << "trial " << trial << ": " << observation.reason;
    EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.2 * kDegree, 1e-3)) << "trial " << trial;
    EXPECT_LT(observation.reprojection_rms_px, 0.1) << "trial " << trial;
    accuracy.Add(observation, cMo);
  }
  accuracy.Print("chessboard 9x6 x 25 mm at 0.5-0.6 m, tilt <= 40 deg, 12 poses");
}

// A defocused lens (a blur of sigma 3.5 px): OpenCV's classic detector misses boards that its
// sector-based one (findChessboardCornersSB) finds; the estimator falls back on the latter, and
// cornerSubPix refines either's corners (docs/reference/targets.md has the comparison).
TEST(ChessboardEstimatorTest, FindsBlurredBoardsTheClassicDetectorMisses) {
  std::mt19937 rng(34);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  int classic = 0;
  int detected = 0;
  Accuracy accuracy;
  constexpr int kTrials = 6;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Eigen::Isometry3d cMo = RandomBoardPose(rng, intrinsics, 40.0 * kDegree);
    const GrayImage image =
        test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                          test::ChessboardTexture(kCols, kRows, kSquare), &rng, 2.0, 3.5, 2);
    const cv::Mat gray(image.height, image.width, CV_8UC1,
                       const_cast<std::uint8_t*>(image.pixels.data()));
    std::vector<cv::Point2f> corners;
    classic += cv::findChessboardCorners(gray, cv::Size(kCols, kRows), corners,
                                         cv::CALIB_CB_ADAPTIVE_THRESH |
                                             cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK)
                   ? 1
                   : 0;
    const TargetObservation observation = EstimateChessboardPose(image, intrinsics, Board());
    if (!observation.detected) continue;
    ++detected;
    EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.5 * kDegree, 1.5e-3)) << "trial " << trial;
    accuracy.Add(observation, cMo);
  }
  std::cout << "classic detector " << classic << " of " << kTrials << ", estimator " << detected
            << "\n";
  EXPECT_GT(detected, classic);
  EXPECT_GE(detected, kTrials - 1);
  accuracy.Print("chessboard 9x6, blur 3.5 px, noise 2 grey levels");
}

TEST(ChessboardEstimatorTest, RecoversPosesThroughRadialDistortion) {
  std::mt19937 rng(77);
  CameraIntrinsics intrinsics = TestIntrinsics();
  intrinsics.distortion = VispDistortion(-0.2, 0.21);
  Accuracy accuracy;
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Isometry3d cMo = RandomBoardPose(rng, intrinsics, 35.0 * kDegree);
    const GrayImage image =
        test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                          test::ChessboardTexture(kCols, kRows, kSquare), &rng, 2.0, 0.7);
    const TargetObservation observation = EstimateChessboardPose(image, intrinsics, Board());
    ASSERT_TRUE(observation.detected) << "trial " << trial << ": " << observation.reason;
    EXPECT_TRUE(PosesNear(observation.cMo, cMo, 0.2 * kDegree, 1e-3)) << "trial " << trial;
    EXPECT_LT(observation.reprojection_rms_px, 0.1) << "trial " << trial;
    accuracy.Add(observation, cMo);
  }
  accuracy.Print("chessboard with kud = -0.2, 6 poses");
  // The same image read without distortion fits several times worse: the model is really used.
  std::mt19937 again(77);
  const Eigen::Isometry3d cMo = RandomBoardPose(again, intrinsics, 35.0 * kDegree);
  const GrayImage image =
      test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                        test::ChessboardTexture(kCols, kRows, kSquare), &again, 2.0, 0.7);
  CameraIntrinsics undistorted = intrinsics;
  undistorted.distortion = {};
  const TargetObservation right = EstimateChessboardPose(image, intrinsics, Board());
  const TargetObservation wrong = EstimateChessboardPose(image, undistorted, Board());
  ASSERT_TRUE(right.detected && wrong.detected);
  EXPECT_GT(wrong.reprojection_rms_px, 3.0 * right.reprojection_rms_px);
}

// Whatever order a detector returns the corners in (either end first, rows either way), the
// canonical order is the board's own.
TEST(ChessboardEstimatorTest, CanonicalCornerOrderFollowsTheBoard) {
  std::mt19937 rng(12);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  for (const double spin : {0.0, 0.7, 2.0, -2.9}) {
    Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
    cMo.linear() = Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                   Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Vector3d o_centre((kCols - 1) * kSquare / 2.0, (kRows - 1) * kSquare / 2.0, 0.0);
    cMo.translation() = Eigen::Vector3d(0.0, 0.0, 0.55) - cMo.linear() * o_centre;
    const GrayImage image = test::RenderPlane(intrinsics, kWidth, kHeight, cMo,
                                              test::ChessboardTexture(kCols, kRows, kSquare), &rng);
    std::vector<Eigen::Vector2d> truth;
    for (int j = 0; j < kRows; ++j) {
      for (int i = 0; i < kCols; ++i) {
        truth.push_back(
            ProjectToPixel(intrinsics, cMo * Eigen::Vector3d(i * kSquare, j * kSquare, 0.0)));
      }
    }
    std::vector<Eigen::Vector2d> reversed(truth.rbegin(), truth.rend());
    std::vector<Eigen::Vector2d> rows_flipped;
    std::vector<Eigen::Vector2d> columns_flipped;
    for (int j = 0; j < kRows; ++j) {
      for (int i = 0; i < kCols; ++i) {
        rows_flipped.push_back(truth[static_cast<size_t>((kRows - 1 - j) * kCols + i)]);
        columns_flipped.push_back(truth[static_cast<size_t>(j * kCols + (kCols - 1 - i))]);
      }
    }
    for (const auto& given : {truth, reversed, rows_flipped, columns_flipped}) {
      const std::vector<Eigen::Vector2d> ordered =
          CanonicalChessboardCornerOrder(image, Board(), given);
      ASSERT_EQ(ordered.size(), truth.size());
      for (size_t k = 0; k < truth.size(); ++k) {
        ASSERT_TRUE(test::MatricesNear(ordered[k], truth[k], 1e-9))
            << "spin " << spin << ", corner " << k;
      }
    }
  }
  EXPECT_THROW(CanonicalChessboardCornerOrder(GrayImage{}, Board(), {}), InputError);
}

TEST(ChessboardEstimatorTest, OriginIsUniqueOnlyWithOneOddAndOneEvenCount) {
  EXPECT_TRUE(ChessboardOriginIsUnique({9, 6, 0.02}));
  EXPECT_TRUE(ChessboardOriginIsUnique({4, 7, 0.02}));
  EXPECT_FALSE(ChessboardOriginIsUnique({8, 6, 0.02}));
  EXPECT_FALSE(ChessboardOriginIsUnique({9, 7, 0.02}));
}

TEST(ChessboardEstimatorTest, AnImageWithoutABoardIsNotDetectedWithAReason) {
  std::mt19937 rng(2);
  const CameraIntrinsics intrinsics = TestIntrinsics();
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  cMo.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  const GrayImage image =
      test::RenderPlane(intrinsics, kWidth, kHeight, cMo, test::AprilTagTexture(1, 0.1), &rng);
  const TargetObservation observation = EstimateChessboardPose(image, intrinsics, Board());
  EXPECT_FALSE(observation.detected);
  EXPECT_EQ(observation.reason, "no chessboard with 9x6 inner corners found");
  EXPECT_TRUE(std::isnan(observation.reprojection_rms_px));
}

TEST(ChessboardEstimatorTest, BadInputThrows) {
  GrayImage image;
  image.width = kWidth;
  image.height = kHeight;
  image.pixels.assign(static_cast<size_t>(kWidth * kHeight), 128);
  image.name = "grey.png";
  const CameraIntrinsics intrinsics = TestIntrinsics();
  EXPECT_THROW(EstimateChessboardPose(image, intrinsics, {1, 6, 0.02}), InputError);
  EXPECT_THROW(EstimateChessboardPose(image, intrinsics, {9, 0, 0.02}), InputError);
  EXPECT_THROW(EstimateChessboardPose(image, intrinsics, {9, 6, 0.0}), InputError);
  EXPECT_THROW(EstimateChessboardPose(image, intrinsics, {9, 6, std::nan("")}), InputError);
  CameraIntrinsics sized = intrinsics;
  sized.image_width = 320;
  sized.image_height = 240;
  EXPECT_THROW(EstimateChessboardPose(image, sized, Board()), InputError);
  CameraIntrinsics broken = intrinsics;
  broken.px = -1.0;
  EXPECT_THROW(EstimateChessboardPose(image, broken, Board()), InputError);
}

}  // namespace
}  // namespace eyeloop::vision
