// TargetCamera renders every printed target (sim/printed_target.h) so that its estimator
// (vision/) recovers the pose it was rendered at, through a pinhole and through a distorted lens.
#include "sim/printed_target.h"
#include "sim/target_camera.h"

#include "core/units.h"
#include "vision/apriltag_bundle_estimator.h"
#include "vision/apriltag_grid_estimator.h"
#include "vision/aruco_grid_estimator.h"
#include "vision/aruco_textures.h"
#include "vision/camera_intrinsics.h"
#include "vision/charuco_estimator.h"
#include "vision/chessboard_estimator.h"
#include "vision/circle_grid_estimator.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace eyeloop::sim {
namespace {

struct Board {
  std::string name;
  PrintedTarget printed;
  std::function<vision::TargetObservation(const vision::GrayImage&,
                                          const vision::CameraIntrinsics&)>
      estimate;
};

std::vector<Board> Boards() {
  std::vector<Board> boards;
  const vision::ChessboardOptions chessboard{9, 6, 0.025};
  boards.push_back({"chessboard", PrintedChessboard(chessboard),
                    [=](const vision::GrayImage& image, const vision::CameraIntrinsics& k) {
                      return vision::EstimateChessboardPose(image, k, chessboard);
                    }});
  const vision::CircleGridOptions circles{6, 6, 0.03};
  boards.push_back({"circle grid", PrintedCircleGrid(circles),
                    [=](const vision::GrayImage& image, const vision::CameraIntrinsics& k) {
                      return vision::EstimateCircleGridPose(image, k, circles);
                    }});
  const vision::CharucoOptions charuco = test::SevenByFiveCharuco();
  boards.push_back({"ChArUco", PrintedCharuco(charuco),
                    [=](const vision::GrayImage& image, const vision::CameraIntrinsics& k) {
                      return vision::EstimateCharucoPose(image, k, charuco);
                    }});
  vision::ArucoGridOptions aruco;
  aruco.markers_x = 4;
  aruco.markers_y = 3;
  aruco.marker_m = 0.04;
  aruco.separation_m = 0.01;
  aruco.dictionary = "4X4_50";
  boards.push_back({"ArUco grid", PrintedArucoGrid(aruco),
                    [=](const vision::GrayImage& image, const vision::CameraIntrinsics& k) {
                      return vision::EstimateArucoGridPose(image, k, aruco);
                    }});
  vision::AprilTagGridOptions grid;
  grid.cols = 3;
  grid.rows = 2;
  grid.tag_size_m = 0.04;
  grid.spacing_m = 0.06;
  const auto grid_estimator = std::make_shared<vision::AprilTagGridEstimator>(grid);
  boards.push_back({"AprilTag grid", PrintedAprilTagGrid(grid),
                    [=](const vision::GrayImage& image, const vision::CameraIntrinsics& k) {
                      return grid_estimator->Estimate(image, k);
                    }});
  vision::AprilTagBundleOptions bundle;
  bundle.tags = {{10, 0.05, {0.0, 0.0}, 0.0},
                 {20, 0.03, {0.09, 0.03}, 30.0 * kDegree},
                 {30, 0.04, {-0.02, -0.08}, -45.0 * kDegree}};
  const auto bundle_estimator = std::make_shared<vision::AprilTagBundleEstimator>(bundle);
  boards.push_back({"AprilTag bundle", PrintedAprilTagBundle(bundle),
                    [=](const vision::GrayImage& image, const vision::CameraIntrinsics& k) {
                      return bundle_estimator->Estimate(image, k);
                    }});
  return boards;
}

// The camera `depth` m in front of the page's centre, looking at it upright (cRp =
// diag(1, -1, -1)), tilted by `tilt` about the page's axis at `azimuth` from its x, and rolled by
// `roll` about its optical axis; cMo through the page frame.
Eigen::Isometry3d FacingPage(const PrintedTarget& printed, double depth, double tilt,
                             double azimuth, double roll) {
  Eigen::Isometry3d cMp = Eigen::Isometry3d::Identity();
  cMp.linear() = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                 Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal() *
                 Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0))
                     .toRotationMatrix();
  cMp.translation() = Eigen::Vector3d(0.0, 0.0, depth);
  return cMp * printed.pMo;
}

