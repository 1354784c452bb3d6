#include "app/estimate_json.h"

#include "app/estimate_advice.h"
#include "core/pose.h"
#include "core/pose_json.h"

namespace eyeloop::app {
namespace {

nlohmann::ordered_json Vector(const Eigen::VectorXd& v) {
  nlohmann::ordered_json array = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) array.push_back(v(i));
  return array;
}

nlohmann::ordered_json Matrix(const Eigen::MatrixXd& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) rows.push_back(Vector(m.row(i).transpose()));
  return rows;
}

nlohmann::ordered_json Pose(const Eigen::Isometry3d& pose, bool rotation_known,
                            bool translation_known) {
  return {
      {"translation", translation_known ? Vector(pose.translation()) : nlohmann::ordered_json()},
      {"quaternion_wxyz",
       rotation_known ? Vector(eyeloop::QuaternionWxyz(pose.linear())) : nlohmann::ordered_json()}};
}

}  // namespace

nlohmann::ordered_json EstimateToJson(const calib::HandEyeEstimate& estimate,
                                      const EstimateJsonContext& context) {
  using calib::Observability;
  nlohmann::ordered_json json;
  const bool rotation_known = estimate.IsRotationUsable();
  const bool translation_known = estimate.observability == Observability::kFull ||
                                 estimate.observability == Observability::kTranslationUpToLine;
  const char* hand_eye_name = context.eye_to_hand ? "fMc" : "eMc";
  const char* target_name = context.eye_to_hand ? "eMo" : "fMo";
  json[hand_eye_name] = Pose(estimate.eMc, rotation_known, translation_known);
  if (estimate.has_fMo) json[target_name] = Pose(estimate.fMo, true, true);
  json["observability"] = calib::ToString(estimate.observability);
  json["observability_description"] = calib::Describe(estimate.observability);
  json["message"] = estimate.message;
  json["advice"] = Advice(estimate, context);
  if (estimate.free_translation_axis) {
    json["free_translation_axis"] = Vector(*estimate.free_translation_axis);
  }
  if (context.scale_requested) {
    json["scale_observable"] = estimate.scale_observable;
    if (estimate.scale) json["scale"] = *estimate.scale;
    if (!estimate.scales.empty()) {
      json["scales"] =
          Vector(Eigen::Map<const Eigen::VectorXd>(estimate.scales.data(), estimate.scales.size()));
    }
  }
  json["inliers"] = estimate.inliers;
  json["outliers"] = estimate.outliers;
  json["covariance"] =
      estimate.covariance ? Matrix(*estimate.covariance) : nlohmann::ordered_json();
  json["covariance_order"] = std::string("translation (m) then rotation (rad) of ") +
                             hand_eye_name + ", both in the " +
                             (context.eye_to_hand ? "robot base" : "end-effector") + " frame";
  nlohmann::ordered_json residuals = {
      {"motions", estimate.motion_count},
      {"motion_rotation_rms_rad", estimate.rotation_residual_rms},
      {"motion_translation_rms_m", estimate.translation_residual_rms}};
  if (estimate.station_rotation_rms) {
    residuals["station_rotation_rms_rad"] = *estimate.station_rotation_rms;
    residuals["station_translation_rms_m"] = *estimate.station_translation_rms;
  }
  if (estimate.noise_covariance) {
    const Eigen::VectorXd sigma = estimate.noise_covariance->diagonal().cwiseSqrt();
    residuals["camera_translation_noise_sigma_m"] = Vector(sigma.head(3));
    residuals["camera_rotation_noise_sigma_rad"] = Vector(sigma.tail(3));
  }
  if (estimate.robot_rotation_noise) {
    residuals["robot_rotation_noise_sigma_rad"] = *estimate.robot_rotation_noise;
  }
  json["residuals"] = residuals;
  json["decoupled"] = estimate.decoupled;
  json["method"] = estimate.method;
  json["stations"] = context.station_count;
  json["eye_to_hand"] = context.eye_to_hand;
  return json;
}


}  // namespace eyeloop::app
