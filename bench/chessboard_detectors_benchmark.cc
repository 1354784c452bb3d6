// OpenCV's two chessboard detectors on synthetic images, by blur and noise: how often each finds
// the board, and the RMS error of its corners against the true projections, alone and refined by
// cornerSubPix (docs/reference/targets.md).
//   build/bin/bench_chessboard_detectors [poses per cell, default 12]
// Images: 640x480, px 600, a 9x6 board of 25 mm squares at 0.45-0.8 m, tilted up to 34 deg about
// each in-plane axis and turned up to 17 deg, rendered by tests/vision/synthetic_camera.h (3x3
// supersamples), then blurred and noised; seeded, so a run repeats.
#include "vision/camera_intrinsics.h"
#include "vision/synthetic_camera.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace eyeloop;

constexpr int kCols = 9;
constexpr int kRows = 6;
constexpr double kSquare = 0.025;

struct Tally {
  int found = 0;
  double squared_error = 0.0;
  void Add(const std::vector<cv::Point2f>& corners, const std::vector<Eigen::Vector2d>& truth) {
    // The detectors may start from either end of the board: each corner against its nearest.
    double sum = 0.0;
    for (const cv::Point2f& corner : corners) {
      double best = INFINITY;
      for (const Eigen::Vector2d& point : truth) {
        best = std::min(best, (Eigen::Vector2d(corner.x, corner.y) - point).squaredNorm());
      }
      sum += best;
    }
    squared_error += sum / static_cast<double>(corners.size());
    ++found;
  }
  double Rms() const { return found ? std::sqrt(squared_error / found) : NAN; }
};

void Refine(const cv::Mat& gray, std::vector<cv::Point2f>* corners) {
  cv::cornerSubPix(gray, *corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
}

}  // namespace

int main(int argc, char** argv) {
  const int poses = argc > 1 ? std::atoi(argv[1]) : 12;
  if (poses < 1) {
    std::fprintf(stderr, "usage: bench_chessboard_detectors [poses per cell, >= 1]\n");
    return 2;
  }
  const vision::CameraIntrinsics intrinsics =
      vision::MakeIntrinsicsWithoutDistortion(600, 602, 321.5, 238.7);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> tilt(-0.6, 0.6);
  std::uniform_real_distribution<double> spin(-0.3, 0.3);
  std::uniform_real_distribution<double> depth(0.45, 0.8);
  std::printf(
      "blur_px,noise_grey,images,classic_found,classic_subpix_rms_px,sb_found,sb_rms_px,"
      "sb_subpix_rms_px\n");
  for (const double blur : {0.0, 0.7, 1.5, 2.5, 3.5}) {
    for (const double noise : {2.0, 10.0}) {
      Tally classic, sector, sector_refined;
      for (int k = 0; k < poses;) {
        Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
        cMo.linear() = (Eigen::AngleAxisd(spin(rng), Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                        Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()))
                           .toRotationMatrix();
        const Eigen::Vector3d o_centre((kCols - 1) * kSquare / 2, (kRows - 1) * kSquare / 2, 0);
        cMo.translation() = Eigen::Vector3d(0, 0, depth(rng)) - cMo.linear() * o_centre;
        if (!test::AllInImage(intrinsics, 640, 480, cMo,
                              test::ChessboardOutline(kCols, kRows, kSquare), 3.0)) {
          continue;
        }
        ++k;
        vision::GrayImage image =
            test::RenderPlane(intrinsics, 640, 480, cMo,
                              test::ChessboardTexture(kCols, kRows, kSquare), &rng, noise, blur, 3);
        const cv::Mat gray(image.height, image.width, CV_8UC1, image.pixels.data());
        std::vector<Eigen::Vector2d> truth;
        for (int j = 0; j < kRows; ++j) {
          for (int i = 0; i < kCols; ++i) {
            truth.push_back(vision::ProjectToPixel(
                intrinsics, cMo * Eigen::Vector3d(i * kSquare, j * kSquare, 0)));
          }
        }
        std::vector<cv::Point2f> corners;
        if (cv::findChessboardCorners(gray, cv::Size(kCols, kRows), corners,
                                      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE |
                                          cv::CALIB_CB_FAST_CHECK)) {
          Refine(gray, &corners);
          classic.Add(corners, truth);
        }
        if (cv::findChessboardCornersSB(gray, cv::Size(kCols, kRows), corners,
                                        cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY)) {
          sector.Add(corners, truth);
          Refine(gray, &corners);
          sector_refined.Add(corners, truth);
        }
      }
      std::printf("%.1f,%.0f,%d,%d,%.3f,%d,%.3f,%.3f\n", blur, noise, poses, classic.found,
                  classic.Rms(), sector.found, sector.Rms(), sector_refined.Rms());
      std::fflush(stdout);
    }
  }
  return 0;
}
