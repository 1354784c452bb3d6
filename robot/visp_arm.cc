#include "robot/visp_arm.h"

#include "core/input_error.h"
#include "core/text.h"
#include "robot/flying_camera_arm.h"
#include "robot/speed_limit.h"
#include "sim/sim_robot.h"

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpConfig.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/robot/vpRobot.h>
#include <visp3/robot/vpSimulatorAfma6.h>
#include <visp3/robot/vpSimulatorViper850.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace eyeloop::robot {
namespace {

sim::Vector6d FromVisp(const vpColVector& v) {
  sim::Vector6d out = sim::Vector6d::Zero();
  for (unsigned i = 0; i < 6 && i < v.size(); ++i) out(i) = v[i];
  return out;
}

vpColVector ToVisp(const sim::Vector6d& v) {
  vpColVector out(6);
  for (int i = 0; i < 6; ++i) out[static_cast<unsigned>(i)] = v(i);
  return out;
}

// How close to a joint limit a joint is at it, rad (m for a prismatic joint). ViSP's simulators
// hold a joint exactly at its limit.
constexpr double kAtLimit = 1e-4;

// A ViSP arm with joint kinematics (get_fMe(q)): its simulators, and the real arms that share
// vpRobot's velocity interface.
template <typename Robot>
class VispArm : public DriverArm {
 public:
  explicit VispArm(const sim::Vector6d& start)
      : robot_(std::make_unique<Robot>(false)),
        limit_(robot_->getMaxTranslationVelocity(), robot_->getMaxRotationVelocity()) {
    robot_->setVerbose(false);
    robot_->setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
    MoveTo(start);
    Read();
  }
  ~VispArm() override {
    // Stop first: the driver's own thread would otherwise keep the last velocity.
    Stop();
    robot_->setRobotState(vpRobot::STATE_STOP);
  }

  const sim::Vector6d& q() const override { return q_; }
  const sim::Vector6d& qdot() const override { return qdot_; }

  Eigen::Isometry3d FMeAt(const sim::Vector6d& q) const override {
    vpHomogeneousMatrix m;
    robot_->get_fMe(ToVisp(q), m);
    Eigen::Isometry3d fMe = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        fMe.linear()(i, j) = m[static_cast<unsigned>(i)][static_cast<unsigned>(j)];
      fMe.translation()(i) = m[static_cast<unsigned>(i)][3];
    }
    return fMe;
  }

  void SetEndEffectorTwist(const sim::Vector6d& e_twist) override {
    if (faulted_) return;
    const sim::Vector6d twist = limit_.Apply(e_twist);
    const Eigen::Matrix3d fRe = fMe().linear();
    sim::Vector6d f_twist;
    f_twist << fRe * twist.head<3>(), fRe * twist.tail<3>();
    robot_->setVelocity(vpRobot::REFERENCE_FRAME, ToVisp(f_twist));
  }

  // After a fault the driver is in vpRobot::STATE_STOP, and stays there: a velocity would put it
  // back in velocity control.
  void Stop() override {
    if (!faulted_) robot_->setVelocity(vpRobot::REFERENCE_FRAME, vpColVector(6, 0.0));
  }

  void Step(double) override {
    if (faulted_) {
      // Stopped for good: its last joints stand, whatever the driver reads now.
      qdot_.setZero();
      return;
    }
    std::string fault;
    if (!Read()) fault = "the driver gave joints that are not finite";
    if (fault.empty() && robot_->getRobotState() != vpRobot::STATE_VELOCITY_CONTROL) {
      fault = "the driver left velocity control on its own";
    }
    // ViSP's simulators hold a joint at its limit and let the others go on; a real arm stops
    // there. So does this one: the servo's motion is no longer the one it commanded.
    const sim::Vector6d low = FromVisp(robot_->getJointMin()),
                        high = FromVisp(robot_->getJointMax());
    for (int i = 0; i < 6 && fault.empty(); ++i) {
      if (q_(i) <= low(i) + kAtLimit || q_(i) >= high(i) - kAtLimit) {
        fault = "joint " + std::to_string(i + 1) + " reached its " +
                (q_(i) <= low(i) + kAtLimit ? "lower limit " + ShortNumber(low(i))
                                            : "upper limit " + ShortNumber(high(i)));
      }
    }
    if (fault.empty()) return;
    robot_->setRobotState(vpRobot::STATE_STOP);
    fault += " at q = (";
    for (int i = 0; i < 6; ++i) fault += (i ? ", " : "") + ShortNumber(q_(i));
    std::lock_guard<std::mutex> lock(mutex_);
    fault_ = fault + ")";
    faulted_ = true;
  }

