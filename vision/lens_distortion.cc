#include "vision/lens_distortion.h"

#include <Eigen/LU>

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace eyeloop::vision {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxNewtonIterations = 50;
constexpr double kStepTolerance = 1e-14;
constexpr double kResidualTolerance = 1e-12;
// A residual this small is the rounding of the model's own evaluation: nothing left to solve.
constexpr double kConverged = 4e-16;
constexpr int kFoldSamples = 8;
constexpr int kMaxHalvings = 60;

// The radial-tangential model's coefficients by name (ViSP's kud is k1 of the same model).
struct RadialTangential {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0, k4 = 0, k5 = 0, k6 = 0;
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
};

RadialTangential AsRadialTangential(const LensDistortion& distortion) {
  const std::array<double, 12>& c = distortion.coefficients;
  RadialTangential m;
  if (distortion.model == DistortionModel::kVisp) {
    m.k1 = c[0];
  } else if (distortion.model == DistortionModel::kRadialTangential) {
    m = {c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10], c[11]};
  }
  return m;
}

Eigen::Vector2d DistortRadialTangential(const RadialTangential& m, const Eigen::Vector2d& xy) {
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial =
      (1.0 + m.k1 * r2 + m.k2 * r4 + m.k3 * r6) / (1.0 + m.k4 * r2 + m.k5 * r4 + m.k6 * r6);
  return {x * radial + 2.0 * m.p1 * x * y + m.p2 * (r2 + 2.0 * x * x) + m.s1 * r2 + m.s2 * r4,
          y * radial + m.p1 * (r2 + 2.0 * y * y) + 2.0 * m.p2 * x * y + m.s3 * r2 + m.s4 * r4};
}