struct Errors {
  double translation_m = 0.0;
  double rotation_rad = 0.0;
};

Errors ErrorsOf(const vision::TargetObservation& observation, const Eigen::Isometry3d& cMo) {
  return {(observation.cMo.translation() - cMo.translation()).norm(),
          Eigen::AngleAxisd(observation.cMo.linear() * cMo.linear().transpose()).angle()};
}

void ExpectPosesRecovered(const vision::LensDistortion& lens, const char* what) {
  for (const Board& board : Boards()) {
    TargetCameraOptions options;
    options.target = std::make_shared<const PrintedTarget>(board.printed);
    options.distortion = lens;
    options.noise_grey_levels = 0.0;  // the rendering's own error, not the estimators' noise
    TargetCamera camera(options);
    const vision::CameraIntrinsics intrinsics = CameraIntrinsicsOf(options);
    const std::vector<Eigen::Isometry3d> poses = {
        FacingPage(board.printed, 0.45, 0.0, 0.0, 0.0),
        FacingPage(board.printed, 0.50, 25.0 * kDegree, 0.6, 10.0 * kDegree),
        FacingPage(board.printed, 0.55, 35.0 * kDegree, 2.4, -15.0 * kDegree),
    };
    for (size_t k = 0; k < poses.size(); ++k) {
      const vision::TargetObservation observation =
          board.estimate(camera.Render(poses[k]), intrinsics);
      ASSERT_TRUE(observation.detected)
          << board.name << " " << what << " pose " << k << ": " << observation.reason;
      const Errors errors = ErrorsOf(observation, poses[k]);
      std::printf("%s, %s, pose %zu: %zu points, %.3f mm, %.3f deg, rms %.3f px\n",
                  board.name.c_str(), what, k, observation.model_points_o.size(),
                  1e3 * errors.translation_m, errors.rotation_rad / kDegree,
                  observation.reprojection_rms_px);
      // Without noise, what is left is the estimators' own bias (OpenCV's ArUco corners fit
      // 0.2 px RMS; AprilTag's straight quad edges under a lens's curvature: 0.23 deg on the
      // bundle's three small tags seen frontally) and the texture's half texel on edges off its
      // grid (the bundle's turned tags): at most 0.35 mm and 0.23 deg here, 0.000 deg for the
      // frontal ChArUco board, whose squares lie on the texels.
      EXPECT_LT(errors.translation_m, 0.5e-3) << board.name << " " << what << " pose " << k;
      EXPECT_LT(errors.rotation_rad, 0.3 * kDegree) << board.name << " " << what << " pose " << k;
    }
  }
}

TEST(TargetCameraBoardsTest, EachBoardsEstimatorRecoversTheRenderedPose) {
  ExpectPosesRecovered(vision::LensDistortion{}, "pinhole");
}

TEST(TargetCameraBoardsTest, ThroughADistortedLensTheModelRecoversThePose) {
  vision::LensDistortion lens;
  lens.model = vision::DistortionModel::kRadialTangential;
  lens.coefficients = {-0.3, 0.08, 0.001, -0.0005, 0.0};
  ExpectPosesRecovered(lens, "k1 = -0.3");
}

TEST(TargetCameraBoardsTest, ThePageFrameCentresAndUprightsEveryTarget) {
  for (const Board& board : Boards()) {
    // The page's centre is p's origin, its corners at +-half its size.
    const Eigen::Vector3d centre(board.printed.page.center().x(), board.printed.page.center().y(),
                                 0.0);
    EXPECT_LT((board.printed.pMo * centre).norm(), 1e-12) << board.name;
    // z of p out of the printed face: o's z for the AprilTag family, -z for OpenCV's boards.
    const bool opencv = board.name.find("AprilTag") == std::string::npos;
    EXPECT_NEAR(board.printed.pMo.linear()(2, 2), opencv ? -1.0 : 1.0, 1e-12) << board.name;
  }
}

}  // namespace
}  // namespace eyeloop::sim
