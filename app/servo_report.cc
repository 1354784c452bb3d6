#include "app/servo_report.h"

#include "app/drop_log.h"

#include "app/estimate_json.h"
#include "calib/observability.h"
#include "core/pose.h"
#include "core/pose_json.h"
#include "core/units.h"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace eyeloop::app {

void StreamEvents::Add(const servo::ServoIteration& iteration, double robot_timeout_s) {
  if (last_image_utime_ && iteration.image_utime <= *last_image_utime_) return;
  if (last_image_utime_ &&
      iteration.image_utime - *last_image_utime_ > std::llround(robot_timeout_s * 1e6)) {
    gaps_.push_back(
        {{"after_image_utime", *last_image_utime_},
         {"before_image_utime", iteration.image_utime},
         {"gap_s", 1e-6 * static_cast<double>(iteration.image_utime - *last_image_utime_)}});
    detected_since_gap_ = 0;
  }
  last_image_utime_ = iteration.image_utime;
  if (iteration.state == servo::ServoState::kTargetLost) {
    ++target_lost_images_;
    if (first_target_lost_utime_ == 0) first_target_lost_utime_ = iteration.image_utime;
    last_target_lost_utime_ = iteration.image_utime;
    detected_since_target_lost_ = 0;
  }
  if (iteration.detected) {
    ++detected_since_target_lost_;
    ++detected_since_gap_;
  }
}

void StreamEvents::AddTo(nlohmann::ordered_json& report) const {
  report["target_lost_images"] = target_lost_images_;
  report["first_target_lost_image_utime"] = first_target_lost_utime_;
  report["last_target_lost_image_utime"] = last_target_lost_utime_;
  report["detected_after_last_target_lost"] = detected_since_target_lost_;
  report["image_gaps"] = gaps_;
  report["detected_after_last_gap"] = detected_since_gap_;
  report["last_image_utime"] = last_image_utime_.value_or(0);
}

const char* RunResultName(servo::ServoNode::RunResult result) {
  switch (result) {
    case servo::ServoNode::RunResult::kMissionComplete:
      return "mission_complete";
    case servo::ServoNode::RunResult::kStopped:
      return "stopped";
    case servo::ServoNode::RunResult::kTimedOut:
      return "timed_out";
    case servo::ServoNode::RunResult::kLcmFailed:
      return "lcm_failed";
    case servo::ServoNode::RunResult::kNumericalFailure:
      return "numerical_failure";
    case servo::ServoNode::RunResult::kCameraMismatch:
      return "camera_mismatch";
    case servo::ServoNode::RunResult::kRobotFault:
      return "robot_fault";
  }
  return "unknown";
}

nlohmann::ordered_json DriftToJson(const calib::WindowRefinement& refinement) {
  if (!refinement.drifting) return nullptr;
  const Eigen::Matrix<double, 6, 1>& rate = refinement.drift_rate;
  return {{"rate", {rate(0), rate(1), rate(2), rate(3), rate(4), rate(5)}},
          {"rotation_rad_per_s", refinement.DriftRotationRate()},
          {"rotation_sigma_rad_per_s", refinement.DriftRotationRateSigma()},
          {"translation_m_per_s", refinement.DriftTranslationRate()},
          {"translation_sigma_m_per_s", refinement.DriftTranslationRateSigma()}};
}

std::string DriftLine(const calib::WindowRefinement& refinement) {
  std::ostringstream text;
  text << std::fixed << std::setprecision(2) << 60.0 * refinement.DriftRotationRate() / kDegree
       << " deg/min (1-sigma " << 60.0 * refinement.DriftRotationRateSigma() / kDegree << "), "
       << 6e4 * refinement.DriftTranslationRate() << " mm/min (1-sigma "
       << 6e4 * refinement.DriftTranslationRateSigma() << ")";
  return text.str();
}

