#include "autocalib/autocalibration.h"

#include "autocalib/bundle_adjustment.h"
#include "autocalib/motion_gate.h"
#include "autocalib/posterior_variance.h"
#include "calib/linear_system.h"
#include "calib/refinement.h"
#include "calib/station.h"
#include "core/input_error.h"
#include "core/pose.h"
#include "core/rotation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>

namespace eyeloop::autocalib {
namespace {

std::string PairName(const vision::FeatureSequence& sequence, int from, int to) {
  return sequence.image_names[from] + " -> " + sequence.image_names[to];
}

// The covariance of (eMc, lambda) from the reconstruction's camera covariance: the
// maximum-likelihood estimate's sensitivity to each inlier camera pose, by central differences
// (noise weights held), through the bundle adjustment's 6n x 6n covariance. calib's own covariance
// treats the stations as independent, which the poses of one bundle adjustment are not: they share
// its errors, and its covariance says how.
std::optional<Eigen::Matrix<double, 7, 7>> PropagatedCovariance(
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
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(7, 6 * blocks);
  for (int block = 0; block < blocks; ++block) {
    const auto station = station_of_image.find(cameras.images[block]);
    if (station == station_of_image.end()) continue;  // an outlier: not in the estimate
    for (int d = 0; d < 6; ++d) {
      std::array<Eigen::Isometry3d, 2> eMc;
      std::array<double, 2> scale{};
      for (int side = 0; side < 2; ++side) {
        Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
        delta[d] = side == 0 ? kStep : -kStep;
        std::vector<calib::Station> perturbed = stations;
        perturbed[station->second].cMo = PerturbPose(delta) * perturbed[station->second].cMo;
        const calib::RefinementResult refined =
            calib::RefineMaximumLikelihood(perturbed, estimate.eMc, *estimate.scale, refinement);
        if (!refined.converged) return std::nullopt;
        eMc[side] = refined.eMc;
        scale[side] = refined.scale;
      }
      jacobian.block<3, 1>(0, 6 * block + d) =
          (eMc[0].translation() - eMc[1].translation()) / (2.0 * kStep);
      jacobian.block<3, 1>(3, 6 * block + d) =
          eyeloop::RotationLog(eMc[0].linear() * eMc[1].linear().transpose()) / (2.0 * kStep);
      jacobian(6, 6 * block + d) = (scale[0] - scale[1]) / (2.0 * kStep);
    }
  }
  return Eigen::Matrix<double, 7, 7>(jacobian * cameras.covariance * jacobian.transpose());
}

// The first-order covariance of RR-3507's linear solution on `motions` (linear_system.h), from
// the motions' own residuals: what they support, whatever the reconstruction claims. Its
// translation block is zero where the translation is not determined.
calib::LinearUncertainty LinearUncertaintyOf(const std::vector<calib::Motion>& motions,
                                             calib::ScaleModel scale) {
  calib::LinearOptions linear;
  linear.scale = scale;
  calib::LinearSystem system;
  calib::AddMotions(motions, &system);
  const calib::LinearSolution solution =
      calib::SolveLinearSystem(system, calib::RotationNoiseFromInvariants(motions), linear);
  return calib::UncertaintyOfLinearSolution(system, solution, linear);
}

// The robot's motion from image `from` to image `to` (B only): what the verdict's reasons look at.
calib::Motion RobotMotion(const std::vector<Eigen::Isometry3d>& fMe, int from, int to) {
  calib::Motion motion;
  motion.from = from;
  motion.to = to;
  motion.B = fMe[from].inverse() * fMe[to];
  return motion;
}

// The images of the segment whose camera motions to both neighbours (the one neighbour, at an
// end) turn by other angles than the robot's (motion_gate.h): misplaced, left out and said so in
// rejected_motions. A lone motion that breaks it while both its images agree with their other
// neighbours cannot be pinned on either: it is said so in the notes, and the a posteriori
// variance factor weighs it.
std::set<int> ImagesBreakingTheAngleInvariant(const std::vector<Eigen::Isometry3d>& fMe,
                                              const vision::FeatureSequence& sequence,
                                              AutocalibrationResult* result) {
  const SceneReconstruction& reconstruction = result->reconstruction;
  std::set<int> misplaced;
  if (reconstruction.camera_covariances.size() != 1) return misplaced;
  const SceneReconstruction::CameraCovariance& cameras = reconstruction.camera_covariances[0];
  if (cameras.covariance.size() == 0) return misplaced;
  std::vector<std::pair<int, int>> order;  // (image, block), in the sequence's order
  for (int block = 0; block < static_cast<int>(cameras.images.size()); ++block) {
    order.emplace_back(cameras.images[block], block);
  }
  std::sort(order.begin(), order.end());
  const int n = static_cast<int>(order.size());
  std::vector<std::optional<std::string>> broken(static_cast<size_t>(std::max(0, n - 1)));
  for (int k = 0; k + 1 < n; ++k) {
    const auto [i, a] = order[k];
    const auto [j, b] = order[k + 1];
    calib::Motion motion;
    motion.A = *reconstruction.cMw[i] * reconstruction.cMw[j]->inverse();
    motion.B = fMe[i].inverse() * fMe[j];
    broken[k] = RotationAngleMismatch(motion, ChainedAngleSigma(cameras, a, b, motion.A));
  }
  const auto is_broken = [&](int k) { return k >= 0 && k + 1 < n && broken[k].has_value(); };
  for (int k = 1; k + 1 < n; ++k) {
    if (is_broken(k - 1) && is_broken(k)) misplaced.insert(order[k].first);
  }
  // An end image has one neighbour: its one motion breaking the invariant is pinned on it when
  // the neighbour's other motion keeps it (with 2 images nothing can be pinned).
  if (n >= 3 && is_broken(0) && !is_broken(1)) misplaced.insert(order[0].first);
  if (n >= 3 && is_broken(n - 2) && !is_broken(n - 3)) misplaced.insert(order[n - 1].first);
  const auto why_left_out = [&](int image) {
    const bool end = image == order.front().first || image == order.back().first;
    return "image " + sequence.image_names[image] + " left out (" +
           (end ? "its motion to its one neighbour breaks it, the neighbour's other motion keeps it"
                : "its motions to both neighbours break it") +
           ")";
  };
  for (int k = 0; k + 1 < n; ++k) {
    if (!is_broken(k)) continue;
    const int i = order[k].first, j = order[k + 1].first;
    const std::string motion = PairName(sequence, i, j) + ": " + *broken[k];
    if (misplaced.count(i) || misplaced.count(j)) {
      std::string left_out;
      for (const int image : {i, j}) {
        if (misplaced.count(image)) left_out += "; " + why_left_out(image);
      }
      result->rejected_motions.push_back(motion + left_out);
    } else {
      result->notes += "motion " + motion +
                       " (kept: its images agree with their other "
                       "neighbours); ";
    }
  }
  return misplaced;
}

// Calibrates with one common scale on the stations of the placed images (less the misplaced
// ones); eMc's covariance from the bundle adjustment's, times the a posteriori variance factor
// when the hand-eye residuals exceed what it predicts (posterior_variance.h), or else the linear
// solution's from the residuals. Returns lambda's relative sigma (infinity when unknown).
double CalibrateCommonScale(const std::vector<Eigen::Isometry3d>& fMe,
                            const vision::FeatureSequence& sequence,
                            const AutocalibrationOptions& options, AutocalibrationResult* result) {
  const SceneReconstruction& reconstruction = result->reconstruction;
  const std::set<int> misplaced = ImagesBreakingTheAngleInvariant(fMe, sequence, result);
  std::vector<calib::Station> stations;
  for (int i = 0; i < static_cast<int>(fMe.size()); ++i) {
    if (!reconstruction.cMw[i] || misplaced.count(i)) continue;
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
  calib::HandEyeEstimate& estimate = result->estimate;
  if (!estimate.IsRotationUsable()) return std::numeric_limits<double>::infinity();
  if (auto covariance = PropagatedCovariance(fMe, reconstruction, estimate)) {
    if (const auto posterior =
            HandEyePosteriorVariance(fMe, reconstruction.cMw, reconstruction.camera_covariances[0],
                                     estimate.inliers, estimate.eMc, *estimate.scale);
        posterior && posterior->factor > 1.0) {
      *covariance *= posterior->factor;
      result->notes += "the hand-eye residuals of " + std::to_string(posterior->motions) +
                       " motions are " + std::to_string(std::sqrt(posterior->factor)) +
                       " times what the reconstruction's covariance predicts: the covariance "
                       "is scaled by it; ";
    }
    estimate.covariance = covariance->topLeftCorner<6, 6>();
    return std::sqrt(std::max(0.0, (*covariance)(6, 6))) / std::abs(*estimate.scale);
  }
  std::vector<calib::Station> inliers;
  for (const int image : estimate.inliers)
    inliers.push_back({fMe[image], *reconstruction.cMw[image]});
  const calib::LinearUncertainty linear =
      LinearUncertaintyOf(calib::MotionsFromStations(inliers, calib::PairSelection::kConsecutive),
                          calib::ScaleModel::kCommon);
  if (std::isfinite(linear.rotation_sigma_rad)) estimate.covariance = linear.covariance;
  return estimate.scale ? linear.scale_sigma / std::abs(*estimate.scale)
                        : std::numeric_limits<double>::infinity();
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

// The sigma of the rotation angle of a pair's motion (motion_gate.h): from its segment's
// covariance when the pair is chained, else from its two-view inliers.
double PairAngleSigma(const SceneReconstruction& reconstruction, const PairReport& pair,
                      const Eigen::Isometry3d& A, const TwoViewOptions& two_view) {
  const int segment = reconstruction.images[pair.from].segment;
  if (pair.chained && segment >= 0 &&
      segment < static_cast<int>(reconstruction.camera_covariances.size())) {
    const SceneReconstruction::CameraCovariance& cameras =
        reconstruction.camera_covariances[segment];
    const auto block = [&](int image) {
      const auto found = std::find(cameras.images.begin(), cameras.images.end(), image);
      return found == cameras.images.end() ? -1 : static_cast<int>(found - cameras.images.begin());
    };
    const int a = block(pair.from), b = block(pair.to);
    if (cameras.covariance.size() > 0 && a >= 0 && b >= 0) {
      return ChainedAngleSigma(cameras, a, b, A);
    }
  }
  return TwoViewAngleSigma(static_cast<int>(pair.motion.inliers.size()), two_view.noise_sigma_px,
                           two_view.focal_px);
}

// Calibrates with one scale per motion: inside a segment from its poses, across a break from
// the pair's own two-view motion. Each motion is checked against the robot's first
// (motion_gate.h: its angle), and one whose scale comes out negative (its translation the wrong
// way round) or whose screw pitch at that scale is not the robot's is left out and the rest
// solved again. eMc's covariance is the linear solution's, from the motions' residuals.
void CalibratePerMotion(const std::vector<Eigen::Isometry3d>& fMe,
                        const vision::FeatureSequence& sequence,
                        const AutocalibrationOptions& options, AutocalibrationResult* result) {
  const SceneReconstruction& reconstruction = result->reconstruction;
  struct Candidate {
    calib::Motion motion;
    double angle_sigma_rad = 0.0;  // of the camera's rotation angle (motion_gate.h)
  };
  std::vector<Candidate> candidates;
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
    const double sigma =
        PairAngleSigma(reconstruction, pair, motion.A, options.reconstruction.two_view);
    if (const auto why = RotationAngleMismatch(motion, sigma)) {
      result->rejected_motions.push_back(PairName(sequence, pair.from, pair.to) + ": " + *why);
      continue;
    }
    candidates.push_back({motion, sigma});
  }
  result->scale_model = calib::ScaleModel::kPerMotion;
  calib::LinearOptions linear;
  linear.scale = calib::ScaleModel::kPerMotion;
  // Until no motion is left out (each round leaves fewer), so that the estimate, its scales and
  // its covariance are those of the motions kept.
  const auto motions_of = [&candidates] {
    std::vector<calib::Motion> motions;
    for (const Candidate& candidate : candidates) motions.push_back(candidate.motion);
    return motions;
  };
  while (!candidates.empty()) {
    result->estimate = calib::SolveLinear(motions_of(), linear);
    const std::vector<double>& scales = result->estimate.scales;
    if (scales.size() != candidates.size()) break;
    std::vector<Candidate> kept;
    for (size_t k = 0; k < candidates.size(); ++k) {
      const calib::Motion& motion = candidates[k].motion;
      const std::optional<std::string> why =
          scales[k] > 0.0
              ? ScrewPitchMismatch(motion, scales[k], candidates[k].angle_sigma_rad)
              : "its scale comes out negative (" + std::to_string(scales[k]) +
                    "): the camera's translation points against the robot's (a wrong two-view "
                    "motion)";
      if (why) {
        result->rejected_motions.push_back(PairName(sequence, motion.from, motion.to) + ": " +
                                           *why);
      } else {
        kept.push_back(candidates[k]);
      }
    }
    if (kept.size() == candidates.size()) break;
    candidates = std::move(kept);
  }
  const std::vector<calib::Motion> motions = motions_of();
  if (motions.empty()) {
    result->estimate = calib::HandEyeEstimate{};
    result->estimate.method = "eyeloop-autocalibration";
    result->estimate.message =
        "no image pair gives a motion with a visible translation that "
        "agrees with the robot's";
    result->estimate.scale_observable = false;
    return;
  }
  std::set<int> used;
  for (const calib::Motion& motion : motions) {
    result->scaled_motions.emplace_back(motion.from, motion.to);
    used.insert(motion.from);
    used.insert(motion.to);
  }
  result->images_used.assign(used.begin(), used.end());
  result->estimate.inliers = result->images_used;
  if (result->estimate.IsRotationUsable()) {
    // A direction the linear solution could not determine is left zero in its covariance: no
    // bound (determination.h).
    const calib::LinearUncertainty linear =
        LinearUncertaintyOf(motions, calib::ScaleModel::kPerMotion);
    if (std::isfinite(linear.rotation_sigma_rad)) result->estimate.covariance = linear.covariance;
  }
}

// The principal point's uncertainty (AutocalibrationOptions) in eMc's rotation covariance:
// a turn of the camera frame by delta (camera axes x, y) is R_ec delta in the end-effector frame.
void AddPrincipalPointUncertainty(double sigma_px, double focal_px,
                                  calib::HandEyeEstimate* estimate) {
  const double s = sigma_px / focal_px;
  const Eigen::Matrix3d& eRc = estimate->eMc.linear();
  const Eigen::Matrix3d camera = Eigen::Vector3d(s * s, s * s, 0.0).asDiagonal();
  estimate->covariance->block<3, 3>(3, 3) += eRc * camera * eRc.transpose();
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
  if (!(options.principal_point_sigma_px >= 0.0 && options.principal_point_sigma_px <= 1e4)) {
    throw InputError("autocalibration: the principal point's sigma must be in [0, 1e4] px");
  }
  const DeterminationOptions& bounds = options.determination;
  if (!(bounds.max_rotation_sigma_rad > 0.0) || !(bounds.max_translation_sigma_m > 0.0) ||
      !(bounds.max_scale_relative_sigma > 0.0)) {
    throw InputError("autocalibration: the determination bounds must be positive numbers");
  }
  AutocalibrationResult result;
  result.reconstruction = ReconstructSequence(sequence, options.reconstruction);
  const SceneReconstruction& reconstruction = result.reconstruction;
  for (size_t i = 0; i < fMe.size(); ++i) {
    if (!reconstruction.cMw[i]) {
      result.notes += sequence.image_names[i] + " " + reconstruction.images[i].how + "; ";
    }
  }
  double scale_relative_sigma = std::numeric_limits<double>::infinity();
  std::vector<calib::Motion> robot_motions;
  if (reconstruction.segment_count == 1) {
    scale_relative_sigma = CalibrateCommonScale(fMe, sequence, options, &result);
    const std::vector<int>& used = result.estimate.inliers;
    for (size_t k = 0; k + 1 < used.size(); ++k) {
      robot_motions.push_back(RobotMotion(fMe, used[k], used[k + 1]));
    }
  } else {
    if (reconstruction.segment_count > 1) {
      result.notes += "the chain breaks into " + std::to_string(reconstruction.segment_count) +
                      " segments: one scale per motion (RR-3507 eq. 4.4); ";
    }
    CalibratePerMotion(fMe, sequence, options, &result);
    for (const auto& [from, to] : result.scaled_motions) {
      robot_motions.push_back(RobotMotion(fMe, from, to));
    }
  }
  if (result.estimate.covariance) {
    AddPrincipalPointUncertainty(options.principal_point_sigma_px,
                                 options.reconstruction.two_view.focal_px, &result.estimate);
  }
  const ComponentVerdicts verdicts =
      DecideComponents(options.determination, SummarizeRobotMotions(robot_motions),
                       reconstruction.segment_count, scale_relative_sigma, &result.estimate);
  result.rotation = verdicts.rotation;
  result.translation = verdicts.translation;
  result.scale = verdicts.scale;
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
  const long image_count = static_cast<long>(images.size());
  for (const vision::GrayImage& image : images) {
    if (options.progress)
      options.progress("features", static_cast<long>(features.size()), image_count);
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
    if (options.progress) options.progress("matching", static_cast<long>(i), image_count - 1);
    sequence.matches.push_back(MatchFeatures(features[i], features[i + 1], options.features));
  }
  AutocalibrationOptions with_focal = options;
  if (options.progress && !with_focal.reconstruction.progress) {
    with_focal.reconstruction.progress = options.progress;
  }
  with_focal.reconstruction.two_view.focal_px = intrinsics.px;
  AutocalibrationResult result = AutocalibrateFromFeatures(fMe, sequence, with_focal);
  result.keypoints = std::move(keypoints);
  return result;
}

}  // namespace eyeloop::autocalib
