// One goal of the task-function servo: from a measurement of the tag (its pose cMo and its
// corners), the camera twist of RR-3507's control law (introduction, 1.2),
// T_c = -lambda L^+ (s - s*), carried to the end-effector through the hand-eye estimate eMc, and
// whether the goal is reached. No I/O: servo/servo_node.h feeds it from LCM.
//
// Frames: c camera (x right, y down, z optical axis), cd the camera at the goal, o target (tag),
// e end-effector. Twists are (v, w), m/s and rad/s, expressed in the frame their name says.
#pragma once

#include "servo/control_law.h"
#include "servo/interaction_matrix.h"
#include "vision/camera_intrinsics.h"

#include <Eigen/Geometry>

#include <deque>
#include <vector>

namespace eyeloop::servo {

/// Which visual features the task is built from.
enum class FeatureKind {
  kImagePoints,  ///< image-based: the four tag corners, in pixels (8 features)
  kPose,         ///< position-based: (c_t_o, theta-u of cdRc) (6 features), e decays exactly
};

struct VisualServoOptions {
  FeatureKind features = FeatureKind::kPose;
  ControlLawOptions law;
  /// The goal is reached when the tag is within these of its goal pose (TagPoseError: tag
  /// position in the camera frame, m; rotation, rad), averaged over the last `converged_frames`
  /// images: the servo's own measurement, averaged because a single image's pose is noisy.
  double converged_translation_m = 2e-4;
  double converged_rotation_rad = 0.05 * M_PI / 180.0;
  int converged_frames = 10;
};

/// What the tag measurement of one image gives the servo.
struct TagMeasurement {
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();  ///< tag pose in frame c, m
  std::vector<Eigen::Vector2d> image_points_px;  ///< detected corners, as the camera saw them
  std::vector<Eigen::Vector3d> model_points_o;   ///< the same corners in frame o, m
};

/// The servo's answer for one image.
struct ServoStep {
  Vector6d camera_twist = Vector6d::Zero();        ///< in frame c
  Vector6d end_effector_twist = Vector6d::Zero();  ///< in frame e, through eMc
  double error_norm = 0.0;  ///< ||s - s*||: pixels (image points) or m and rad mixed (pose)
  double gain = 0.0;        ///< lambda used, 1/s
  int task_rank = 0;        ///< numerical rank of the interaction matrix
  bool saturated = false;   ///< the twist was scaled down to the velocity limits
  double translation_error_m = 0.0;  ///< TagPoseError of this image, measured, m
  double rotation_error_rad = 0.0;   ///< TagPoseError of this image, measured, rad
  bool converged = false;            ///< the mean error of the last converged_frames is within
};

/// How far the tag at cMo is from its goal pose cdMo, in the camera frame: |c_t_o - cd_t_o|
/// (m) and the angle of cRo cdRo^T (rad). This is what the servo controls and the goal
/// tolerances are checked on. (The camera centre's distance from its goal is larger by about the
/// rotation error times the tag's distance: a tag's rotation is the least precise part of its
/// pose.)
struct TagPoseError {
  double translation_m = 0.0;
  double rotation_rad = 0.0;
};
TagPoseError MeasureTagPoseError(const Eigen::Isometry3d& cMo, const Eigen::Isometry3d& cdMo);

class VisualServo {
 public:
  /// @throws InputError on invalid intrinsics or options.
  VisualServo(const VisualServoOptions& options, const vision::CameraIntrinsics& intrinsics,
              const Eigen::Isometry3d& eMc);

  /// A new goal: the desired tag pose cdMo in the camera frame at the goal. The control law
  /// restarts (its smooth start counts from the next Update).
  void SetGoal(const Eigen::Isometry3d& cdMo);
  const Eigen::Isometry3d& goal() const { return cdMo_; }

  /// The hand-eye estimate the twist is carried through from now on (the online updater's).
  /// @throws InputError unless eMc is a finite rigid transform (ValidatePose, core/pose.h).
  void SetHandEye(const Eigen::Isometry3d& eMc);
  const Eigen::Isometry3d& eMc() const { return eMc_; }

  /// The control for one image taken at time `t_s` (seconds, any origin, increasing).
  /// @throws InputError when the measurement has no points or its sizes differ (image points).
  ServoStep Update(const TagMeasurement& measurement, double t_s);

 private:
  VisualServoOptions options_;
  vision::CameraIntrinsics intrinsics_;
  PixelIntrinsics pixel_intrinsics_;
  Eigen::Isometry3d eMc_;
  Eigen::Isometry3d cdMo_ = Eigen::Isometry3d::Identity();
  TaskFunctionLaw law_;
  bool goal_started_ = false;
  double goal_start_s_ = 0.0;
  std::deque<Vector6d> recent_errors_;  // PoseError of the last converged_frames images
};

}  // namespace eyeloop::servo
