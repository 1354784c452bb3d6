#include "sim/viper_arm.h"

#include "core/input_error.h"

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/robot/vpViper850.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace eyeloop::sim {
namespace {

vpColVector ToVisp(const Vector6d& v) {
  vpColVector out(6);
  for (int i = 0; i < 6; ++i) out[i] = v(i);
  return out;
}

Vector6d FromVisp(const vpColVector& v) {
  Vector6d out;
  for (int i = 0; i < 6; ++i) out(i) = v[i];
  return out;
}

// Below this smallest singular value of eJe the inverse is damped.
constexpr double kSingularityThreshold = 1e-3;

}  // namespace

struct ViperArm::Model {
  vpViper850 viper;
};

ViperArm::ViperArm(const Vector6d& q, double joint_velocity_limit_rad_s)
    : model_(std::make_unique<Model>()),
      q_(q),
      qdot_(Vector6d::Zero()),
      joint_velocity_limit_(joint_velocity_limit_rad_s) {
  joint_min_ = FromVisp(model_->viper.getJointMin());
  joint_max_ = FromVisp(model_->viper.getJointMax());
  if (!q.allFinite()) throw InputError("ViperArm: the initial joint positions are not finite");
  for (int i = 0; i < 6; ++i) {
    if (q(i) < joint_min_(i) || q(i) > joint_max_(i)) {
      throw InputError("ViperArm: joint " + std::to_string(i + 1) + " at " + std::to_string(q(i)) +
                       " rad is outside its limits [" + std::to_string(joint_min_(i)) + ", " +
                       std::to_string(joint_max_(i)) + "]");
    }
  }
  if (!(joint_velocity_limit_rad_s > 0.0)) {
    throw InputError("ViperArm: the joint velocity limit must be positive");
  }
}

ViperArm::~ViperArm() = default;

Eigen::Isometry3d ViperArm::FMeAt(const Vector6d& q) const {
  vpHomogeneousMatrix m;
  model_->viper.get_fMe(ToVisp(q), m);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) pose.linear()(i, j) = m[i][j];
    pose.translation()(i) = m[i][3];
  }
  return pose;
}

Matrix6d ViperArm::eJe() const {
  vpMatrix m;
  model_->viper.get_eJe(ToVisp(q_), m);
  Matrix6d J;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) J(i, j) = m[i][j];
  }
  return J;
}

void ViperArm::SetEndEffectorTwist(const Vector6d& e_twist) {
  const Eigen::JacobiSVD<Matrix6d> svd(eJe(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  // Damped least squares: s / (s^2 + damping^2) instead of 1 / s near a singularity.
  const Vector6d s = svd.singularValues();
  const double damping = s.minCoeff() < kSingularityThreshold ? kSingularityThreshold : 0.0;
  const Vector6d inverse = s.cwiseQuotient((s.cwiseAbs2().array() + damping * damping).matrix());
  Vector6d qdot = svd.matrixV() * inverse.asDiagonal() * svd.matrixU().transpose() * e_twist;
  const double largest = qdot.cwiseAbs().maxCoeff();
  if (largest > joint_velocity_limit_) qdot *= joint_velocity_limit_ / largest;
  qdot_ = qdot;
}

void ViperArm::Step(double dt) {
  for (int i = 0; i < 6; ++i) {
    const double next = q_(i) + qdot_(i) * dt;
    if (next <= joint_min_(i) || next >= joint_max_(i)) {
      q_(i) = std::clamp(next, joint_min_(i), joint_max_(i));
      qdot_(i) = 0.0;
    } else {
      q_(i) = next;
    }
  }
}

}  // namespace eyeloop::sim
