#include "servo/servo_node.h"

#include "core/input_error.h"
#include "core/pose.h"
#include "core/text.h"
#include "messages/camera_info_message.h"
#include "messages/channels.h"
#include "messages/image_message.h"
#include "messages/lcm_wait.h"

#include <chrono>
#include <cmath>
#include <optional>

namespace eyeloop::servo {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t SteadyMicroseconds() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Clock::now().time_since_epoch())
      .count();
}

std::int64_t ReleaseMicroseconds(double seconds) {
  if (!std::isfinite(seconds) || !(seconds > 0.0) || seconds > 3600.0) {
    throw InputError("robot_session_release_s must be in (0, 3600] s, got " +
                     std::to_string(seconds));
  }
  return std::llround(seconds * 1e6);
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

int TakeoverStates(int messages) {
  if (messages < 1 || messages > 1000) {
    throw InputError("the session takeover count must be in [1, 1000], got " +
                     std::to_string(messages));
  }
  return messages;
}

std::string SessionId(const std::string& given) {
  return given.empty() ? messages::NewSessionId("servo") : given;
}

eyeloop_msgs::handeye_estimate_t HandEyeMessage(const HandEyeReport& report) {
  const calib::OnlineEstimate& online = report.online;
  const calib::HandEyeEstimate& estimate = online.estimate;
  eyeloop_msgs::handeye_estimate_t message;
  message.version = eyeloop_msgs::handeye_estimate_t::CURRENT_VERSION;
  message.utime = report.utime;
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
    case calib::Observability::kInconsistent:
      message.observability = eyeloop_msgs::handeye_estimate_t::OBSERVABILITY_UNOBSERVABLE;
      break;
  }
  message.motions_used = static_cast<std::int32_t>(report.motions_used);
  message.scale = online.refined_usable ? online.refined.scale : estimate.scale.value_or(1.0);
  message.scale_observable = estimate.scale_observable;
  return message;
}

}  // namespace

ServoNode::ServoNode(lcm::LCM& lcm, ServoNodeOptions options)
    : lcm_(lcm),
      loop_(options),
      session_id_(SessionId(options.session_id)),
      robot_session_(ReleaseMicroseconds(options.robot_session_release_s),
                     TakeoverStates(options.robot_session_takeover_states)),
      camera_session_(ReleaseMicroseconds(options.robot_session_release_s),
                      TakeoverStates(options.camera_session_takeover_images)) {
  // Raw subscriptions: lcm-gen's typed handlers would decode (and allocate what the size fields
  // say) before eyeloop could look at the bytes.
  subscriptions_.push_back(
      lcm_.subscribe(messages::kCameraImageChannel, &ServoNode::HandleImage, this));
  subscriptions_.push_back(
      lcm_.subscribe(messages::kRobotStateChannel, &ServoNode::HandleRobotState, this));
  subscriptions_.push_back(
      lcm_.subscribe(messages::kCameraInfoChannel, &ServoNode::HandleCameraInfo, this));
}

ServoNode::~ServoNode() {
  for (lcm::Subscription* subscription : subscriptions_) lcm_.unsubscribe(subscription);
}

void ServoNode::Drop(const std::string& channel, const messages::Rejection& rejection) {
  drops_.Add(channel, rejection.kind);
  if (on_drop_) on_drop_(channel, rejection);
}

void ServoNode::HandleRobotState(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
  messages::Decoded<eyeloop_msgs::robot_state_t> decoded =
      messages::DecodeValid<eyeloop_msgs::robot_state_t>(buffer->data, buffer->data_size);
  if (!decoded) {
    Drop(channel, decoded.rejection);
    return;
  }
  const eyeloop_msgs::robot_state_t& state = *decoded.message;
  if (!FollowRobotSession(state, channel)) return;
  if (!state.fault.empty() && robot_fault_.empty()) {
    robot_fault_ = "robot session " + Printable(state.session_id) + ": " + Printable(state.fault);
  }
  // Validated: finite, |t| bounded, a unit quaternion; this cannot throw.
  const Eigen::Isometry3d fMe = eyeloop::PoseFromTranslationQuaternion(
      Eigen::Vector3d(state.fMe_translation[0], state.fMe_translation[1],
                      state.fMe_translation[2]),
      Eigen::Vector4d(state.fMe_quaternion_wxyz[0], state.fMe_quaternion_wxyz[1],
                      state.fMe_quaternion_wxyz[2], state.fMe_quaternion_wxyz[3]));
  loop_.AddRobotState(state.utime, fMe);
}

