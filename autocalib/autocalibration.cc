#include "autocalib/autocalibration.h"

#include "autocalib/bundle_adjustment.h"
#include "calib/refinement.h"
#include "calib/station.h"
#include "core/input_error.h"
#include "core/pose.h"
#include "core/rotation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <set>

namespace eyeloop::autocalib {
namespace {

std::string PairName(const vision::FeatureSequence& sequence, int from, int to) {
  return sequence.image_names[from] + " -> " + sequence.image_names[to];
}

// eMc's covariance from the reconstruction's camera covariance: the maximum-likelihood
// estimate's sensitivity to each inlier camera pose, by central differences (noise weights
// held), through the bundle adjustment's 6n x 6n covariance. calib's own covariance treats the
// stations as independent, which the poses of one bundle adjustment are not: they share its
// errors, and its covariance says how.
std::optional<Eigen::Matrix<double, 6, 6>> PropagatedCovariance(
    const std::vector<Eigen::Isometry3d>& fMe, const SceneReconstruction& reconstruction,
    const calib::HandEyeEstimate& estimate) {
  if (reconstruction.camera_covariances.size() != 1 || !estimate.scale ||
      !estimate.IsTranslationUsable() || !estimate.noise_covariance) {  // not refined
    return std::nullopt;
  }
  const SceneReconstruction::CameraCovariance& cameras = reconstruction.camera_covariances[0];
  if (cameras.covariance.size() == 0) return std::nullopt;
  std::vector<calib::Station> stations;
  std::map<int, int> station_of_image;
  for (const int image : estimate.inliers) {
    station_of_image[image] = static_cast<int>(stations.size());
    stations.push_back({fMe[image], *reconstruction.cMw[image]});
  }
  calib::RefinementOptions refinement;
  refinement.estimate_scale = true;
  refinement.known_noise_covariance = estimate.noise_covariance;
  constexpr double kStep = 1e-5;  // rad, and units of the reconstruction (~0.1 m)
  const int blocks = static_cast<int>(cameras.images.size());
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(6, 6 * blocks);
  for (int block = 0; block < blocks; ++block) {
    const auto station = station_of_image.find(cameras.images[block]);
    if (station == station_of_image.end()) continue;  // an outlier: not in the estimate
    for (int d = 0; d < 6; ++d) {
      std::array<Eigen::Isometry3d, 2> eMc;
      for (int side = 0; side < 2; ++side) {
        Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
        delta[d] = side == 0 ? kStep : -kStep;
        std::vector<calib::Station> perturbed = stations;
        perturbed[station->second].cMo = PerturbPose(delta) * perturbed[station->second].cMo;
        const calib::RefinementResult refined =
            calib::RefineMaximumLikelihood(perturbed, estimate.eMc, *estimate.scale, refinement);
        if (!refined.converged) return std::nullopt;
        eMc[side] = refined.eMc;
      }
      jacobian.block<3, 1>(0, 6 * block + d) =
          (eMc[0].translation() - eMc[1].translation()) / (2.0 * kStep);
      jacobian.block<3, 1>(3, 6 * block + d) =
          eyeloop::RotationLog(eMc[0].linear() * eMc[1].linear().transpose()) / (2.0 * kStep);
    }
  }
  return Eigen::Matrix<double, 6, 6>(jacobian * cameras.covariance * jacobian.transpose());
}

// Calibrates with one common scale on the stations of the placed images.
void CalibrateCommonScale(const std::vector<Eigen::Isometry3d>& fMe,
                          const AutocalibrationOptions& options, AutocalibrationResult* result) {
  const SceneReconstruction& reconstruction = result->reconstruction;
  std::vector<calib::Station> stations;
  for (int i = 0; i < static_cast<int>(fMe.size()); ++i) {
    if (!reconstruction.cMw[i]) continue;
    calib::Station station;
    station.fMe = fMe[i];
    station.cMo = *reconstruction.cMw[i];  // the scene's frame w plays the target's part
    stations.push_back(station);
    result->images_used.push_back(i);
  }
  calib::PipelineOptions calibration = options.calibration;
  calibration.scale = calib::ScaleModel::kCommon;
  result->scale_model = calib::ScaleModel::kCommon;
  result->estimate = calib::Calibrate(stations, calibration);
  for (std::vector<int>* indices : {&result->estimate.inliers, &result->estimate.outliers}) {
    for (int& index : *indices) index = result->images_used[index];
  }
  if (const auto covariance = PropagatedCovariance(fMe, reconstruction, result->estimate)) {
    result->estimate.covariance = covariance;
  }
}

// The camera motion c_from M c_to of a pair read alone. A plane homography has two readings
// that its two images cannot tell apart (two_view_motion.h); the camera and the robot turn by
// the same angle (A X = X B makes R_A and R_B similar), so the reading whose angle is nearer
// the robot's is taken.
Eigen::Isometry3d PlaneSolutionLikeTheRobot(const TwoViewMotion& motion,
                                            const Eigen::Isometry3d& B) {
  const double robot_angle = eyeloop::RotationAngle(B.linear());
  const auto mismatch = [&](const Eigen::Isometry3d& A) {
    return std::abs(eyeloop::RotationAngle(A.linear()) - robot_angle);
  };
  Eigen::Isometry3d best = motion.c1Mc2;
  for (const PlaneSolution& alternative : motion.plane_alternatives) {
    if (mismatch(alternative.c1Mc2) < mismatch(best)) best = alternative.c1Mc2;
  }
  return best;
}

// Calibrates with one scale per motion: inside a segment from its poses, across a break from
// the pair's own two-view motion.
void CalibratePerMotion(const std::vector<Eigen::Isometry3d>& fMe, const vision::FeatureSequence& sequence,
                        AutocalibrationResult* result) {
  const SceneReconstruction& reconstruction = result->reconstruction;
  std::vector<calib::Motion> motions;
  std::set<int> used;
  for (const PairReport& pair : reconstruction.pairs) {
    calib::Motion motion;
    motion.from = pair.from;
    motion.to = pair.to;
    motion.B = fMe[pair.from].inverse() * fMe[pair.to];
    if (pair.chained) {
      // A = c_from M c_to = c_from M w * w M c_to (calib/station.h).
      motion.A = *reconstruction.cMw[pair.from] * reconstruction.cMw[pair.to]->inverse();
    } else if (pair.motion.model == TwoViewModel::kEssential ||
               pair.motion.model == TwoViewModel::kHomographyPlane) {
      motion.A = PlaneSolutionLikeTheRobot(pair.motion, motion.B);
    } else if (pair.motion.model == TwoViewModel::kHomographyRotation) {
      result->notes += "motion " + PairName(sequence, pair.from, pair.to) +
                       " left out (a pure rotation): no translation to scale; ";
      continue;
    } else {
      result->notes += "motion " + PairName(sequence, pair.from, pair.to) +
                       " left out: " + pair.motion.reason + "; ";
      continue;
    }
    motions.push_back(motion);
    result->scaled_motions.emplace_back(pair.from, pair.to);
    used.insert(pair.from);
    used.insert(pair.to);
  }
  result->images_used.assign(used.begin(), used.end());
  result->scale_model = calib::ScaleModel::kPerMotion;
  calib::LinearOptions linear;
  linear.scale = calib::ScaleModel::kPerMotion;
  if (motions.empty()) {
    result->estimate = calib::HandEyeEstimate{};
    result->estimate.method = "eyeloop-autocalibration";
    result->estimate.message = "no image pair gives a motion with a visible translation";
    result->estimate.scale_observable = false;
    return;
  }
  result->estimate = calib::SolveLinear(motions, linear);
  result->estimate.inliers = result->images_used;
}

}  // namespace

AutocalibrationResult AutocalibrateFromFeatures(const std::vector<Eigen::Isometry3d>& fMe,
                                                const vision::FeatureSequence& sequence,
                                                const AutocalibrationOptions& options) {
  if (fMe.size() != sequence.normalized.size()) {
    throw InputError("autocalibration: " + std::to_string(sequence.normalized.size()) +
                     " images but " + std::to_string(fMe.size()) + " robot poses");
  }
  for (size_t i = 0; i < fMe.size(); ++i) {
    eyeloop::ValidatePose(fMe[i], "robot pose " + std::to_string(i) + " fMe");
  }
  AutocalibrationResult result;
  result.reconstruction = ReconstructSequence(sequence, options.reconstruction);
  const SceneReconstruction& reconstruction = result.reconstruction;
  for (size_t i = 0; i < fMe.size(); ++i) {
    if (!reconstruction.cMw[i]) {
      result.notes += sequence.image_names[i] + " " + reconstruction.images[i].how + "; ";
    }
  }
  if (reconstruction.segment_count == 1) {
    CalibrateCommonScale(fMe, options, &result);
  } else {
    if (reconstruction.segment_count > 1) {
      result.notes += "the chain breaks into " + std::to_string(reconstruction.segment_count) +
                      " segments: one scale per motion (RR-3507 eq. 4.4); ";
    }
    CalibratePerMotion(fMe, sequence, &result);
  }
  result.estimate.method = "eyeloop-autocalibration";
  if (!result.notes.empty()) result.notes.resize(result.notes.size() - 2);  // the last "; "
  return result;
}

AutocalibrationResult Autocalibrate(const std::vector<Eigen::Isometry3d>& fMe,
                                    const std::vector<vision::GrayImage>& images,
                                    const vision::CameraIntrinsics& intrinsics,
                                    const AutocalibrationOptions& options) {
  if (fMe.size() != images.size()) {
    throw InputError("autocalibration: " + std::to_string(images.size()) + " images but " +
                     std::to_string(fMe.size()) + " robot poses: one image per robot pose");
  }
  vision::ValidateIntrinsics(intrinsics, "autocalibration: intrinsics");
  vision::FeatureSequence sequence;
  std::vector<ImageFeatures> features;
  std::vector<int> keypoints;
  for (const vision::GrayImage& image : images) {
    vision::ValidateGrayImage(image);
    vision::CheckImageSize(intrinsics, image.width, image.height, image.name);
    features.push_back(DetectFeatures(image, options.features));
    keypoints.push_back(features.back().size());
    if (features.back().size() < options.min_keypoints) {
      throw InputError(image.name + ": " + std::to_string(features.back().size()) +
                       " SIFT keypoints, fewer than the " + std::to_string(options.min_keypoints) +
                       " needed to place it (is the image textured, in focus, well exposed?)");
    }
    sequence.image_names.push_back(image.name);
    std::vector<Eigen::Vector2d> normalized;
    for (const Eigen::Vector2d& pixel : features.back().pixels) {
      normalized.push_back(vision::PixelToNormalized(intrinsics, pixel));
    }
    sequence.normalized.push_back(std::move(normalized));
  }
  for (size_t i = 0; i + 1 < features.size(); ++i) {
    sequence.matches.push_back(MatchFeatures(features[i], features[i + 1], options.features));
  }
  AutocalibrationOptions with_focal = options;
  with_focal.reconstruction.two_view.focal_px = intrinsics.px;
  AutocalibrationResult result = AutocalibrateFromFeatures(fMe, sequence, with_focal);
  result.keypoints = std::move(keypoints);
  return result;
}

}  // namespace eyeloop::autocalib
