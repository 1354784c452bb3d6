#include "io/online_handeye_state.h"
#include "servo/servo_node.h"

#include "core/input_error.h"
#include "core/pose.h"
#include "messages/channels.h"
#include "messages/image_message.h"
#include "servo/handeye_step.h"

#include <eyeloop_msgs/handeye_estimate_t.hpp>
#include <eyeloop_msgs/servo_status_t.hpp>
#include <eyeloop_msgs/velocity_command_t.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>

namespace eyeloop::servo {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t WallUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double Seconds(std::int64_t utime_difference) {
  return static_cast<double>(utime_difference) * 1e-6;
}

std::int8_t StateCode(ServoState state) {
  switch (state) {
    case ServoState::kWaiting:
      return eyeloop_msgs::servo_status_t::STATE_WAITING;
    case ServoState::kServoing:
      return eyeloop_msgs::servo_status_t::STATE_SERVOING;
    case ServoState::kConverged:
      return eyeloop_msgs::servo_status_t::STATE_CONVERGED;
    case ServoState::kTargetLost:
      return eyeloop_msgs::servo_status_t::STATE_TARGET_LOST;
  }
  return eyeloop_msgs::servo_status_t::STATE_FAILED;
}

ServoNodeOptions Validated(ServoNodeOptions options) {
  if (options.mission.empty()) throw InputError("servo: the mission has no goal");
  if (!(options.robot_timeout_s > 0.0) || !(options.late_frame_s > 0.0)) {
    throw InputError("servo: the robot timeout and the late-frame age must be positive");
  }
  if (!(options.tag.tag_size_m > 0.0)) throw InputError("servo: the tag size must be positive");
  if (options.session_id.empty()) {
    options.session_id = "servo-" + std::to_string(::getpid()) + "-" + std::to_string(WallUtime());
  }
  return options;
}

}  // namespace

vision::AprilTagOptions ServoNodeOptions::DefaultTagOptions() {
  vision::AprilTagOptions tag;
  tag.tag_size_m = 0.08;
  tag.tag_id = 0;
  return tag;
}

ServoNode::ServoNode(lcm::LCM& lcm, ServoNodeOptions options)
    : lcm_(lcm),
      options_(Validated(std::move(options))),
      servo_(options_.servo, options_.intrinsics, options_.eMc),
      tracker_(options_.tracker),
      estimator_(options_.tag) {
  servo_.SetGoal(options_.mission.front().cdMo);
  if (options_.recalibration.enabled) {
    const RecalibrationOptions& recalibration = options_.recalibration;
    if (!(recalibration.max_rotation_step_rad > 0.0) ||
        !(recalibration.max_translation_step_m > 0.0)) {
      throw InputError("servo: the hand-eye step bounds must be positive");
    }
    if (!(std::abs(recalibration.time_offset_s) <= 1.0)) {
      throw InputError("servo: the camera-to-robot time offset must be within 1 s");
    }
    if (!recalibration.state_path.empty() && std::filesystem::exists(recalibration.state_path)) {
      updater_ = io::LoadOnlineHandEye(recalibration.state_path, recalibration.updater);
      const calib::OnlineEstimate online = updater_->Solve();
      if (online.usable()) {
        target_eMc_ = online.eMc();
        servo_.SetHandEye(online.eMc());
      }
    } else {
      updater_.emplace(recalibration.updater);
    }
    excitation_pending_ = recalibration.excitation.angle_rad != 0.0 && !updater_->Solve().usable();
  }
  subscriptions_.push_back(
      lcm_.subscribe(messages::kCameraImageChannel, &ServoNode::HandleImage, this));
  subscriptions_.push_back(
      lcm_.subscribe(messages::kRobotStateChannel, &ServoNode::HandleRobotState, this));
}

ServoNode::~ServoNode() {
  for (lcm::Subscription* subscription : subscriptions_) lcm_.unsubscribe(subscription);
}