  std::string fault() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return fault_;
  }

  long saturated_twists() const override { return limit_.saturated(); }
  double max_translation_speed() const override { return limit_.max_translation_speed(); }
  double max_rotation_speed() const override { return limit_.max_rotation_speed(); }

 private:
  // The driver's joints, or false (q_ and qdot_ kept) when it gives numbers that are not finite
  // (ViSP's simulators do, once stopped at a joint limit).
  bool Read() {
    vpColVector q, qdot;
    robot_->getPosition(vpRobot::ARTICULAR_FRAME, q);
    robot_->getVelocity(vpRobot::ARTICULAR_FRAME, qdot);
    const sim::Vector6d q_read = FromVisp(q), qdot_read = FromVisp(qdot);
    if (!q_read.allFinite() || !qdot_read.allFinite()) return false;
    q_ = q_read;
    qdot_ = qdot_read;
    return true;
  }

  // Joint velocities towards `q` (a proportional law, at most 0.5 rad/s or m/s per joint) until
  // every joint is within 1e-4 of it, then rest.
  void MoveTo(const sim::Vector6d& q) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    for (;;) {
      Read();
      const sim::Vector6d error = q - q_;
      if (error.cwiseAbs().maxCoeff() < 1e-4) break;
      if (std::chrono::steady_clock::now() > give_up) {
        robot_->setVelocity(vpRobot::ARTICULAR_FRAME, vpColVector(6, 0.0));
        throw std::runtime_error("the driver did not reach its start pose in 20 s");
      }
      const sim::Vector6d qdot = (error / 0.05).cwiseMax(-0.5).cwiseMin(0.5);
      robot_->setVelocity(vpRobot::ARTICULAR_FRAME, ToVisp(qdot));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    robot_->setVelocity(vpRobot::ARTICULAR_FRAME, vpColVector(6, 0.0));
  }

  std::unique_ptr<Robot> robot_;
  SpeedLimit limit_;
  mutable std::mutex mutex_;
  std::string fault_;     ///< guarded by mutex_
  bool faulted_ = false;  ///< fault_ is set (read and written by the thread that steps the arm)
  sim::Vector6d q_ = sim::Vector6d::Zero(), qdot_ = sim::Vector6d::Zero();
};

}  // namespace

const std::vector<DriverInfo>& Drivers() {
  static const std::vector<DriverInfo> drivers = {
      {"visp-viper850-sim", "ViSP's simulated Viper 850 (vpSimulatorViper850, no display)", true},
      {"visp-afma6-sim", "ViSP's simulated Afma6 gantry (vpSimulatorAfma6, no display)", true},
      {"visp-camera-sim",
       "ViSP's free-flying camera (vpSimulatorCamera): its pose (t, theta u) as joints", true},
#ifdef VISP_HAVE_FRANKA
      {"franka", "a Franka arm (vpRobotFranka): in this ViSP build, not yet driven by eyeloop",
       false},
#else
      {"franka", "a Franka arm (vpRobotFranka): not in this ViSP build", false},
#endif
#ifdef VISP_HAVE_UR_RTDE
      {"ur",
       "a Universal Robots arm (vpRobotUniversalRobots): in this ViSP build, not yet driven by "
       "eyeloop",
       false},
#else
      {"ur", "a Universal Robots arm (vpRobotUniversalRobots): not in this ViSP build", false},
#endif
#ifdef VISP_HAVE_KINOVA
      {"kinova", "a Kinova arm (vpRobotKinova): in this ViSP build, not yet driven by eyeloop",
       false},
#else
      {"kinova", "a Kinova arm (vpRobotKinova): not in this ViSP build", false},
#endif
  };
  return drivers;
}

sim::Vector6d StartJoints(const std::string& name) {
  if (name == "visp-viper850-sim") return sim::HomeJoints();
  if (name == "visp-afma6-sim") {
    const vpAfma6 afma6;
    const sim::Vector6d low = FromVisp(afma6.getJointMin()), high = FromVisp(afma6.getJointMax());
    sim::Vector6d start = 0.5 * (low + high);
    start(3) = 0.0;
    return start;
  }
  if (name == "visp-camera-sim") return sim::Vector6d::Zero();
  throw InputError("--driver " + name + ": no start pose");
}

void RequireDriver(const std::string& name) {
  std::string available;
  for (const DriverInfo& driver : Drivers()) {
    if (driver.available && driver.name == name) return;
    if (driver.available) available += (available.empty() ? "" : ", ") + driver.name;
  }
  for (const DriverInfo& driver : Drivers()) {
    if (driver.name == name) {
      throw InputError("--driver " + name + ": " + driver.description + "; this build has " +
                       available);
    }
  }
  throw InputError("--driver: unknown driver '" + name + "'; this build has " + available);
}

std::unique_ptr<DriverArm> MakeDriverArm(const std::string& name,
                                         const std::optional<sim::Vector6d>& start) {
  RequireDriver(name);
  const sim::Vector6d q = start.value_or(StartJoints(name));
  if (name == "visp-viper850-sim") return std::make_unique<VispArm<vpSimulatorViper850>>(q);
  if (name == "visp-afma6-sim") return std::make_unique<VispArm<vpSimulatorAfma6>>(q);
  if (name == "visp-camera-sim") return MakeFlyingCameraArm(q);
  throw InputError("--driver " + name + ": eyeloop does not drive it yet");
}

}  // namespace eyeloop::robot