Eigen::Matrix2d JacobianRadialTangential(const RadialTangential& m, const Eigen::Vector2d& xy) {
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double a = 1.0 + m.k1 * r2 + m.k2 * r4 + m.k3 * r6;
  const double b = 1.0 + m.k4 * r2 + m.k5 * r4 + m.k6 * r6;
  const double da = m.k1 + 2.0 * m.k2 * r2 + 3.0 * m.k3 * r4;  // d a / d r^2
  const double db = m.k4 + 2.0 * m.k5 * r2 + 3.0 * m.k6 * r4;
  const double radial = a / b;
  const double dradial = (da * b - a * db) / (b * b);  // d radial / d r^2
  const double dsx = m.s1 + 2.0 * m.s2 * r2;           // d (s1 r^2 + s2 r^4) / d r^2
  const double dsy = m.s3 + 2.0 * m.s4 * r2;
  Eigen::Matrix2d jacobian;
  jacobian(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * m.p1 * y + 6.0 * m.p2 * x + 2.0 * x * dsx;
  jacobian(0, 1) = 2.0 * x * y * dradial + 2.0 * m.p1 * x + 2.0 * m.p2 * y + 2.0 * y * dsx;
  jacobian(1, 0) = 2.0 * x * y * dradial + 2.0 * m.p1 * x + 2.0 * m.p2 * y + 2.0 * x * dsy;
  jacobian(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * m.p1 * y + 2.0 * m.p2 * x + 2.0 * y * dsy;
  return jacobian;
}

// theta_d(theta) of the equidistant model and its derivative.
double FisheyeAngle(const std::array<double, 12>& k, double theta) {
  const double t2 = theta * theta;
  return theta * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}

double FisheyeAngleSlope(const std::array<double, 12>& k, double theta) {
  const double t2 = theta * theta;
  return 1.0 + t2 * (3.0 * k[0] + t2 * (5.0 * k[1] + t2 * (7.0 * k[2] + t2 * 9.0 * k[3])));
}

Eigen::Vector2d DistortEquidistant(const std::array<double, 12>& k, const Eigen::Vector2d& xy) {
  const double r = xy.norm();
  if (r == 0.0) return xy;
  return xy * (FisheyeAngle(k, std::atan(r)) / r);
}

Eigen::Matrix2d JacobianEquidistant(const std::array<double, 12>& k, const Eigen::Vector2d& xy) {
  const double r = xy.norm();
  if (r == 0.0) return Eigen::Matrix2d::Identity();
  // (x', y') = s(r) (x, y) with s = theta_d / r: J = s I + s'(r) (x, y)(x, y)^T / r.
  const double theta = std::atan(r);
  const double scale = FisheyeAngle(k, theta) / r;
  const double dtheta_dr = 1.0 / (1.0 + r * r);
  const double dscale_dr = (FisheyeAngleSlope(k, theta) * dtheta_dr - scale) / r;
  return scale * Eigen::Matrix2d::Identity() + (dscale_dr / r) * xy * xy.transpose();
}

// The equidistant inverse: theta from theta_d = |(x', y')| by Newton's method on the monotone
// part of theta_d(theta) in [0, pi/2).
Eigen::Vector2d UndistortEquidistant(const std::array<double, 12>& k,
                                     const Eigen::Vector2d& distorted) {
  const double theta_d = distorted.norm();
  if (theta_d == 0.0) return distorted;
  // Damped Newton: a step is halved until it lowers the residual and stays where the model
  // rises (slope > 0) and the ray is in front of the lens (theta < pi/2).
  double theta = std::min(theta_d, 1.5);
  while (!(FisheyeAngleSlope(k, theta) > 0.0) && theta > 1e-300) theta /= 2.0;
  double residual = FisheyeAngle(k, theta) - theta_d;
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    if (std::abs(residual) <= kConverged * (1.0 + theta_d)) break;
    double step = residual / FisheyeAngleSlope(k, theta);
    double next = theta - step;
    double next_residual = FisheyeAngle(k, next) - theta_d;
    for (int halving = 0; halving < kMaxHalvings; ++halving) {
      if (next > 0.0 && next < M_PI / 2 && FisheyeAngleSlope(k, next) > 0.0 &&
          std::abs(next_residual) < std::abs(residual)) {
        break;
      }
      step /= 2.0;
      next = theta - step;
      next_residual = FisheyeAngle(k, next) - theta_d;
    }
    if (!(std::abs(next_residual) <= std::abs(residual))) break;
    theta = next;
    residual = next_residual;
    if (std::abs(step) <= kStepTolerance * (1.0 + theta)) break;
  }
  if (!(std::abs(FisheyeAngle(k, theta) - theta_d) <= kResidualTolerance * (1.0 + theta_d))) {
    return Eigen::Vector2d::Constant(kNaN);
  }
  for (int sample = 1; sample <= kFoldSamples; ++sample) {
    if (!(FisheyeAngleSlope(k, theta * sample / kFoldSamples) > 0.0)) {
      return Eigen::Vector2d::Constant(kNaN);
    }
  }
  return distorted * (std::tan(theta) / theta_d);
}

bool IsRadialOnly(const RadialTangential& m) {
  return m.p1 == 0.0 && m.p2 == 0.0 && m.s1 == 0.0 && m.s2 == 0.0 && m.s3 == 0.0 && m.s4 == 0.0;
}

// f(r) = r radial(r^2) of a radial-only model, and its derivative in r.
struct RadialValue {
  double image = 0.0;
  double slope = 0.0;
};

RadialValue Radial(const RadialTangential& m, double r) {
  const double r2 = r * r;
  const double a = 1.0 + r2 * (m.k1 + r2 * (m.k2 + r2 * m.k3));
  const double b = 1.0 + r2 * (m.k4 + r2 * (m.k5 + r2 * m.k6));
  const double da = 2.0 * r * (m.k1 + r2 * (2.0 * m.k2 + 3.0 * r2 * m.k3));  // d a / d r
  const double db = 2.0 * r * (m.k4 + r2 * (2.0 * m.k5 + 3.0 * r2 * m.k6));
  const double inverse_b = 1.0 / b;
  return {r * a * inverse_b, (a * b + r * (da * b - a * db)) * inverse_b * inverse_b};
}

// A radial-only model moves a point along its radius: the inverse is the 1-D one of
// f(r) = r radial(r^2), on its rising part (det J = radial * f'(r) > 0 there, radial > 0).
Eigen::Vector2d UndistortRadial(const RadialTangential& m, const Eigen::Vector2d& distorted) {
  const double target = distorted.norm();
  if (target == 0.0) return distorted;
  double r = target;
  RadialValue value = Radial(m, r);
  while (!(value.slope > 0.0) && r > 1e-300) value = Radial(m, r /= 2.0);
  double residual = value.image - target;
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    if (std::abs(residual) <= kConverged * (1.0 + target)) break;
    double step = residual / value.slope;
    double next = r - step;
    RadialValue next_value = Radial(m, next);
    for (int halving = 0; halving < kMaxHalvings; ++halving) {
      if (next > 0.0 && next_value.slope > 0.0 &&
          std::abs(next_value.image - target) < std::abs(residual)) {
        break;
      }
      step /= 2.0;
      next = r - step;
      next_value = Radial(m, next);
    }
    if (!(std::abs(next_value.image - target) <= std::abs(residual))) break;
    r = next;
    value = next_value;
    residual = value.image - target;
    if (std::abs(step) <= kStepTolerance * (1.0 + r)) break;
  }
  if (!(std::abs(residual) <= kResidualTolerance * (1.0 + target))) {
    return Eigen::Vector2d::Constant(kNaN);
  }
  for (int sample = 1; sample < kFoldSamples; ++sample) {
    const RadialValue along = Radial(m, r * sample / kFoldSamples);
    if (!(along.slope > 0.0) || !(along.image > 0.0)) return Eigen::Vector2d::Constant(kNaN);
  }
  return distorted * (r / target);
}