void ServoNode::HandleRobotState(const lcm::ReceiveBuffer*, const std::string&,
                                 const eyeloop_msgs::robot_state_t* state) {
  if (state->version != eyeloop_msgs::robot_state_t::CURRENT_VERSION) return;
  const Eigen::Vector3d translation(state->fMe_translation[0], state->fMe_translation[1],
                                    state->fMe_translation[2]);
  const Eigen::Vector4d wxyz(state->fMe_quaternion_wxyz[0], state->fMe_quaternion_wxyz[1],
                             state->fMe_quaternion_wxyz[2], state->fMe_quaternion_wxyz[3]);
  try {
    fMe_ = eyeloop::PoseFromTranslationQuaternion(translation, wxyz);
  } catch (const InputError&) {
    return;  // a malformed state is not a robot state
  }
  robot_utime_ = state->utime;
  robot_poses_.Add(state->utime, fMe_);
  ++counters_.robot_states;
}

const Goal& ServoNode::CurrentGoal() const {
  return excitation_index_ >= 0 ? excitation_goals_[excitation_index_]
                                : options_.mission[goal_index_];
}

void ServoNode::RestartGoal() {
  servo_.SetGoal(CurrentGoal().cdMo);
  tracker_.Reset();
}

void ServoNode::NextGoal() {
  if (excitation_index_ >= 0) {
    excitation_index_ = excitation_index_ + 1 < static_cast<int>(excitation_goals_.size())
                            ? excitation_index_ + 1
                            : -1;
  } else if (goal_index_ + 1 < static_cast<int>(options_.mission.size())) {
    ++goal_index_;
  } else {
    mission_complete_ = true;
    return;
  }
  servo_.SetGoal(CurrentGoal().cdMo);
}

void ServoNode::HandleImage(const lcm::ReceiveBuffer*, const std::string&,
                            const eyeloop_msgs::camera_image_t* message) {
  const Clock::time_point received = Clock::now();
  ++counters_.images;
  ServoIteration iteration;
  iteration.image_utime = message->utime;
  iteration.image_seq = message->seq;
  iteration.goal_index = goal_index_;
  iteration.robot_utime = robot_utime_.value_or(0);
  if (robot_utime_) iteration.fMe = fMe_;
  const auto finish = [&]() {
    iteration.eMc_used = servo_.eMc();
    iteration.processing_s = std::chrono::duration<double>(Clock::now() - received).count();
    if (on_iteration_) on_iteration_(iteration);
  };

  // Time: a camera that jumped back by more than the robot timeout restarted; a smaller step
  // back, or an image much older than the robot's state, is a late frame.
  if (last_image_utime_) {
    const double step = Seconds(message->utime - *last_image_utime_);
    if (step < -options_.robot_timeout_s) {
      restart_goal_ = true;
    } else if (step <= 0.0) {
      ++counters_.late;
      iteration.reason = "late frame (not newer than the previous image)";
      return finish();
    } else if (step > options_.robot_timeout_s) {
      restart_goal_ = true;
    }
  }
  if (robot_utime_ && Seconds(*robot_utime_ - message->utime) > options_.late_frame_s &&
      Seconds(*robot_utime_ - message->utime) <= options_.robot_timeout_s) {
    ++counters_.late;
    iteration.reason = "late frame (older than the robot state by more than " +
                       std::to_string(options_.late_frame_s) + " s)";
    return finish();
  }
  last_image_utime_ = message->utime;

  if (!robot_utime_ ||
      std::abs(Seconds(message->utime - *robot_utime_)) > options_.robot_timeout_s) {
    ++counters_.waiting;
    restart_goal_ = true;
    iteration.state = ServoState::kWaiting;
    iteration.reason = "waiting for the robot state";
    Publish(iteration, Vector6d::Zero(), -1);
    return finish();
  }

  vision::GrayImage image;
  vision::TargetObservation observation;
  try {
    image = messages::DecodeCameraImage(*message);
    iteration.image = &image;
    observation = estimator_.Estimate(image, options_.intrinsics);
    iteration.corners_px = observation.image_points_px;
    iteration.model_points_o = observation.model_points_o;
  } catch (const InputError& error) {
    ++counters_.malformed;
    iteration.reason = std::string("image refused: ") + error.what();
    return finish();
  }

  Vector6d e_twist = Vector6d::Zero();
  if (!observation.detected) {
    ++counters_.not_detected;
    restart_goal_ = true;
    iteration.state = mission_complete_ ? ServoState::kConverged : ServoState::kTargetLost;
    iteration.reason = observation.reason;
  } else {
    ++counters_.detected;
    iteration.detected = true;
    if (restart_goal_) {
      RestartGoal();
      restart_goal_ = false;
    }
    iteration.tag = tracker_.Choose(observation, message->utime);
    if (excitation_pending_ && !mission_complete_) {
      excitation_pending_ = false;
      excitation_goals_ =
          ExcitationGoals(iteration.tag.cMo, options_.recalibration.excitation.angle_rad);
      excitation_index_ = 0;
      excitation_start_utime_ = message->utime;
      servo_.SetGoal(CurrentGoal().cdMo);
    }
    iteration.excitation = excitation_index_;
    if (updater_) {
      Recalibrate(iteration.tag.cMo, message->utime, &iteration);
      StepHandEye();
    }
    if (mission_complete_) {
      iteration.state = ServoState::kConverged;
    } else {
      TagMeasurement measurement{iteration.tag.cMo, observation.image_points_px,
                                 observation.model_points_o};
      iteration.step = servo_.Update(measurement, Seconds(message->utime));
      iteration.state = ServoState::kServoing;
      e_twist = iteration.step.end_effector_twist;
      const ExcitationOptions& excitation = options_.recalibration.excitation;
      const bool reached =
          excitation_index_ >= 0
              ? (iteration.step.translation_error_m <= excitation.reached_translation_m &&
                 iteration.step.rotation_error_rad <= excitation.reached_rotation_rad) ||
                    Seconds(message->utime - excitation_start_utime_) > excitation.max_time_s
              : iteration.step.converged;
      if (reached) {
        excitation_start_utime_ = message->utime;
        NextGoal();
        if (mission_complete_) {
          iteration.state = ServoState::kConverged;
          e_twist.setZero();
        }
      }
    }
  }
  const std::int64_t processed_us =
      std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - received).count();
  Publish(iteration, e_twist, message->utime + processed_us);
  iteration.commanded = true;
  finish();
}

