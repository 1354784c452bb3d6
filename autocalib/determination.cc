#include "autocalib/determination.h"

#include "calib/linear_system.h"
#include "core/rotation.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace eyeloop::autocalib {
namespace {

// Below these the robot's motions are weak (file comment): RR-3507's simulations (3.5) take
// rotations of tens of degrees; 5 deg against a pose noise of 0.1 deg leaves the axis to a degree.
constexpr int kFewMotions = 3;
constexpr double kSmallRotationRad = 5.0 * kDegree;
constexpr double kOneAxisSpread = 0.2;
constexpr double kNoTranslationM = 1e-3;

// The one-sigma bound of a covariance block: infinity when it holds a non-finite number or is
// zero (a zero block is what a solver leaves for a direction it could not determine: no bound).
double BlockSigma(const Eigen::Matrix3d& block) {
  if (!block.allFinite()) return std::numeric_limits<double>::infinity();
  const double sigma = calib::LargestSigma(block);
  return sigma > 0.0 ? sigma : std::numeric_limits<double>::infinity();
}

std::string Fixed(double value, int digits) {
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
}

}  // namespace

RobotMotionSummary SummarizeRobotMotions(const std::vector<calib::Motion>& motions) {
  RobotMotionSummary summary;
  summary.motions = static_cast<int>(motions.size());
  if (motions.empty()) return summary;
  std::vector<double> angles;
  Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();
  for (const calib::Motion& motion : motions) {
    const Eigen::Vector3d w = RotationLog(motion.B.linear());
    angles.push_back(w.norm());
    moment += w * w.transpose();
    summary.largest_translation_m =
        std::max(summary.largest_translation_m, motion.B.translation().norm());
  }
  summary.largest_angle_rad = *std::max_element(angles.begin(), angles.end());
  std::nth_element(angles.begin(), angles.begin() + angles.size() / 2, angles.end());
  summary.median_angle_rad = angles[angles.size() / 2];
  const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(moment).eigenvalues();
  summary.axis_spread = e(2) > 0.0 ? std::sqrt(std::max(0.0, e(1)) / e(2)) : 0.0;
  return summary;
}

std::string WeakestPoints(const RobotMotionSummary& summary, int segments, bool for_translation) {
  std::vector<std::string> weak;
  if (summary.motions < kFewMotions) {
    weak.push_back("few motions (" + std::to_string(summary.motions) + ")");
  }
  if (summary.motions > 0 && summary.largest_angle_rad < kSmallRotationRad) {
    weak.push_back("small rotations (the largest " + Fixed(summary.largest_angle_rad / kDegree, 2) +
                   " deg)");
  }
  if (summary.motions > 1 && summary.axis_spread < kOneAxisSpread) {
    weak.push_back("one dominant rotation axis (the motions turn " +
                   Fixed(100.0 * summary.axis_spread, 0) +
                   " % as much about any other: RR-3507 Table 3.1)");
  }
  if (for_translation && summary.motions > 0 && summary.largest_translation_m < kNoTranslationM) {
    weak.push_back("the robot only rotates (its largest translation " +
                   Fixed(1e3 * summary.largest_translation_m, 2) +
                   " mm), so the scale is unobservable (RR-3507 4.2)");
  }
  if (for_translation && segments > 1) {
    weak.push_back("a broken chain (" + std::to_string(segments) +
                   " segments: one scale per motion, RR-3507 eq. 4.4)");
  }
  if (weak.empty()) {
    return "the robot's motions are not weak (" + std::to_string(summary.motions) +
           " motions, up to " + Fixed(summary.largest_angle_rad / kDegree, 1) +
           " deg about several axes): the camera motions from the images are too uncertain or "
           "inconsistent";
  }
  std::string joined;
  for (const std::string& point : weak) joined += (joined.empty() ? "" : "; ") + point;
  return joined;
}