Eigen::Vector2d UndistortRadialTangential(const RadialTangential& m,
                                          const Eigen::Vector2d& distorted) {
  if (IsRadialOnly(m)) return UndistortRadial(m, distorted);
  // Damped Newton from (x, y) = (x', y'): a step is halved until it lowers the residual and
  // stays where the model does not fold (det J > 0; it is 1 on the optical axis).
  Eigen::Vector2d xy = distorted;
  while (!(JacobianRadialTangential(m, xy).determinant() > 0.0) && xy.norm() > 1e-300) xy /= 2.0;
  Eigen::Vector2d residual = DistortRadialTangential(m, xy) - distorted;
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    if (residual.norm() <= kConverged * (1.0 + distorted.norm())) break;
    Eigen::Vector2d step = JacobianRadialTangential(m, xy).partialPivLu().solve(residual);
    Eigen::Vector2d next = xy - step;
    Eigen::Vector2d next_residual = DistortRadialTangential(m, next) - distorted;
    for (int halving = 0; halving < kMaxHalvings; ++halving) {
      if (JacobianRadialTangential(m, next).determinant() > 0.0 &&
          next_residual.norm() < residual.norm()) {
        break;
      }
      step /= 2.0;
      next = xy - step;
      next_residual = DistortRadialTangential(m, next) - distorted;
    }
    if (!(next_residual.norm() <= residual.norm())) break;
    xy = next;
    residual = next_residual;
    if (step.norm() <= kStepTolerance * (1.0 + xy.norm())) break;
  }
  if (!((DistortRadialTangential(m, xy) - distorted).norm() <=
        kResidualTolerance * (1.0 + distorted.norm()))) {
    return Eigen::Vector2d::Constant(kNaN);
  }
  for (int sample = 1; sample <= kFoldSamples; ++sample) {
    const Eigen::Vector2d along = xy * (static_cast<double>(sample) / kFoldSamples);
    if (!(JacobianRadialTangential(m, along).determinant() > 0.0)) {
      return Eigen::Vector2d::Constant(kNaN);
    }
  }
  return xy;
}

}  // namespace

std::string DistortionModelName(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone:
      return "none";
    case DistortionModel::kVisp:
      return "visp-kud";
    case DistortionModel::kRadialTangential:
      return "radial-tangential";
    case DistortionModel::kEquidistant:
      return "equidistant";
  }
  return "unknown";
}

int DistortionCoefficientCount(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone:
      return 0;
    case DistortionModel::kVisp:
      return 1;
    case DistortionModel::kRadialTangential:
      return 12;
    case DistortionModel::kEquidistant:
      return 4;
  }
  return 0;
}

std::string DistortionCoefficientName(DistortionModel model, int index) {
  static const char* const kRadialTangentialNames[] = {"k1", "k2", "p1", "p2", "k3", "k4",
                                                       "k5", "k6", "s1", "s2", "s3", "s4"};
  if (index < 0 || index >= DistortionCoefficientCount(model)) return "?";
  if (model == DistortionModel::kVisp) return "kud";
  if (model == DistortionModel::kEquidistant) return "k" + std::to_string(index + 1);
  return kRadialTangentialNames[index];
}

std::string DistortionDescription(const LensDistortion& distortion) {
  if (!Distorts(distortion)) return "no distortion";
  std::ostringstream text;
  text << std::setprecision(6) << DistortionModelName(distortion.model) << " distortion";
  const char* separator = " ";
  for (int k = 0; k < DistortionCoefficientCount(distortion.model); ++k) {
    if (distortion.coefficients[k] == 0.0) continue;
    text << separator << DistortionCoefficientName(distortion.model, k) << " "
         << distortion.coefficients[k];
    separator = ", ";
  }
  return text.str();
}

bool Distorts(const LensDistortion& distortion) {
  const int count = DistortionCoefficientCount(distortion.model);
  for (int k = 0; k < count; ++k) {
    if (distortion.coefficients[k] != 0.0) return true;
  }
  return false;
}

Eigen::Vector2d Distort(const LensDistortion& distortion, const Eigen::Vector2d& xy) {
  switch (distortion.model) {
    case DistortionModel::kNone:
      return xy;
    case DistortionModel::kEquidistant:
      return DistortEquidistant(distortion.coefficients, xy);
    case DistortionModel::kVisp:
    case DistortionModel::kRadialTangential:
      return DistortRadialTangential(AsRadialTangential(distortion), xy);
  }
  return xy;
}

Eigen::Matrix2d DistortJacobian(const LensDistortion& distortion, const Eigen::Vector2d& xy) {
  switch (distortion.model) {
    case DistortionModel::kNone:
      return Eigen::Matrix2d::Identity();
    case DistortionModel::kEquidistant:
      return JacobianEquidistant(distortion.coefficients, xy);
    case DistortionModel::kVisp:
    case DistortionModel::kRadialTangential:
      return JacobianRadialTangential(AsRadialTangential(distortion), xy);
  }
  return Eigen::Matrix2d::Identity();
}

Eigen::Vector2d Undistort(const LensDistortion& distortion, const Eigen::Vector2d& distorted) {
  if (!distorted.allFinite()) return Eigen::Vector2d::Constant(kNaN);
  if (!Distorts(distortion)) return distorted;
  if (distortion.model == DistortionModel::kEquidistant) {
    return UndistortEquidistant(distortion.coefficients, distorted);
  }
  return UndistortRadialTangential(AsRadialTangential(distortion), distorted);
}

}  // namespace eyeloop::vision