void ServoNode::Recalibrate(const Eigen::Isometry3d& cMo, std::int64_t utime,
                            ServoIteration* iteration) {
  const std::optional<Eigen::Isometry3d> fMe = robot_poses_.At(
      utime + static_cast<std::int64_t>(std::llround(1e6 * options_.recalibration.time_offset_s)));
  if (!fMe) return;  // no robot state around the image's time
  const std::int64_t changes = updater_->window().changes();
  const calib::StationResult result =
      updater_->AddStation(calib::Station{*fMe, cMo}, Seconds(utime));
  if (updater_->window().changes() != changes) {
    // A knocked camera: the updater restarted from the stations after the knock. The servo
    // keeps its eMc until a new estimate is usable; the seed's two large motions make one soon.
    target_eMc_.reset();
    if (excitation_index_ < 0 && !mission_complete_ &&
        options_.recalibration.excitation.angle_rad != 0.0) {
      excitation_pending_ = true;
    }
    // A restart must not bring the old mount's estimate back.
    if (!options_.recalibration.state_path.empty()) {
      io::SaveOnlineHandEye(options_.recalibration.state_path, *updater_);
    }
  }
  if (result.keyframe.decision != calib::KeyframeDecision::kAccepted) return;
  ++counters_.motions_accepted;
  iteration->motion_accepted = true;
  iteration->online = updater_->Solve();
  if (!options_.recalibration.state_path.empty()) {
    io::SaveOnlineHandEye(options_.recalibration.state_path, *updater_);
  }
  const calib::OnlineEstimate& online = *iteration->online;
  if (!online.usable()) return;
  target_eMc_ = online.eMc();
  ++counters_.handeye_updates;
  iteration->handeye_updated = true;
  PublishHandEye(online, utime);
}

void ServoNode::StepHandEye() {
  if (!target_eMc_) return;
  servo_.SetHandEye(BoundedHandEyeStep(servo_.eMc(), *target_eMc_,
                                       options_.recalibration.max_rotation_step_rad,
                                       options_.recalibration.max_translation_step_m));
}

