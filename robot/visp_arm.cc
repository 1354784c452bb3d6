#include "robot/visp_arm.h"

#include "core/input_error.h"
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

// A ViSP arm with joint kinematics (get_fMe(q)): its simulators, and the real arms that share
// vpRobot's velocity interface.
template <typename Robot>
class VispArm : public DriverArm {
 public:
  explicit VispArm(const sim::Vector6d& start) : robot_(std::make_unique<Robot>(false)) {
    robot_->setVerbose(false);
    robot_->setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
    MoveTo(start);
    Read();
  }
  ~VispArm() override {
    // Stop first: the driver's own thread would otherwise keep the last velocity.
    robot_->setVelocity(vpRobot::REFERENCE_FRAME, vpColVector(6, 0.0));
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
    sim::Vector6d twist = e_twist;
    // Scaled down together, direction kept, as vpRobot::saturateVelocities does.
    const double scale = std::max({1.0, twist.head<3>().norm() / max_translation_speed(),
                                   twist.tail<3>().norm() / max_rotation_speed()});
    if (scale > 1.0) {
      twist /= scale;
      if (e_twist != last_saturated_) ++saturated_;
      last_saturated_ = e_twist;
    }
    const Eigen::Matrix3d fRe = fMe().linear();
    sim::Vector6d f_twist;
    f_twist << fRe * twist.head<3>(), fRe * twist.tail<3>();
    robot_->setVelocity(vpRobot::REFERENCE_FRAME, ToVisp(f_twist));
  }

  void Stop() override { robot_->setVelocity(vpRobot::REFERENCE_FRAME, vpColVector(6, 0.0)); }

  void Step(double) override {
    Read();
    if (robot_->getRobotState() != vpRobot::STATE_VELOCITY_CONTROL) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (fault_.empty()) {
        fault_ = "the driver left velocity control on its own (a joint at its limit?) at q = (";
        for (int i = 0; i < 6; ++i) fault_ += (i ? ", " : "") + std::to_string(q_(i));
        fault_ += ")";
      }
    }
  }

  std::string fault() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return fault_;
  }

  long saturated_twists() const override { return saturated_; }
  double max_translation_speed() const override { return robot_->getMaxTranslationVelocity(); }
  double max_rotation_speed() const override { return robot_->getMaxRotationVelocity(); }

 private:
  void Read() {
    vpColVector q, qdot;
    robot_->getPosition(vpRobot::ARTICULAR_FRAME, q);
    robot_->getVelocity(vpRobot::ARTICULAR_FRAME, qdot);
    q_ = FromVisp(q);
    qdot_ = FromVisp(qdot);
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
  mutable std::mutex mutex_;
  std::string fault_;
  sim::Vector6d q_ = sim::Vector6d::Zero(), qdot_ = sim::Vector6d::Zero();
  sim::Vector6d last_saturated_ = sim::Vector6d::Zero();
  long saturated_ = 0;
};

}  // namespace

const std::vector<DriverInfo>& Drivers() {
  static const std::vector<DriverInfo> drivers = {
      {"visp-viper850-sim", "ViSP's simulated Viper 850 (vpSimulatorViper850, no display)", true},
      {"visp-afma6-sim", "ViSP's simulated Afma6 gantry (vpSimulatorAfma6, no display)", true},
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

std::unique_ptr<DriverArm> MakeDriverArm(const std::string& name) {
  RequireDriver(name);
  if (name == "visp-viper850-sim") {
    return std::make_unique<VispArm<vpSimulatorViper850>>(StartJoints(name));
  }
  if (name == "visp-afma6-sim") {
    return std::make_unique<VispArm<vpSimulatorAfma6>>(StartJoints(name));
  }
  throw InputError("--driver " + name + ": eyeloop does not drive it yet");
}

}  // namespace eyeloop::robot
