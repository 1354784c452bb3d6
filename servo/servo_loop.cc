#include "servo/servo_loop.h"

#include "core/input_error.h"
#include "core/numerical_error.h"
#include "core/pose.h"
#include "core/rotation.h"
#include "io/online_handeye_state.h"
#include "servo/handeye_step.h"
#include "servo/point_subset.h"
#include "servo/twist_transform.h"

#include <cmath>
#include <filesystem>

namespace eyeloop::servo {
namespace {

double Seconds(std::int64_t utime_difference) {
  return static_cast<double>(utime_difference) * 1e-6;
}

ServoLoopOptions Validated(ServoLoopOptions options) {
  if (options.mission.empty()) throw InputError("servo: the mission has no goal");
  if (!(options.robot_timeout_s > 0.0) || !(options.late_frame_s > 0.0)) {
    throw InputError("servo: the robot timeout and the late-frame age must be positive");
  }
  if (!(options.tag.tag_size_m > 0.0)) throw InputError("servo: the tag size must be positive");
  if (options.max_consecutive_failures < 1) {
    throw InputError("servo: max_consecutive_failures must be at least 1");
  }
  return options;
}

}  // namespace

vision::AprilTagOptions ServoLoopOptions::DefaultTagOptions() {
  vision::AprilTagOptions tag;
  tag.tag_size_m = 0.08;
  tag.tag_id = 0;
  return tag;
}

ServoLoop::ServoLoop(ServoLoopOptions options)
    : options_(Validated(std::move(options))),
      servo_(options_.servo, options_.intrinsics, options_.eMc),
      tracker_(options_.tracker),
      estimator_(options_.tag) {
  servo_.SetGoal(options_.mission.front().cdMo);
  if (!options_.recalibration.enabled) return;
  const RecalibrationOptions& recalibration = options_.recalibration;
  if (!(recalibration.max_rotation_step_rad > 0.0) ||
      !(recalibration.max_translation_step_m > 0.0)) {
    throw InputError("servo: the hand-eye step bounds must be positive");
  }
  if (!(recalibration.max_drift_extrapolation_s > 0.0)) {
    throw InputError("servo: max_drift_extrapolation_s must be positive");
  }
  if (recalibration.max_final_excitations < 0) {
    throw InputError("servo: max_final_excitations must be >= 0");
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
  updater_->SetPriorHandEye(options_.eMc);
  if (recalibration.excitation.angle_rad != 0.0 && !updater_->Solve().usable()) {
    sequence_.phase = Phase::kExcitationPending;
  }
}

void ServoLoop::AddRobotState(std::int64_t utime, const Eigen::Isometry3d& fMe) {
  try {
    ValidatePose(fMe, "robot state fMe");
  } catch (const InputError&) {
    ++counters_.malformed_robot_states;
    return;
  }
  fMe_ = fMe;
  robot_utime_ = utime;
  robot_poses_.Add(utime, fMe_);
  ++counters_.robot_states;
}

void ServoLoop::ForgetRobotStates() {
  robot_poses_.Clear();
  robot_utime_.reset();
}

const Goal& ServoLoop::CurrentGoal() const {
  return sequence_.phase == Phase::kExcitation
             ? sequence_.excitation_goals[sequence_.excitation_index]
             : options_.mission[sequence_.goal_index];
}

void ServoLoop::RestartGoal() {
  servo_.SetGoal(CurrentGoal().cdMo);
  tracker_.Reset();
}

void ServoLoop::NextGoal(std::int64_t utime) {
  sequence_.excitation_start_utime = utime;
  if (sequence_.phase == Phase::kExcitation) {
    if (sequence_.excitation_index + 1 < static_cast<int>(sequence_.excitation_goals.size())) {
      ++sequence_.excitation_index;
    } else {
      sequence_.phase = Phase::kMission;
    }
  } else if (sequence_.goal_index + 1 < static_cast<int>(options_.mission.size())) {
    ++sequence_.goal_index;
  } else if (!FinalHandEyeSettled()) {
    return;  // the last goal again, with the excitation first when FinalHandEyeSettled asked
  } else {
    sequence_.phase = Phase::kComplete;
    return;
  }
  servo_.SetGoal(CurrentGoal().cdMo);
}

bool ServoLoop::FinalHandEyeSettled() {
  if (!updater_) return true;
  const RecalibrationOptions& recalibration = options_.recalibration;
  const calib::OnlineEstimate online = updater_->Solve();
  // A drifting mount keeps its estimate's sigma up whatever the arm does: it is followed (the
  // estimate is usable, or drifting() would be false), and more excitation would not settle it.
  const bool precise =
      online.drifting() || (online.RotationSigma() <= recalibration.final_rotation_sigma_rad &&
                            online.TranslationSigma() <= recalibration.final_translation_sigma_m);
  if (target_eMc_ && precise) {
    // The servo's eMc is still on its way to the estimate, in bounded steps: a few more images.
    const Eigen::Isometry3d step = servo_.eMc().inverse() * *target_eMc_;
    return eyeloop::RotationAngle(step.linear()) <= 1e-9 && step.translation().norm() <= 1e-9;
  }
  // No usable estimate since the start or the last change of the mount, or one not yet precise
  // enough to end on: the excitation again, a bounded number of times, then the mission ends on
  // the eMc the servo has (and the report says how far the estimate is from usable).
  if (recalibration.excitation.angle_rad == 0.0 ||
      counters_.final_excitations >= recalibration.max_final_excitations) {
    return true;
  }
  ++counters_.final_excitations;
  sequence_.phase = Phase::kExcitationPending;
  return false;
}

ServoStatusReport ServoLoop::Status(const ServoIteration& iteration) const {
  return ServoStatusReport{iteration.state, iteration.step.error_norm, iteration.step.task_rank,
                           CurrentGoal().name};
}

std::optional<std::string> ServoLoop::TimingGate(std::int64_t utime) {
  // A camera that jumped back by more than the robot timeout restarted; a smaller step back, or
  // an image much older than the robot's state, is a late frame.
  if (last_image_utime_) {
    const double step = Seconds(utime - *last_image_utime_);
    if (step < -options_.robot_timeout_s) {
      restart_goal_ = true;
    } else if (step <= 0.0) {
      return std::string("late frame (not newer than the previous image)");
    } else if (step > options_.robot_timeout_s) {
      restart_goal_ = true;
    }
  }
  if (robot_utime_ && Seconds(*robot_utime_ - utime) > options_.late_frame_s &&
      Seconds(*robot_utime_ - utime) <= options_.robot_timeout_s) {
    return "late frame (older than the robot state by more than " +
           std::to_string(options_.late_frame_s) + " s)";
  }
  return std::nullopt;
}

ServoLoopOutput ServoLoop::HandleImage(const ImageInput& input) {
  ++counters_.images;
  ServoLoopOutput output;
  ServoIteration& iteration = output.iteration;
  iteration.image_utime = input.utime;
  iteration.image_seq = input.seq;
  iteration.goal_index = sequence_.goal_index;
  iteration.robot_utime = robot_utime_.value_or(0);
  if (robot_utime_) iteration.fMe = fMe_;
  const auto finish = [&]() {
    iteration.eMc_used = servo_.eMc();
    iteration.commanded = output.e_twist.has_value();
    if (output.e_twist) ++counters_.commands;
    return std::move(output);
  };

  if (std::optional<std::string> late = TimingGate(input.utime)) {
    ++counters_.late;
    iteration.reason = std::move(*late);
    return finish();
  }
  last_image_utime_ = input.utime;

  if (!robot_utime_ || std::abs(Seconds(input.utime - *robot_utime_)) > options_.robot_timeout_s) {
    ++counters_.waiting;
    restart_goal_ = true;
    iteration.state = ServoState::kWaiting;
    iteration.reason = "waiting for the robot state";
    output.status = Status(iteration);
    return finish();
  }

  vision::TargetObservation observation;
  try {
    image_ = input.decode();
    // An image of another size than the camera's is another camera's (or another sender's):
    // its detections would be measured with the wrong intrinsics.
    const vision::CameraIntrinsics& camera = options_.intrinsics;
    if (camera.image_width != 0 &&
        (image_.width != static_cast<int>(camera.image_width) ||
         image_.height != static_cast<int>(camera.image_height))) {
      throw InputError(std::to_string(image_.width) + "x" + std::to_string(image_.height) +
                       " image, the camera's intrinsics are for " +
                       std::to_string(camera.image_width) + "x" +
                       std::to_string(camera.image_height));
    }
    iteration.image = &image_;
    observation = options_.target ? options_.target(image_, options_.intrinsics)
                                  : estimator_.Estimate(image_, options_.intrinsics);
    iteration.corners_px = observation.image_points_px;
    iteration.model_points_o = observation.model_points_o;
  } catch (const InputError& error) {
    ++counters_.malformed;
    iteration.reason = std::string("image refused: ") + error.what();
    return finish();
  }

  if (!observation.detected) {
    ++counters_.not_detected;
    restart_goal_ = true;
    iteration.state = MissionComplete() ? ServoState::kConverged : ServoState::kTargetLost;
    iteration.reason = observation.reason;
    output.e_twist = Vector6d::Zero();
  } else {
    // A degenerate detection (a non-finite pose or interaction matrix) or a pose the updater
    // refuses stops nothing but this step: zero is commanded, and the goal restarts smoothly.
    try {
      output.e_twist = ServoDetected(observation, input.utime, &output);
      consecutive_failures_ = 0;
    } catch (const NumericalError& error) {
      Failed(error.what(), &output);
    } catch (const InputError& error) {
      Failed(error.what(), &output);
    }
  }
  output.status = Status(iteration);
  return finish();
}

void ServoLoop::Failed(const std::string& what, ServoLoopOutput* output) {
  ++counters_.numerical_failures;
  ++consecutive_failures_;
  restart_goal_ = true;
  output->iteration.state = MissionComplete() ? ServoState::kConverged : ServoState::kTargetLost;
  output->iteration.reason = "numerical failure: " + what;
  output->e_twist = Vector6d::Zero();
}

Vector6d ServoLoop::ServoDetected(const vision::TargetObservation& observation,
                                  std::int64_t utime, ServoLoopOutput* output) {
  ServoIteration& iteration = output->iteration;
  ++counters_.detected;
  iteration.detected = true;
  if (restart_goal_) {
    RestartGoal();
    restart_goal_ = false;
  }
  iteration.tag = tracker_.Choose(observation, utime);
  if (sequence_.phase == Phase::kExcitationPending) {
    sequence_.phase = Phase::kExcitation;
    sequence_.excitation_goals =
        ExcitationGoals(iteration.tag.cMo, options_.recalibration.excitation.angle_rad);
    sequence_.excitation_index = 0;
    sequence_.excitation_start_utime = utime;
    servo_.SetGoal(CurrentGoal().cdMo);
  }
  iteration.excitation = sequence_.phase == Phase::kExcitation ? sequence_.excitation_index : -1;
  if (updater_) {
    Recalibrate(iteration.tag.cMo, utime, output);
    StepHandEye();
  }
  if (MissionComplete()) {
    iteration.state = ServoState::kConverged;
    return Vector6d::Zero();
  }
  TagMeasurement measurement{iteration.tag.cMo, {}, {}};
  for (const int k : SpanningPoints(observation.model_points_o)) {
    measurement.image_points_px.push_back(observation.image_points_px[static_cast<size_t>(k)]);
    measurement.model_points_o.push_back(observation.model_points_o[static_cast<size_t>(k)]);
  }
  iteration.step = servo_.Update(measurement, Seconds(utime));
  if (drift_ && target_eMc_ &&
      Seconds(utime) + updater_clock_offset_s_ - drift_->time_s <=
          options_.recalibration.max_drift_extrapolation_s) {
    // The servo follows a drifting mount (Recalibrate): the camera's own motion on the flange
    // is taken off the command, or the servo would lag it for good; for as long as it follows
    // the drift, and within the law's velocity limits.
    const Vector6d compensated = iteration.step.end_effector_twist +
                                 MountDriftCompensation(servo_.eMc(), drift_->drift_rate);
    if (compensated.allFinite()) {
      const ControlLawOptions& law = options_.servo.law;
      iteration.step.end_effector_twist =
          SaturateTwist(compensated, law.max_linear_velocity_m_s, law.max_angular_velocity_rad_s);
    }
  }
  iteration.state = ServoState::kServoing;
  const ExcitationOptions& excitation = options_.recalibration.excitation;
  const bool reached =
      sequence_.phase == Phase::kExcitation
          ? (iteration.step.translation_error_m <= excitation.reached_translation_m &&
             iteration.step.rotation_error_rad <= excitation.reached_rotation_rad) ||
                Seconds(utime - sequence_.excitation_start_utime) > excitation.max_time_s
          : iteration.step.converged;
  if (!reached) return iteration.step.end_effector_twist;
  NextGoal(utime);
  if (!MissionComplete()) return iteration.step.end_effector_twist;
  iteration.state = ServoState::kConverged;
  return Vector6d::Zero();
}

void ServoLoop::Recalibrate(const Eigen::Isometry3d& cMo, std::int64_t utime,
                            ServoLoopOutput* output) {
  const std::optional<Eigen::Isometry3d> fMe = robot_poses_.At(
      utime + static_cast<std::int64_t>(std::llround(1e6 * options_.recalibration.time_offset_s)));
  if (!fMe) return;  // no robot state around the image's time
  double time_s = Seconds(utime) + updater_clock_offset_s_;
  if (const std::optional<double> last = updater_->keyframes().LastTime(); last && time_s < *last) {
    // The images' clock is behind the updater's: a state saved by a run whose clock was ahead,
    // or a restarted camera. The updater's clock carries on from its last station.
    updater_clock_offset_s_ += *last - time_s;
    time_s = *last;
  }
  const std::int64_t changes = updater_->window().changes();
  const bool drifting = updater_->window().drifting();
  output->iteration.station = calib::Station{*fMe, cMo};
  const calib::StationResult result = updater_->AddStation(*output->iteration.station, time_s);
  output->iteration.drift_changed = updater_->window().drifting() != drifting;
  if (updater_->window().changes() != changes) {
    // A knocked camera: the updater restarted from the stations after the knock. The servo
    // keeps its eMc until a new estimate is usable; the two large motions of Andreff et al.
    // (RR-3507) make one soon (from where it is, then it resumes its goal; not in the middle of an
    // excitation).
    target_eMc_.reset();
    drift_.reset();
    output->iteration.handeye_changed = true;
    output->iteration.change = result.change;
    ++counters_.handeye_changes;
    if (sequence_.phase == Phase::kMission && options_.recalibration.excitation.angle_rad != 0.0) {
      sequence_.phase = Phase::kExcitationPending;
    }
    // A restart must not bring the old mount's estimate back.
    if (!options_.recalibration.state_path.empty()) {
      io::SaveOnlineHandEye(options_.recalibration.state_path, *updater_);
    }
  }
  // A new estimate for the servo at each accepted motion, and, while the mount drifts, at each
  // refinement (about once a second while the arm stands still). The periodic refinements of a
  // fixed mount are left to the updater: they mostly add images of one pose, whose noise is not
  // independent from one image to the next (the knock benchmark's final errors were twice the
  // batch ML's when the servo took them).
  const bool accepted = result.keyframe.decision == calib::KeyframeDecision::kAccepted;
  if (!accepted && !(result.refined && updater_->window().drifting())) {
    if (drift_ && target_eMc_) {
      target_eMc_ = drift_->HandEyeAt(
          std::min(time_s, drift_->time_s + options_.recalibration.max_drift_extrapolation_s));
    }
    return;
  }
  ServoIteration& iteration = output->iteration;
  if (accepted) {
    ++counters_.motions_accepted;
    iteration.motion_accepted = true;
  }
  iteration.online = updater_->Solve();
  if (!options_.recalibration.state_path.empty()) {
    io::SaveOnlineHandEye(options_.recalibration.state_path, *updater_);
  }
  const calib::OnlineEstimate& online = *iteration.online;
  if (!online.usable()) {
    drift_.reset();  // held, not extrapolated, until an estimate is usable again
    return;
  }
  target_eMc_ = online.EMcAt(time_s);
  drift_.reset();
  if (online.drifting()) drift_ = online.refined;
  ++counters_.handeye_updates;
  iteration.handeye_updated = true;
  output->handeye = HandEyeReport{utime, online, updater_->motion_count()};
}

void ServoLoop::StepHandEye() {
  if (!target_eMc_) return;
  servo_.SetHandEye(BoundedHandEyeStep(servo_.eMc(), *target_eMc_,
                                       options_.recalibration.max_rotation_step_rad,
                                       options_.recalibration.max_translation_step_m));
}

}  // namespace eyeloop::servo