nlohmann::ordered_json VerdictToJson(const calib::OnlineEstimate& online) {
  const auto finite_or_null = [](double value) {
    return std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json();
  };
  const nlohmann::ordered_json linear_estimate = EstimateToJson(online.estimate, {});
  nlohmann::ordered_json refined;  // null when the window has not run
  if (online.refined.valid) {
    refined = {{"usable", online.refined_usable},
               {"stations", online.refined.stations},
               {"rotation_sigma_rad", finite_or_null(online.refined.RotationSigma())},
               {"translation_sigma_m", finite_or_null(online.refined.TranslationSigma())},
               {"eMc", PoseToJson(online.refined.eMc)},
               {"time_s", online.refined.time_s},
               {"drift_statistic", online.refined.drift_statistic},
               {"drift", DriftToJson(online.refined)}};
  }
  return {{"observability", calib::ToString(online.estimate.observability)},
          {"message", online.estimate.message},
          {"usable", online.usable()},
          {"eMc", online.usable() ? PoseToJson(online.eMc()) : nlohmann::ordered_json()},
          {"from", online.usable() ? (online.refined_usable ? "refined" : "linear") : "none"},
          {"linear",
           {{"rotation_usable", online.rotation_usable},
            {"translation_usable", online.translation_usable},
            {"rotation_sigma_rad", finite_or_null(online.uncertainty.rotation_sigma_rad)},
            {"translation_sigma_m", finite_or_null(online.uncertainty.translation_sigma_m)},
            {"rotation_excitation", online.rotation_excitation},
            {"translation_excitation", online.translation_excitation},
            {"effective_motion_count", online.effective_motion_count},
            {"eMc", linear_estimate.at("eMc")},
            {"covariance", linear_estimate.at("covariance")}}},
          {"refined", refined}};
}

std::string VerdictLine(const calib::OnlineEstimate& online) {
  std::ostringstream text;
  text << calib::ToString(online.estimate.observability) << ", "
       << (online.usable() ? "usable" : "not usable") << ": ";
  double rotation_sigma_rad = online.uncertainty.rotation_sigma_rad;
  double translation_sigma_m = online.uncertainty.translation_sigma_m;
  if (online.refined_usable) {
    text << "refined over " << online.refined.stations << " stations";
    rotation_sigma_rad = online.refined.RotationSigma();
    translation_sigma_m = online.refined.TranslationSigma();
  } else {
    text << "linear";
  }
  text << ", 1-sigma " << std::fixed << std::setprecision(2) << rotation_sigma_rad / kDegree
       << " deg, " << std::setprecision(1) << 1e3 * translation_sigma_m << " mm";
  if (online.drifting()) text << ", the mount drifting " << DriftLine(online.refined);
  return text.str();
}

std::string PoseLine(const Eigen::Isometry3d& eMc) {
  const Eigen::Vector3d t = 1e3 * eMc.translation();
  const Eigen::Vector4d q = eyeloop::QuaternionWxyz(eMc.linear());
  std::ostringstream text;
  text << std::fixed << std::setprecision(2) << "t (" << t.x() << ", " << t.y() << ", " << t.z()
       << ") mm, q (" << std::setprecision(5) << q(0) << ", " << q(1) << ", " << q(2) << ", "
       << q(3) << ")";
  return text.str();
}

nlohmann::ordered_json ServoReportToJson(const ServoReport& report) {
  const servo::ServoNodeCounters& counters = report.counters;
  nlohmann::ordered_json json = {
      {"result", RunResultName(report.result)},
      {"mission_complete", report.mission_complete},
      {"goals_reached", report.mission_complete ? report.goal_count : report.goal_index},
      {"session_id", report.session_id},
      {"robot_sessions", report.robot_sessions},
      {"images", counters.images},
      {"detected", counters.detected},
      {"not_detected", counters.not_detected},
      {"late", counters.late},
      {"malformed", counters.malformed},
      {"waiting", counters.waiting},
      {"numerical_failures", counters.numerical_failures},
      {"commands", counters.commands},
      {"robot_states", counters.robot_states},
      {"malformed_robot_states", counters.malformed_robot_states},
      {"messages_dropped", DropCountsToJson(report.drops)},
      {"camera_intrinsics", report.camera_intrinsics}};
  if (!report.camera_mismatch.empty()) json["camera_mismatch"] = report.camera_mismatch;
  if (!report.robot_fault.empty()) json["robot_fault"] = report.robot_fault;
  report.events.AddTo(json);
  json["initial_eMc"] = PoseToJson(report.initial_eMc);
  json["eMc"] = PoseToJson(report.eMc);
  nlohmann::ordered_json recalibration = {{"enabled", report.recalibration.has_value()}};
  if (const std::optional<RecalibrationReport>& r = report.recalibration) {
    recalibration["state_path"] = r->state_path;
    recalibration["motions_at_start"] = r->motions_at_start;
    recalibration["motions_accepted"] = r->motions_accepted;
    recalibration["motions_accepted_this_run"] = counters.motions_accepted;
    recalibration["motions_in_estimate"] = r->motions_in_estimate;
    recalibration["changes_detected"] = r->changes_detected;
    recalibration["drifts_detected"] = r->drifts_detected;
    recalibration["handeye_updates"] = counters.handeye_updates;
    recalibration["verdict"] = VerdictToJson(r->verdict);
  }
  json["recalibration"] = recalibration;
  return json;
}

}  // namespace eyeloop::app
