#include "servo/visual_servo.h"

#include "core/input_error.h"
#include "core/numerical_error.h"
#include "core/pose.h"
#include "core/rotation.h"

namespace eyeloop::servo {

TagPoseError MeasureTagPoseError(const Eigen::Isometry3d& cMo, const Eigen::Isometry3d& cdMo) {
  return {(cMo.translation() - cdMo.translation()).norm(),
          eyeloop::RotationAngle(cMo.linear() * cdMo.linear().transpose())};
}

VisualServo::VisualServo(const VisualServoOptions& options,
                         const vision::CameraIntrinsics& intrinsics, const Eigen::Isometry3d& eMc)
    : options_(options),
      intrinsics_(vision::ValidateIntrinsics(intrinsics, "servo")),
      pixel_intrinsics_(FromCameraIntrinsics(intrinsics)),
      eMc_(eMc),
      law_(options.law) {
  if (!(options.converged_translation_m > 0.0) || !(options.converged_rotation_rad > 0.0) ||
      options.converged_frames < 1) {
    throw InputError("servo: the convergence tolerances must be positive");
  }
}

void VisualServo::SetGoal(const Eigen::Isometry3d& cdMo) {
  cdMo_ = cdMo;
  law_.Reset();
  goal_started_ = false;
  recent_errors_.clear();
}

void VisualServo::SetHandEye(const Eigen::Isometry3d& eMc) {
  ValidatePose(eMc, "VisualServo::SetHandEye: eMc");
  eMc_ = eMc;
}

ServoStep VisualServo::Update(const TagMeasurement& measurement, double t_s) {
  if (measurement.model_points_o.empty()) throw InputError("servo: the tag has no points");
  if (!goal_started_) {
    goal_started_ = true;
    goal_start_s_ = t_s;
  }

  Eigen::VectorXd error;
  Eigen::MatrixXd interaction;
  if (options_.features == FeatureKind::kPose) {
    error = PoseError(measurement.cMo, cdMo_);
    interaction = PoseInteraction(measurement.cMo, cdMo_);
  } else {
    if (measurement.image_points_px.size() != measurement.model_points_o.size()) {
      throw InputError("servo: the tag's image and model points differ in number");
    }
    // Features in the undistorted pixel model the interaction matrix is built for; depths from
    // the tag pose.
    std::vector<Eigen::Vector2d> current, desired;
    std::vector<Eigen::Vector3d> c_points;
    for (size_t k = 0; k < measurement.model_points_o.size(); ++k) {
      const Eigen::Vector2d xy =
          vision::PixelToNormalized(intrinsics_, measurement.image_points_px[k]);
      current.push_back(ProjectPoint(pixel_intrinsics_, Eigen::Vector3d(xy.x(), xy.y(), 1.0)));
      desired.push_back(ProjectPoint(pixel_intrinsics_, cdMo_ * measurement.model_points_o[k]));
      c_points.push_back(measurement.cMo * measurement.model_points_o[k]);
    }
    error = PointsError(current, desired);
    interaction = PointsInteraction(pixel_intrinsics_, c_points);
  }

  const TaskFunctionLaw::Output output = law_.Compute(error, interaction, t_s - goal_start_s_);
  ServoStep step;
  step.camera_twist = output.camera_twist;
  step.end_effector_twist = EndEffectorTwist(output.camera_twist, eMc_);
  if (!step.end_effector_twist.allFinite()) {
    throw NumericalError("VisualServo::Update: the end-effector twist is not finite");
  }
  step.error_norm = error.norm();
  step.gain = output.gain;
  step.task_rank = output.task_rank;
  step.saturated = output.saturated;

  const TagPoseError tag_error = MeasureTagPoseError(measurement.cMo, cdMo_);
  step.translation_error_m = tag_error.translation_m;
  step.rotation_error_rad = tag_error.rotation_rad;
  recent_errors_.push_back(PoseError(measurement.cMo, cdMo_));
  if (static_cast<int>(recent_errors_.size()) > options_.converged_frames) {
    recent_errors_.pop_front();
  }
  if (static_cast<int>(recent_errors_.size()) == options_.converged_frames) {
    Vector6d mean = Vector6d::Zero();
    for (const Vector6d& error_k : recent_errors_) mean += error_k / options_.converged_frames;
    step.converged = mean.head<3>().norm() <= options_.converged_translation_m &&
                     mean.tail<3>().norm() <= options_.converged_rotation_rad;
  }
  return step;
}

}  // namespace eyeloop::servo
