// Two simulated pose streams of one smooth trajectory, for the stream calibration's tests: the
// robot's fMe at its rate on its clock, the camera's cMo at another rate on a clock `offset_s`
// behind (the robot pose of a camera pose stamped t is the robot's at t + offset_s), with gaps.
#pragma once

#include "calib/pose_streams.h"
#include "core/rotation.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <random>
#include <string>
#include <vector>

namespace eyeloop::test {

struct SimulatedStreams {
  std::vector<calib::TimedPose> robot, camera;
};

struct StreamSimulation {
  double offset_s = 0.05;
  double robot_rate_hz = 50.0, camera_rate_hz = 30.0;
  double duration_s = 60.0;
  double camera_noise_m = 5e-4, camera_noise_rad = 1e-3;
  bool eye_to_hand = false;
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();  ///< fMc when eye_to_hand
  Eigen::Isometry3d fMo = Eigen::Isometry3d::Identity();  ///< eMo when eye_to_hand
  std::uint32_t seed = 1;
};

// The end-effector pose at true time t: turning about changing axes, moving a few centimetres.
inline Eigen::Isometry3d TrajectoryAt(double t) {
  Eigen::Isometry3d fMe = Eigen::Isometry3d::Identity();
  fMe.translation() << 0.4 + 0.1 * std::sin(0.5 * t), 0.08 * std::sin(0.6 * t + 1.0),
      0.5 + 0.05 * std::sin(0.4 * t + 2.0);
  fMe.linear() = RotationExp(Eigen::Vector3d(
      0.5 * std::sin(0.7 * t), 0.4 * std::sin(0.45 * t + 1.0), 0.6 * std::sin(0.33 * t + 2.0)));
  return fMe;
}

inline SimulatedStreams SimulateStreams(const StreamSimulation& s) {
  SimulatedStreams streams;
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (double t = 0.0; t <= s.duration_s; t += 1.0 / s.robot_rate_hz) {
    if (t > 40.0 && t < 40.3) continue;  // a gap the robot's stream has
    streams.robot.push_back({t, TrajectoryAt(t)});
  }
  for (double tau = 0.013; tau <= s.duration_s; tau += 1.0 / s.camera_rate_hz) {
    if (tau > 20.0 && tau < 21.5) continue;  // the target out of view
    const Eigen::Isometry3d fMe = TrajectoryAt(tau);
    Eigen::Isometry3d cMo =
        s.eye_to_hand ? s.eMc.inverse() * fMe * s.fMo : (fMe * s.eMc).inverse() * s.fMo;
    Eigen::Vector3d dt, dr;
    for (int i = 0; i < 3; ++i) dt(i) = s.camera_noise_m * normal(rng);
    for (int i = 0; i < 3; ++i) dr(i) = s.camera_noise_rad * normal(rng);
    cMo.translation() += dt;
    cMo.linear() = RotationExp(dr) * cMo.linear();
    streams.camera.push_back({tau - s.offset_s, cMo});
  }
  return streams;
}

// The ETH layout (no header; t, x, y, z, qx, qy, qz, qw) or, `named`, eyeloop's
// t_s,tx,ty,tz,qw,qx,qy,qz.
inline void WriteStream(const std::string& path, const std::vector<calib::TimedPose>& stream,
                        bool named) {
  std::ofstream out(path);
  out << std::setprecision(17);
  if (named) out << "t_s,tx,ty,tz,qw,qx,qy,qz\n";
  for (const calib::TimedPose& p : stream) {
    const Eigen::Quaterniond q(p.pose.linear());
    const Eigen::Vector3d t = p.pose.translation();
    out << p.t_s << "," << t.x() << "," << t.y() << "," << t.z() << ",";
    if (named) {
      out << q.w() << "," << q.x() << "," << q.y() << "," << q.z() << "\n";
    } else {
      out << q.x() << "," << q.y() << "," << q.z() << "," << q.w() << "\n";
    }
  }
}

}  // namespace eyeloop::test
