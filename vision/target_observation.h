// What a target estimator reports for one image: the target pose cMo, or why there is none.
#pragma once

#include <Eigen/Geometry>

#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace eyeloop::vision {

/// The outcome of looking for a calibration target in one image. Each estimator's header
/// defines its target frame o.
struct TargetObservation {
  /// True when the target was found and its pose estimated.
  bool detected = false;
  /// Why there is no detection (e.g. "no AprilTag 36h11 found"); empty when detected.
  std::string reason;
  /// cMo: pose of the target frame o in the camera frame c (maps o-coordinates to
  /// c-coordinates), translation in metres. Identity when not detected.
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  /// sqrt(mean over the target's points of the squared pixel distance between the detected
  /// point and the projection of its model point through cMo), in pixels. NaN when not detected.
  double reprojection_rms_px = std::numeric_limits<double>::quiet_NaN();
  /// A planar target has a second pose that fits its points almost as well (the mirror
  /// ambiguity): that pose, when an estimator finds one distinct from cMo (rotation differing by
  /// more than 1 degree), with its RMS reprojection error (pixels). A tracker choosing over time
  /// (servo/tag_tracker.h) may prefer it when it continues the previous pose.
  std::optional<Eigen::Isometry3d> alternative_cMo;
  double alternative_reprojection_rms_px = std::numeric_limits<double>::quiet_NaN();
  /// The detected image points (pixels), in the order of `model_points_o`.
  std::vector<Eigen::Vector2d> image_points_px;
  /// The target's model points in frame o (metres), as used for the pose.
  std::vector<Eigen::Vector3d> model_points_o;
  /// Points the detector found but the pose left out as outliers (EstimatePlanarTargetPose with
  /// outlier rejection), not in the lists above.
  int rejected_points = 0;
};

/// A TargetObservation with detected = false and `reason`.
inline TargetObservation NotDetected(std::string reason) {
  TargetObservation observation;
  observation.reason = std::move(reason);
  return observation;
}

}  // namespace eyeloop::vision
