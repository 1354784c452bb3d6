#include "sim/sim_robot.h"

#include "core/input_error.h"
#include "core/pose.h"
#include "core/rotation.h"
#include "core/text.h"
#include "messages/session_lock.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

namespace eyeloop::sim {
namespace {

void Require(bool condition, const std::string& message) {
  if (!condition) throw InputError("SimRobotOptions: " + message);
}

void RequirePositive(double value, const char* name) {
  Require(std::isfinite(value) && value > 0.0,
          std::string(name) + " must be finite and > 0, got " + std::to_string(value));
}

void RequireNonNegative(double value, const char* name) {
  Require(std::isfinite(value) && value >= 0.0,
          std::string(name) + " must be finite and >= 0, got " + std::to_string(value));
}

const SimRobotOptions& Validated(const SimRobotOptions& options) {
  ValidateSimRobotOptions(options);
  return options;
}

std::unique_ptr<Arm> MakeArm(const SimRobotOptions& options) {
  if (options.make_arm) {
    std::unique_ptr<Arm> arm = options.make_arm();
    if (!arm) throw InputError("SimRobotOptions: make_arm made no arm");
    return arm;
  }
  return std::make_unique<ViperArm>(options.initial_joints, options.joint_velocity_limit_rad_s);
}

Eigen::Isometry3d TagInBase(const SimRobotOptions& options, const Arm& arm) {
  if (options.fMo) return *options.fMo;
  const Eigen::Isometry3d pMo =
      options.camera.target ? options.camera.target->pMo : Eigen::Isometry3d::Identity();
  return arm.fMe() * options.eMc * NominalTagInCamera() * pMo;
}

CommandGateOptions GateOptions(const SimRobotOptions& options) {
  CommandGateOptions gate;
  gate.stale_s = messages::kCommandTimeoutS;
  gate.session_release_s = options.session_release_s;
  return gate;
}

// The twist in frame e of a frame c rigidly attached with eMc, moving with twist c_twist in c.
Vector6d CameraToEndEffectorTwist(const Eigen::Isometry3d& eMc, const Vector6d& c_twist) {
  const Eigen::Matrix3d eRc = eMc.linear();
  const Eigen::Vector3d e_w = eRc * c_twist.tail<3>();
  Vector6d e_twist;
  e_twist << eRc * c_twist.head<3>() + eMc.translation().cross(e_w), e_w;
  return e_twist;
}

std::string Number(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

void ValidateCameraBumps(const std::vector<CameraBump>& bumps) {
  for (size_t k = 0; k < bumps.size(); ++k) {
    const CameraBump& bump = bumps[k];
    const std::string name = "camera_bumps[" + std::to_string(k) + "]";
    Require(std::isfinite(bump.time_s) && bump.time_s >= 0.0,
            name + ".time_s must be finite and >= 0, got " + Number(bump.time_s));
    if (k > 0) {
      Require(bump.time_s >= bumps[k - 1].time_s,
              name + ".time_s (" + Number(bump.time_s) + ") is before camera_bumps[" +
                  std::to_string(k - 1) + "].time_s (" + Number(bumps[k - 1].time_s) +
                  "): list the bumps in time order");
    }
    Require(bump.rotation_e.allFinite(), name + ".rotation_e must be finite");
    Require(bump.rotation_e.norm() <= M_PI,
            name + ".rotation_e: angle must be <= pi rad, got " + Number(bump.rotation_e.norm()));
    Require(bump.translation_e.allFinite(), name + ".translation_e must be finite");
    if (bump.eMc) {
      Require(bump.rotation_e.isZero(0.0) && bump.translation_e.isZero(0.0),
              name + ": give either eMc or a change (rotation_e, translation_e), not both");
      eyeloop::ValidatePose(*bump.eMc, "SimRobotOptions: " + name + ".eMc");
    }
  }
}

// A uniform sample of [0, 1) from 32 bits of the engine: the same on every platform, unlike
// the std distributions.
double UniformFromBits(std::mt19937& engine) {
  return (static_cast<double>(engine()) + 0.5) * 0x1.0p-32;
}

Eigen::Vector3d UniformUnitVector(std::mt19937& engine) {
  const double z = 2.0 * UniformFromBits(engine) - 1.0;
  const double azimuth = 2.0 * M_PI * UniformFromBits(engine);
  const double radius = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Eigen::Vector3d(radius * std::cos(azimuth), radius * std::sin(azimuth), z);
}

}  // namespace

Eigen::Isometry3d BumpedHandEye(const Eigen::Isometry3d& eMc, const CameraBump& bump) {
  if (bump.eMc) return *bump.eMc;
  Eigen::Isometry3d bumped = eMc;
  bumped.linear() = eyeloop::RotationExp(bump.rotation_e) * eMc.linear();
  bumped.translation() = eMc.translation() + bump.translation_e;
  return bumped;
}

CameraDrift RandomCameraDrift(double start_s, double rad_per_s, double m_per_s,
                              std::uint32_t seed) {
  const auto require = [](bool condition, const std::string& message) {
    if (!condition) throw InputError("RandomCameraDrift: " + message);
  };
  require(std::isfinite(start_s) && start_s >= 0.0,
          "start_s must be finite and >= 0, got " + Number(start_s));
  require(std::isfinite(rad_per_s) && rad_per_s >= 0.0 && rad_per_s <= 0.1,
          "rad_per_s must be in [0, 0.1], got " + Number(rad_per_s));
  require(std::isfinite(m_per_s) && m_per_s >= 0.0 && m_per_s <= 0.01,
          "m_per_s must be in [0, 0.01], got " + Number(m_per_s));
  // A unit bump's axis and direction.
  const CameraBump unit = RandomCameraBump(start_s, 1.0, 1.0, seed);
  return CameraDrift{start_s, rad_per_s * unit.rotation_e, m_per_s * unit.translation_e};
}

CameraBump RandomCameraBump(double time_s, double angle_rad, double translation_m,
                            std::uint32_t seed, int index) {
  const auto require = [](bool condition, const std::string& message) {
    if (!condition) throw InputError("RandomCameraBump: " + message);
  };
  require(std::isfinite(time_s) && time_s >= 0.0,
          "time_s must be finite and >= 0, got " + Number(time_s));
  require(std::isfinite(angle_rad) && angle_rad >= 0.0 && angle_rad <= M_PI,
          "angle_rad must be in [0, pi], got " + Number(angle_rad));
  require(std::isfinite(translation_m) && translation_m >= 0.0,
          "translation_m must be finite and >= 0, got " + Number(translation_m));
  require(index >= 0, "index must be >= 0, got " + std::to_string(index));
  std::seed_seq sequence{seed, static_cast<std::uint32_t>(index), 0xb0a9'c0deU};
  std::mt19937 engine(sequence);
  CameraBump bump;
  bump.time_s = time_s;
  bump.rotation_e = angle_rad * UniformUnitVector(engine);
  bump.translation_e = translation_m * UniformUnitVector(engine);
  return bump;
}

Vector6d HomeJoints() {
  Vector6d q;
  // q2 + q3 + q5 = pi points the flange straight down.
  q << 0.0, -1.0, 2.75, 0.0, M_PI - 1.75, 0.0;
  return q;
}

Eigen::Isometry3d NominalTagInCamera() {
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  cMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  return cMo;
}

eyeloop_msgs::camera_image_t ToCameraImage(vision::GrayImage image, int64_t utime, int64_t seq,
                                           const std::string& session_id) {
  eyeloop_msgs::camera_image_t message{};
  message.version = eyeloop_msgs::camera_image_t::CURRENT_VERSION;
  message.utime = utime;
  message.seq = seq;
  message.session_id = session_id;
  message.width = image.width;
  message.height = image.height;
  message.pixel_format = eyeloop_msgs::camera_image_t::PIXEL_FORMAT_GRAY8;
  message.row_stride = image.width;
  message.size = image.width * image.height;
  message.data = std::move(image.pixels);
  return message;
}

void ValidateSimRobotOptions(const SimRobotOptions& options) {
  if (!options.make_arm) {
    RequirePositive(options.joint_velocity_limit_rad_s, "joint_velocity_limit_rad_s");
    try {
      ViperArm arm(options.initial_joints, options.joint_velocity_limit_rad_s);
    } catch (const InputError& error) {
      Require(false, std::string("initial_joints: ") + error.what());
    }
  }
  eyeloop::ValidatePose(options.eMc, "SimRobotOptions: eMc");
  if (options.fMo) eyeloop::ValidatePose(*options.fMo, "SimRobotOptions: fMo");
  if (options.tool_eMc) eyeloop::ValidatePose(*options.tool_eMc, "SimRobotOptions: tool_eMc");
  RequirePositive(options.physics_rate_hz, "physics_rate_hz");
  Require(options.physics_rate_hz <= 1e6, "physics_rate_hz must be <= 1e6 (one step per us)");
  RequirePositive(options.state_rate_hz, "state_rate_hz");
  RequirePositive(options.camera_rate_hz, "camera_rate_hz");
  Require(options.state_rate_hz <= options.physics_rate_hz,
          "state_rate_hz must be <= physics_rate_hz (states are published at physics steps)");
  Require(options.camera_rate_hz <= options.physics_rate_hz,
          "camera_rate_hz must be <= physics_rate_hz (images are taken at physics steps)");
  RequireNonNegative(options.command_latency_s, "command_latency_s");
  RequireNonNegative(options.encoder_noise_rad, "encoder_noise_rad");
  RequirePositive(options.watchdog_s, "watchdog_s");
  RequirePositive(options.session_release_s, "session_release_s");
  Require(
      std::isfinite(options.image_drop_fraction) && options.image_drop_fraction >= 0.0 &&
          options.image_drop_fraction < 1.0,
      "image_drop_fraction must be in [0, 1), got " + std::to_string(options.image_drop_fraction));
  RequireNonNegative(options.occlusion_start_s, "occlusion_start_s");
  RequireNonNegative(options.occlusion_duration_s, "occlusion_duration_s");
  if (options.arm_fault_s) RequireNonNegative(*options.arm_fault_s, "arm_fault_s");
  ValidateCameraBumps(options.camera_bumps);
  if (const std::optional<CameraDrift>& drift = options.camera_drift) {
    Require(std::isfinite(drift->start_s) && drift->start_s >= 0.0,
            "camera_drift.start_s must be finite and >= 0, got " + Number(drift->start_s));
    Require(drift->rotation_rate_e.allFinite() && drift->rotation_rate_e.norm() <= 0.1,
            "camera_drift.rotation_rate_e must be finite, at most 0.1 rad/s");
    Require(drift->translation_rate_e.allFinite() && drift->translation_rate_e.norm() <= 0.01,
            "camera_drift.translation_rate_e must be finite, at most 0.01 m/s");
  }
  Require(
      std::isfinite(options.camera_time_offset_s) && std::abs(options.camera_time_offset_s) <= 1.0,
      "camera_time_offset_s must be in [-1, 1] s, got " + Number(options.camera_time_offset_s));
}

bool DropsImage(const SimRobotOptions& options, int64_t slot) {
  if (options.image_drop_fraction <= 0.0) return false;
  // SplitMix64 of (seed, slot): independent of the thread and the order the slots are taken in.
  std::uint64_t z = (static_cast<std::uint64_t>(options.seed) << 32) ^
                    static_cast<std::uint64_t>(slot) ^ 0x5eed'1ab5'0000'0000ULL;
  z += 0x9e37'79b9'7f4a'7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58'476d'1ce4'e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d0'49bb'1331'11ebULL;
  z ^= z >> 31;
  const double uniform = static_cast<double>(z >> 11) * 0x1.0p-53;  // [0, 1)
  return uniform < options.image_drop_fraction;
}

SimRobot::SimRobot(const SimRobotOptions& options)
    : options_(Validated(options)),
      arm_(MakeArm(options)),
      fMo_(TagInBase(options, *arm_)),
      tool_eMc_(options.tool_eMc.value_or(options.eMc)),
      eMc_(options.eMc),
      camera_(options.camera),
      gate_(GateOptions(options)),
      session_id_(options.session_id.empty() ? messages::NewSessionId("simrobot")
                                             : options.session_id),
      rng_(options.seed),
      latency_us_(std::llround(options.command_latency_s * 1e6)),
      watchdog_us_(std::llround(options.watchdog_s * 1e6)),
      occlusion_start_us_(std::llround(options.occlusion_start_s * 1e6)),
      occlusion_duration_us_(std::llround(options.occlusion_duration_s * 1e6)),
      camera_time_offset_us_(std::llround(options.camera_time_offset_s * 1e6)) {
  ApplyDueCameraBumps();
}

SimRobot::~SimRobot() = default;

int64_t SimRobot::NextStepUtime() const {
  return clock_start_utime_ +
         std::llround(static_cast<double>(steps_since_start_ + 1) * 1e6 / options_.physics_rate_hz);
}

void SimRobot::TakeFault() {
  if (fault_utime_ != 0) return;
  std::string fault = arm_->fault();
  if (fault.empty() && options_.arm_fault_s &&
      now_utime_ - clock_start_utime_ >= std::llround(*options_.arm_fault_s * 1e6)) {
    fault =
        "an emergency stop (the simulated fault at " + ShortNumber(*options_.arm_fault_s) + " s)";
  }
  if (fault.empty()) return;
  std::lock_guard<std::mutex> lock(fault_mutex_);
  fault_ = fault;
  fault_utime_ = now_utime_;
}

std::string SimRobot::fault() const {
  std::lock_guard<std::mutex> lock(fault_mutex_);
  return fault_;
}

void SimRobot::Step() {
  TakeFault();
  if (fault_utime_ != 0) {
    pending_.clear();
    commanded_ = false;
    e_twist_.setZero();
  }
  while (!pending_.empty() && pending_.front().effect_utime <= now_utime_) {
    e_twist_ = pending_.front().e_twist;
    last_effect_utime_ = pending_.front().effect_utime;
    last_effected_receipt_utime_ = pending_.front().receipt_utime;
    commanded_ = true;
    pending_.pop_front();
  }
  if (commanded_ && now_utime_ - last_effect_utime_ >= watchdog_us_) {
    if (!e_twist_.isZero(0.0)) {
      ++watchdog_stops_;
      last_watchdog_stop_utime_ = now_utime_;
    }
    commanded_ = false;
    e_twist_.setZero();
  }
  if (commanded_) {
    arm_->SetEndEffectorTwist(e_twist_);
  } else {
    arm_->Stop();
  }
  const int64_t next_utime = NextStepUtime();
  if (IsMoving()) last_motion_utime_ = next_utime;
  const double dt = static_cast<double>(next_utime - now_utime_) * 1e-6;
  arm_->Step(dt);
  now_utime_ = next_utime;
  ++steps_since_start_;
  ApplyDueCameraBumps();
  if (const std::optional<CameraDrift>& drift = options_.camera_drift;
      drift && now_utime_ - clock_start_utime_ >= std::llround(drift->start_s * 1e6)) {
    eMc_ = BumpedHandEye(eMc_, CameraBump{0.0, dt * drift->rotation_rate_e,
                                          dt * drift->translation_rate_e, std::nullopt});
  }
}

void SimRobot::ApplyDueCameraBumps() {
  const std::vector<CameraBump>& bumps = options_.camera_bumps;
  for (; next_camera_bump_ < bumps.size(); ++next_camera_bump_) {
    const CameraBump& bump = bumps[next_camera_bump_];
    if (now_utime_ - clock_start_utime_ < std::llround(bump.time_s * 1e6)) break;
    eMc_ = BumpedHandEye(eMc_, bump);
    ++camera_bumps_applied_;
    last_camera_bump_utime_ = now_utime_;
  }
}

void SimRobot::BumpCamera(const Eigen::Isometry3d& eMc) {
  eyeloop::ValidatePose(eMc, "SimRobot::BumpCamera: eMc");
  eMc_ = eMc;
  ++camera_bumps_applied_;
  last_camera_bump_utime_ = now_utime_;
}

void SimRobot::StepUntil(int64_t utime) {
  while (now_utime_ < utime) Step();
}

void SimRobot::RestartClockAt(int64_t utime) {
  if (utime < now_utime_) {
    throw InputError("SimRobot::RestartClockAt: " + std::to_string(utime) +
                     " us is before the clock's " + std::to_string(now_utime_) + " us");
  }
  arm_->Stop();
  pending_.clear();
  commanded_ = false;
  e_twist_.setZero();
  clock_start_utime_ = utime;
  steps_since_start_ = 0;
  now_utime_ = utime;
  ApplyDueCameraBumps();
}

Verdict SimRobot::ReceiveCommand(const Command& command) {
  if (fault_utime_ != 0) return gate_.RefuseForArmFault();
  const Verdict verdict = gate_.Check(command, now_utime_);
  if (!verdict.accepted) return verdict;
  Vector6d twist;
  twist << command.linear_velocity[0], command.linear_velocity[1], command.linear_velocity[2],
      command.angular_velocity[0], command.angular_velocity[1], command.angular_velocity[2];
  if (command.frame == Command::FRAME_CAMERA) twist = CameraToEndEffectorTwist(tool_eMc_, twist);
  pending_.push_back(Pending{now_utime_, now_utime_ + latency_us_, twist});
  last_receipt_utime_ = now_utime_;
  return verdict;
}

eyeloop_msgs::robot_state_t SimRobot::State() {
  eyeloop_msgs::robot_state_t state{};
  state.version = eyeloop_msgs::robot_state_t::CURRENT_VERSION;
  state.utime = now_utime_;
  state.seq = ++state_seq_;
  state.session_id = session_id_;
  state.commander_session_id = gate_.HoldingSession(now_utime_);
  state.num_joints = 6;
  std::normal_distribution<double> noise(0.0, 1.0);
  Vector6d q;
  for (int i = 0; i < 6; ++i) {
    q(i) = arm_->q()(i) + options_.encoder_noise_rad * noise(rng_);
    state.joint_position.push_back(q(i));
    state.joint_velocity.push_back(arm_->qdot()(i));
  }
  const Eigen::Isometry3d fMe = arm_->FMeAt(q);
  for (int i = 0; i < 3; ++i) state.fMe_translation[i] = fMe.translation()(i);
  const Eigen::Vector4d wxyz = eyeloop::QuaternionWxyz(fMe.linear());
  for (int i = 0; i < 4; ++i) state.fMe_quaternion_wxyz[i] = wxyz(i);
  if (fault_utime_ != 0) {
    state.fault = fault();
    // The message's limit, the NUL included (messages/validated_decode.h).
    constexpr std::size_t kMaxFaultBytes = 255;
    if (state.fault.size() > kMaxFaultBytes) state.fault.resize(kMaxFaultBytes);
  }
  return state;
}

eyeloop_msgs::camera_image_t SimRobot::Image() {
  return ToCameraImage(camera_.Render(RenderedTagInCamera()), CameraStampUtime(now_utime_),
                       ++image_seq_, session_id_);
}

Eigen::Isometry3d SimRobot::TrueTagInCamera() const {
  return (arm_->fMe() * eMc_).inverse() * fMo_;
}

bool SimRobot::TagOccluded() const {
  const int64_t since_start = now_utime_ - clock_start_utime_;
  return occlusion_duration_us_ > 0 && since_start >= occlusion_start_us_ &&
         since_start < occlusion_start_us_ + occlusion_duration_us_;
}

Eigen::Isometry3d SimRobot::RenderedTagInCamera() const {
  if (!TagOccluded()) return TrueTagInCamera();
  Eigen::Isometry3d behind = NominalTagInCamera();
  behind.translation().z() = -1.0;
  return behind;
}

bool SimRobot::IsMoving() const { return !arm_->qdot().isZero(0.0); }

}  // namespace eyeloop::sim