void ServoNode::HandleCameraInfo(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
  std::optional<messages::Rejection> rejection;
  std::optional<messages::CameraStatement> statement = messages::JudgeCameraInfo(
      buffer->data, buffer->data_size, loop_.options().intrinsics, &rejection);
  if (rejection) Drop(channel, *rejection);
  if (!statement) return;
  const std::string session = statement->session_id;
  if (!camera_statements_.count(session)) {
    const std::string& followed = last_camera_session_;
    if (camera_statements_.size() >= kMaxCameraSessions) {
      for (auto oldest = camera_statement_order_.begin(); oldest != camera_statement_order_.end();
           ++oldest) {
        if (*oldest == followed) continue;
        camera_statements_.erase(*oldest);
        camera_statement_order_.erase(oldest);
        break;
      }
    }
    camera_statement_order_.push_back(session);
  }
  camera_statements_[session] = std::move(*statement);
}

bool ServoNode::CameraAgrees(const std::string& session, int width, int height) {
  const auto statement = camera_statements_.find(session);
  if (statement == camera_statements_.end()) return true;
  const std::optional<std::string> reason = statement->second.ForImage(width, height);
  if (!reason) return true;
  if (camera_mismatch_.empty()) camera_mismatch_ = "camera session " + session + ": " + *reason;
  return false;
}

bool ServoNode::camera_intrinsics_confirmed() const {
  const auto statement = camera_statements_.find(last_camera_session_);
  return statement != camera_statements_.end() && !statement->second.disagreement;
}

bool ServoNode::FollowRobotSession(const eyeloop_msgs::robot_state_t& state,
                                   const std::string& channel) {
  const std::int64_t now_us = SteadyMicroseconds();
  if (!state.commander_session_id.empty() && state.commander_session_id != session_id_) {
    Drop(channel, {messages::RejectionKind::kForeignSession,
                   "robot_state_t: the arm of robot session '" + state.session_id +
                       "' obeys servo session '" + state.commander_session_id + "', not this one"});
    return false;
  }
  const std::string holder = robot_session_.Holder(now_us);
  const std::int64_t sessions_before = robot_session_.sessions_taken();
  // A robot session the node did not follow just before: its poses are not to be interpolated
  // with the last session's (a restarted robot, its clock and arm elsewhere).
  const auto follow = [&] {
    if (robot_session_.sessions_taken() != sessions_before) loop_.ForgetRobotStates();
    return true;
  };
  if (state.commander_session_id == session_id_ && holder != state.session_id) {
    robot_session_.TakeOver(state.session_id, state.seq, now_us);
    return follow();
  }
  if (const std::optional<messages::Rejection> refusal =
          messages::SessionRefusal(robot_session_.Admit(state.session_id, state.seq, now_us),
                                   "robot_state_t", state.session_id, state.seq, holder)) {
    Drop(channel, *refusal);
    return false;
  }
  return follow();
}

std::string ServoNode::robot_session() const { return robot_session_.Holder(SteadyMicroseconds()); }

void ServoNode::PublishCommand(const Vector6d& e_twist, std::int64_t utime) {
  eyeloop_msgs::velocity_command_t command;
  command.version = eyeloop_msgs::velocity_command_t::CURRENT_VERSION;
  command.utime = utime;
  command.seq = ++command_seq_;
  command.session_id = session_id_;
  command.frame = eyeloop_msgs::velocity_command_t::FRAME_END_EFFECTOR;
  for (int i = 0; i < 3; ++i) {
    command.linear_velocity[i] = e_twist(i);
    command.angular_velocity[i] = e_twist(3 + i);
  }
  lcm_.publish(messages::kVelocityCommandChannel, &command);
}