void ServoNode::PublishHandEye(const calib::OnlineEstimate& online, std::int64_t utime) {
  const calib::HandEyeEstimate& estimate = online.estimate;
  eyeloop_msgs::handeye_estimate_t message;
  message.version = eyeloop_msgs::handeye_estimate_t::CURRENT_VERSION;
  message.utime = utime;
  const Eigen::Vector4d q = eyeloop::QuaternionWxyz(online.eMc().linear());
  for (int i = 0; i < 3; ++i) {
    message.eMc_translation[i] = online.eMc().translation()(i);
    message.free_translation_axis[i] =
        estimate.free_translation_axis ? (*estimate.free_translation_axis)(i) : 0.0;
  }
  for (int i = 0; i < 4; ++i) message.eMc_quaternion_wxyz[i] = q(i);
  const Eigen::Matrix<double, 6, 6>& covariance =
      online.refined_usable ? online.refined.eMc_covariance : online.uncertainty.covariance;
  for (int i = 0; i < 36; ++i) message.covariance[i] = covariance(i / 6, i % 6);
  switch (estimate.observability) {
    case calib::Observability::kFull:
      message.observability = eyeloop_msgs::handeye_estimate_t::OBSERVABILITY_FULL;
      break;
    case calib::Observability::kTranslationUpToLine:
      message.observability =
          eyeloop_msgs::handeye_estimate_t::OBSERVABILITY_TRANSLATION_UP_TO_LINE;
      break;
    case calib::Observability::kRotationOnly:
      message.observability = eyeloop_msgs::handeye_estimate_t::OBSERVABILITY_ROTATION_ONLY;
      break;
    case calib::Observability::kUnobservable:
      message.observability = eyeloop_msgs::handeye_estimate_t::OBSERVABILITY_UNOBSERVABLE;
      break;
  }
  message.motions_used = static_cast<std::int32_t>(updater_->motion_count());
  message.scale = online.refined_usable ? online.refined.scale : estimate.scale.value_or(1.0);
  message.scale_observable = estimate.scale_observable;
  lcm_.publish(messages::kHandEyeEstimateChannel, &message);
}

void ServoNode::Publish(const ServoIteration& iteration, const Vector6d& e_twist,
                        std::int64_t command_utime) {
  if (command_utime >= 0) {
    eyeloop_msgs::velocity_command_t command;
    command.version = eyeloop_msgs::velocity_command_t::CURRENT_VERSION;
    command.utime = command_utime;
    command.seq = ++command_seq_;
    command.session_id = options_.session_id;
    command.frame = eyeloop_msgs::velocity_command_t::FRAME_END_EFFECTOR;
    for (int i = 0; i < 3; ++i) {
      command.linear_velocity[i] = e_twist(i);
      command.angular_velocity[i] = e_twist(3 + i);
    }
    lcm_.publish(messages::kVelocityCommandChannel, &command);
    ++counters_.commands;
  }
  eyeloop_msgs::servo_status_t status;
  status.version = eyeloop_msgs::servo_status_t::CURRENT_VERSION;
  status.utime = iteration.image_utime;
  status.iteration = ++iteration_;
  status.error_norm = iteration.step.error_norm;
  status.task_rank = iteration.step.task_rank;
  status.state = StateCode(iteration.state);
  status.goal_name = CurrentGoal().name;
  lcm_.publish(messages::kServoStatusChannel, &status);
}

ServoNode::RunResult ServoNode::Run(const std::atomic<bool>& stop, double linger_s,
                                    double timeout_s) {
  const Clock::time_point start = Clock::now();
  std::optional<Clock::time_point> completed_at;
  while (!stop) {
    if (lcm_.handleTimeout(50) < 0) return RunResult::kLcmFailed;
    const Clock::time_point now = Clock::now();
    if (mission_complete_ && !completed_at) completed_at = now;
    if (completed_at && std::chrono::duration<double>(now - *completed_at).count() >= linger_s) {
      return RunResult::kMissionComplete;
    }
    if (timeout_s > 0.0 && std::chrono::duration<double>(now - start).count() >= timeout_s) {
      return RunResult::kTimedOut;
    }
  }
  return RunResult::kStopped;
}

}  // namespace eyeloop::servo