ComponentVerdicts DecideComponents(const DeterminationOptions& options,
                                   const RobotMotionSummary& summary, int segments,
                                   double scale_relative_sigma, calib::HandEyeEstimate* estimate) {
  ComponentVerdicts verdicts;
  const std::optional<Eigen::Matrix<double, 6, 6>>& covariance = estimate->covariance;
  if (covariance) {
    verdicts.rotation.sigma = BlockSigma(covariance->block<3, 3>(3, 3));
    if (estimate->IsTranslationUsable()) {
      verdicts.translation.sigma = BlockSigma(covariance->block<3, 3>(0, 0));
    }
  }
  if (estimate->scale) verdicts.scale.sigma = scale_relative_sigma;
  // lambda is the length of the reconstruction's unit: a negative one is a mirror solution (about
  // one rotation axis, (Rot(n, pi) X, -lambda) fits AX = XB as well as (X, lambda)), wrong in
  // the rotation too.
  const bool mirror = estimate->scale && !(*estimate->scale > 0.0);
  const bool scale_precise = estimate->scale && !mirror && verdicts.scale.sigma >= 0.0 &&
                             verdicts.scale.sigma <= options.max_scale_relative_sigma;
  // About one axis, the rotation about it is fixed by the translations alone (RR-3507 Table 3.1),
  // together with the scale: without one precise lambda, that rotation is not determined either.
  const bool single_axis = estimate->observability == calib::Observability::kTranslationUpToLine;

  // Rotation.
  ComponentVerdict& rotation = verdicts.rotation;
  if (!estimate->IsRotationUsable()) {
    rotation.reason = estimate->message;
  } else if (mirror) {
    rotation.reason = "the scale lambda comes out negative (" + Fixed(*estimate->scale, 4) +
                      "): a mirror solution (the reconstruction's unit is a positive length)";
  } else if (single_axis && !scale_precise) {
    rotation.reason =
        "every motion turns about one axis: the rotation about it is fixed only by the "
        "translations, with lambda (RR-3507 Table 3.1), and lambda is not determined";
  } else if (!covariance || !std::isfinite(rotation.sigma)) {
    rotation.reason = "no covariance could be computed: " + WeakestPoints(summary, segments, false);
  } else if (!(rotation.sigma >= 0.0 && rotation.sigma <= options.max_rotation_sigma_rad)) {
    rotation.reason = "its one-sigma bound " + Fixed(rotation.sigma / kDegree, 3) +
                      " deg is above " + Fixed(options.max_rotation_sigma_rad / kDegree, 3) +
                      " deg: " + WeakestPoints(summary, segments, false);
  } else {
    rotation.determined = true;
  }

  // Translation (it needs the rotation).
  ComponentVerdict& translation = verdicts.translation;
  if (!rotation.determined) {
    translation.reason = "the rotation is not determined";
  } else if (estimate->observability == calib::Observability::kTranslationUpToLine) {
    translation.reason = estimate->message;
  } else if (!estimate->IsTranslationUsable()) {
    translation.reason = WeakestPoints(summary, segments, true);
  } else if (!(translation.sigma >= 0.0 && translation.sigma <= options.max_translation_sigma_m)) {
    translation.reason = "its one-sigma bound " + Fixed(1e3 * translation.sigma, 2) +
                         " mm is above " + Fixed(1e3 * options.max_translation_sigma_m, 2) +
                         " mm: " + WeakestPoints(summary, segments, true);
  } else {
    translation.determined = true;
  }

  // The scale: one lambda for the whole sequence, or nothing to decide.
  ComponentVerdict& scale = verdicts.scale;
  if (!estimate->scales.empty() && !estimate->scale) {
    scale.reason = "one scale per motion (a broken chain, RR-3507 eq. 4.4): no single lambda";
  } else if (!rotation.determined) {
    scale.reason = "the rotation is not determined";
  } else if (!estimate->scale) {
    scale.reason = WeakestPoints(summary, segments, true);
  } else if (!scale_precise) {
    scale.reason =
        std::isfinite(scale.sigma) && scale.sigma >= 0.0
            ? "its one-sigma bound " + Fixed(100.0 * scale.sigma, 2) + " % is above " +
                  Fixed(100.0 * options.max_scale_relative_sigma, 2) +
                  " %: " + WeakestPoints(summary, segments, true)
            : "no sigma could be computed for it: " + WeakestPoints(summary, segments, true);
  } else {
    scale.determined = true;
  }

  // The estimate agrees with the verdicts.
  if (!rotation.determined) {
    if (estimate->IsRotationUsable()) estimate->observability = calib::Observability::kUnobservable;
    estimate->message = "the rotation is not determined: " + rotation.reason;
  } else if (!translation.determined && estimate->observability == calib::Observability::kFull) {
    estimate->observability = calib::Observability::kRotationOnly;
    estimate->eMc.translation().setZero();
    estimate->message = "the translation is not determined: " + translation.reason;
  } else if (!translation.determined &&
             estimate->observability == calib::Observability::kRotationOnly) {
    estimate->message = "the translation is not determined: " + translation.reason;
  }
  if (!scale.determined && estimate->scale) {
    estimate->scale.reset();
    if (estimate->message.empty()) estimate->message = "lambda is not determined: " + scale.reason;
  }
  return verdicts;
}

}  // namespace eyeloop::autocalib