void ServoNode::PublishZeroCommand() {
  if (command_seq_ == 0) return;
  const std::int64_t since_us = std::chrono::duration_cast<std::chrono::microseconds>(
                                    Clock::now() - last_image_received_)
                                    .count();
  PublishCommand(Vector6d::Zero(), last_image_utime_ + since_us);
}

void ServoNode::HandleImage(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
  // A faulted arm is commanded no more; Run returns at its next look.
  if (!robot_fault_.empty()) return;
  const Clock::time_point received = Clock::now();
  messages::Decoded<eyeloop_msgs::camera_image_t> decoded =
      messages::DecodeValid<eyeloop_msgs::camera_image_t>(buffer->data, buffer->data_size);
  if (!decoded) {
    Drop(channel, decoded.rejection);
    return;
  }
  const eyeloop_msgs::camera_image_t& message = *decoded.message;
  const std::int64_t now_us = SteadyMicroseconds();
  const std::string camera = camera_session_.Holder(now_us);
  if (const std::optional<messages::Rejection> refusal =
          messages::SessionRefusal(camera_session_.Admit(message.session_id, message.seq, now_us),
                                   "camera_image_t", message.session_id, message.seq, camera)) {
    Drop(channel, *refusal);
    return;
  }
  if (!camera_mismatch_.empty() ||
      !CameraAgrees(message.session_id, message.width, message.height)) {
    return;
  }
  last_camera_session_ = message.session_id;
  last_image_utime_ = message.utime;
  last_image_received_ = received;
  ServoLoopOutput output = loop_.HandleImage(
      ImageInput{message.utime, message.seq, [&message]() {
                   return messages::DecodeCameraImage(message);
                 }});
  if (output.handeye) {
    const eyeloop_msgs::handeye_estimate_t estimate = HandEyeMessage(*output.handeye);
    lcm_.publish(messages::kHandEyeEstimateChannel, &estimate);
  }
  if (output.e_twist) {
    const std::int64_t processed_us =
        std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - received).count();
    PublishCommand(*output.e_twist, message.utime + processed_us);
  }
  if (output.status) {
    eyeloop_msgs::servo_status_t status;
    status.version = eyeloop_msgs::servo_status_t::CURRENT_VERSION;
    status.utime = message.utime;
    status.iteration = ++status_seq_;
    status.error_norm = output.status->error_norm;
    status.task_rank = output.status->task_rank;
    status.state = StateCode(output.status->state);
    status.goal_name = output.status->goal_name;
    lcm_.publish(messages::kServoStatusChannel, &status);
  }
  output.iteration.processing_s = std::chrono::duration<double>(Clock::now() - received).count();
  if (on_iteration_) on_iteration_(output.iteration);
}

ServoNode::RunResult ServoNode::Run(const std::atomic<bool>& stop, double linger_s,
                                    double timeout_s) {
  const Clock::time_point start = Clock::now();
  std::optional<Clock::time_point> completed_at;
  const auto stopped = [this](RunResult result) {
    PublishZeroCommand();
    return result;
  };
  while (!stop) {
    if (messages::WaitAndHandle(lcm_, std::chrono::milliseconds(50)) == messages::LcmWait::kFailed) {
      return stopped(RunResult::kLcmFailed);
    }
    if (loop_.GaveUp()) return RunResult::kNumericalFailure;
    if (!camera_mismatch_.empty()) return stopped(RunResult::kCameraMismatch);
    if (!robot_fault_.empty()) return stopped(RunResult::kRobotFault);
    const Clock::time_point now = Clock::now();
    if (loop_.MissionComplete() && !completed_at) completed_at = now;
    if (completed_at && std::chrono::duration<double>(now - *completed_at).count() >= linger_s) {
      return RunResult::kMissionComplete;
    }
    if (timeout_s > 0.0 && std::chrono::duration<double>(now - start).count() >= timeout_s) {
      return stopped(RunResult::kTimedOut);
    }
  }
  return stopped(RunResult::kStopped);
}

}  // namespace eyeloop::servo
