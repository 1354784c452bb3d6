#include "autocalib/sequence_reconstruction.h"

#include "core/input_error.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

namespace eyeloop::autocalib {
namespace {

// A scene point seen in several images: (image, keypoint) pairs, one per image.
using Track = std::vector<std::pair<int, int>>;

struct Tracks {
  std::vector<Track> tracks;
  std::vector<std::vector<int>> track_of;  // [image][keypoint] -> track, -1 for none
};

int FindRoot(std::vector<int>& parent, int node) {
  while (parent[node] != node) {
    parent[node] = parent[parent[node]];
    node = parent[node];
  }
  return node;
}

// Links the matches that agree with each pair's motion into tracks.
Tracks BuildTracks(const vision::FeatureSequence& sequence, const std::vector<PairReport>& pairs) {
  const int images = static_cast<int>(sequence.normalized.size());
  std::vector<int> offset(images + 1, 0);
  for (int i = 0; i < images; ++i) {
    offset[i + 1] = offset[i] + static_cast<int>(sequence.normalized[i].size());
  }
  std::vector<int> parent(offset.back());
  std::iota(parent.begin(), parent.end(), 0);
  for (const PairReport& pair : pairs) {
    for (int inlier : pair.motion.inliers) {
      const vision::FeatureMatch& match = sequence.matches[pair.from][inlier];
      const int a = FindRoot(parent, offset[pair.from] + match.first);
      const int b = FindRoot(parent, offset[pair.to] + match.second);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::map<int, Track> by_root;  // singletons too; dropped below
  for (int i = 0; i < images; ++i) {
    for (int k = 0; k < offset[i + 1] - offset[i]; ++k) {
      by_root[FindRoot(parent, offset[i] + k)].emplace_back(i, k);
    }
  }
  Tracks result;
  result.track_of.resize(images);
  for (int i = 0; i < images; ++i) result.track_of[i].assign(sequence.normalized[i].size(), -1);
  for (auto& [root, track] : by_root) {
    if (track.size() < 2) continue;
    std::set<int> seen;
    bool distinct = true;
    for (const auto& [image, keypoint] : track) distinct = distinct && seen.insert(image).second;
    if (!distinct) continue;  // two keypoints of one image: some match is wrong
    for (const auto& [image, keypoint] : track) {
      result.track_of[image][keypoint] = static_cast<int>(result.tracks.size());
    }
    result.tracks.push_back(std::move(track));
  }
  return result;
}

bool HasTranslation(const TwoViewMotion& motion) {
  return motion.model == TwoViewModel::kEssential || motion.model == TwoViewModel::kHomographyPlane;
}

// One segment under construction: its images (the first is w, the second sets the unit) and
// its points, each the reconstruction of one track.
struct Segment {
  int id = 0;
  std::vector<int> images;
  std::map<int, int> point_of_track;
  std::vector<Eigen::Vector3d> points;
  std::vector<int> point_track;
  double rms_px = 0.0;
  int observation_count = 0;
};

class Reconstructor {
 public:
  Reconstructor(const vision::FeatureSequence& sequence, const ReconstructionOptions& options,
                SceneReconstruction* result)
      : sequence_(sequence), options_(options), result_(*result) {}

  void Run() {
    const int images = static_cast<int>(sequence_.normalized.size());
    result_.cMw.assign(images, std::nullopt);
    result_.images.assign(images, ImageReport{});
    for (int i = 0; i + 1 < images; ++i) {
      if (options_.progress) options_.progress("two-view motions", i, images - 1);
      result_.pairs.push_back(EstimatePair(i));
    }
    tracks_ = BuildTracks(sequence_, result_.pairs);
    dropped_.resize(images);

    for (int start = BestStart(); start >= 0; start = BestStart()) {
      Segment segment;
      segment.id = result_.segment_count++;
      result_.segment_origin.push_back(start);
      StartSegment(start, &segment);
      for (int k = start + 2; k < images && !result_.cMw[k] && AddImage(k, &segment); ++k) {
      }
      for (int k = start - 1; k >= 0 && !result_.cMw[k] && AddImage(k, &segment); --k) {
      }
      Adjust(&segment, /*covariance=*/true);
      Finish(segment);
    }
    for (int i = 0; i < images; ++i) {
      if (result_.images[i].how.empty()) {
        result_.images[i].how = "not placed: no pair with a visible translation around it";
      }
    }
    for (PairReport& pair : result_.pairs) {
      pair.chained = result_.images[pair.from].segment >= 0 &&
                     result_.images[pair.from].segment == result_.images[pair.to].segment;
    }
    double squares = 0.0;
    int observations = 0;
    for (const auto& [rms, count] : segment_rms_) {
      squares += rms * rms * count;
      observations += count;
    }
    result_.rms_px = observations > 0 ? std::sqrt(squares / observations) : 0.0;
  }

 private:
  // The pair of unplaced images whose motion shows its translation best (the largest
  // rotation-compensated parallax): the best-conditioned start for a segment, since a small
  // baseline leaves the first two cameras' relative rotation and translation entangled (the
  // bas-relief ambiguity) and the whole segment inherits that error. -1 when there is none.
  int BestStart() const {
    int best = -1;
    for (int start = 0; start < static_cast<int>(result_.pairs.size()); ++start) {
      const TwoViewMotion& motion = result_.pairs[start].motion;
      if (result_.cMw[start] || result_.cMw[start + 1] || !HasTranslation(motion)) continue;
      if (best < 0 || motion.median_parallax_px > result_.pairs[best].motion.median_parallax_px) {
        best = start;
      }
    }
    return best;
  }

  PairReport EstimatePair(int i) {
    PairReport pair;
    pair.from = i;
    pair.to = i + 1;
    const std::vector<vision::FeatureMatch>& matches = sequence_.matches[i];
    pair.matches = static_cast<int>(matches.size());
    std::vector<Eigen::Vector2d> x1, x2;
    for (const vision::FeatureMatch& match : matches) {
      x1.push_back(sequence_.normalized[i][match.first]);
      x2.push_back(sequence_.normalized[i + 1][match.second]);
    }
    TwoViewOptions two_view = options_.two_view;
    two_view.seed = options_.two_view.seed + static_cast<std::uint32_t>(i);
    pair.motion = EstimateTwoViewMotion(x1, x2, two_view);
    return pair;
  }

  void Place(int image, const Eigen::Isometry3d& cMw, const Segment& segment,
             const std::string& how) {
    result_.cMw[image] = cMw;
    result_.images[image].segment = segment.id;
    result_.images[image].how = how;
  }

  void StartSegment(int start, Segment* segment) {
    const PairReport& pair = result_.pairs[start];
    segment->images = {start, start + 1};
    Place(start, Eigen::Isometry3d::Identity(), *segment,
          "first camera of segment " + std::to_string(segment->id));
    Place(start + 1, pair.motion.c1Mc2.inverse(), *segment,
          std::string("pair ") + std::to_string(start) + "-" + std::to_string(start + 1) + " " +
              TwoViewModelName(pair.motion.model) + " motion (sets the segment's unit length)");
    TriangulateNewPoints(segment);
    Adjust(segment);
  }

  // Places image k by PnP on the segment's points; false (and the reason) when it cannot.
  bool AddImage(int k, Segment* segment) {
    if (options_.progress) {
      const long placed = std::count_if(result_.cMw.begin(), result_.cMw.end(),
                                        [](const auto& pose) { return pose.has_value(); });
      options_.progress("placement", placed, static_cast<long>(result_.cMw.size()));
    }
    std::vector<cv::Point3d> object_points;
    std::vector<cv::Point2d> image_points;
    for (int keypoint = 0; keypoint < static_cast<int>(tracks_.track_of[k].size()); ++keypoint) {
      const int track = tracks_.track_of[k][keypoint];
      if (track < 0) continue;
      const auto point = segment->point_of_track.find(track);
      if (point == segment->point_of_track.end()) continue;
      const Eigen::Vector3d& w_p = segment->points[point->second];
      const Eigen::Vector2d& xy = sequence_.normalized[k][keypoint];
      object_points.emplace_back(w_p.x(), w_p.y(), w_p.z());
      image_points.emplace_back(xy.x(), xy.y());
    }
    const int needed = options_.min_pnp_inliers;
    if (static_cast<int>(object_points.size()) < needed) {
      result_.images[k].how = "not placed in segment " + std::to_string(segment->id) + ": sees " +
                              std::to_string(object_points.size()) + " of its points, fewer than " +
                              std::to_string(needed);
      return false;
    }
    const cv::Matx33d identity = cv::Matx33d::eye();
    cv::Mat rvec, tvec;
    std::vector<int> inliers;
    cv::setRNGSeed(
        static_cast<int>((options_.two_view.seed + static_cast<std::uint32_t>(k)) & 0x7fffffffu));
    const bool found = cv::solvePnPRansac(
        object_points, image_points, identity, cv::noArray(), rvec, tvec, false, 1000,
        options_.pnp_threshold_px / options_.two_view.focal_px, 0.9999, inliers, cv::SOLVEPNP_AP3P);
    if (!found || static_cast<int>(inliers.size()) < needed) {
      result_.images[k].how = "not placed in segment " + std::to_string(segment->id) + ": PnP on " +
                              std::to_string(object_points.size()) + " points found " +
                              std::to_string(inliers.size()) + " agreeing, fewer than " +
                              std::to_string(needed);
      return false;
    }
    std::vector<cv::Point3d> inlier_objects;
    std::vector<cv::Point2d> inlier_images;
    for (int index : inliers) {
      inlier_objects.push_back(object_points[index]);
      inlier_images.push_back(image_points[index]);
    }
    cv::solvePnPRefineLM(inlier_objects, inlier_images, identity, cv::noArray(), rvec, tvec);
    cv::Matx33d rotation;
    cv::Rodrigues(rvec, rotation);
    Eigen::Matrix3d cRw;
    cv::cv2eigen(rotation, cRw);
    Eigen::Isometry3d cMw = Eigen::Isometry3d::Identity();
    cMw.linear() = cRw;
    cMw.translation() = Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    segment->images.push_back(k);
    Place(k, cMw, *segment,
          "PnP on " + std::to_string(inliers.size()) + " of " +
              std::to_string(object_points.size()) + " points of segment " +
              std::to_string(segment->id));
    TriangulateNewPoints(segment);
    Adjust(segment);
    return true;
  }

  // Triangulates the tracks seen at least twice in the segment's images and not yet in it.
  void TriangulateNewPoints(Segment* segment) {
    std::set<int> in_segment(segment->images.begin(), segment->images.end());
    for (int track = 0; track < static_cast<int>(tracks_.tracks.size()); ++track) {
      if (segment->point_of_track.count(track)) continue;
      std::vector<Eigen::Isometry3d> poses;
      std::vector<Eigen::Vector2d> observations;
      for (const auto& [image, keypoint] : tracks_.tracks[track]) {
        if (!in_segment.count(image) || dropped_[image].count(keypoint)) continue;
        poses.push_back(*result_.cMw[image]);
        observations.push_back(sequence_.normalized[image][keypoint]);
      }
      if (poses.size() < 2) continue;
      const TriangulatedPoint point = TriangulatePoint(poses, observations, options_.triangulation);
      if (!point.IsUsable()) continue;
      segment->point_of_track[track] = static_cast<int>(segment->points.size());
      segment->points.push_back(point.w_p);
      segment->point_track.push_back(track);
    }
  }

  // Bundle adjusts the segment, dropping the observations that stay far out.
  // With `covariance`, also records the segment's camera covariance (the final adjustment).
  void Adjust(Segment* segment, bool covariance = false) {
    BundleAdjustmentProblem problem;
    std::map<int, int> camera_of_image;
    for (int image : segment->images) {
      camera_of_image[image] = static_cast<int>(problem.cMw.size());
      problem.cMw.push_back(*result_.cMw[image]);
    }
    problem.w_p = segment->points;
    std::vector<std::pair<int, int>> observed;  // (image, keypoint) of each observation
    for (int point = 0; point < static_cast<int>(segment->points.size()); ++point) {
      for (const auto& [image, keypoint] : tracks_.tracks[segment->point_track[point]]) {
        const auto camera = camera_of_image.find(image);
        if (camera == camera_of_image.end() || dropped_[image].count(keypoint)) continue;
        problem.observations.push_back(
            {camera->second, point, sequence_.normalized[image][keypoint]});
        observed.emplace_back(image, keypoint);
      }
    }
    BundleAdjustmentOptions bundle = options_.bundle;
    if (options_.progress && !bundle.progress) bundle.progress = options_.progress;
    bundle.focal_px = options_.two_view.focal_px;
    bundle.scale_camera = 1;
    bundle.compute_covariance = covariance;
    const BundleAdjustmentResult adjusted =
        BundleAdjustRejectingOutliers(problem, options_.max_residual_px, bundle);
    if (covariance) {
      SceneReconstruction::CameraCovariance& recorded = result_.camera_covariances.emplace_back();
      if (adjusted.IsSolutionUsable() && adjusted.HasCovariance()) {
        recorded.images = segment->images;
        // The adjustment scales its covariance by the noise its residuals show; below the
        // keypoint noise the caller declared (two_view.noise_sigma_px) that is not trusted:
        // feature positions in real (and rendered) images have errors that are not
        // independent, which the residuals under-report.
        const double declared = options_.two_view.noise_sigma_px;
        const double seen = adjusted.noise_sigma_px;
        const double inflation = seen > 0.0 && seen < declared ? std::pow(declared / seen, 2) : 1.0;
        recorded.covariance = inflation * adjusted.camera_covariance;
      }
    }
    if (!adjusted.IsSolutionUsable()) return;
    for (const auto& [image, camera] : camera_of_image) result_.cMw[image] = adjusted.cMw[camera];
    segment->points = adjusted.w_p;
    const std::set<int> excluded(adjusted.excluded_observations.begin(),
                                 adjusted.excluded_observations.end());
    for (int index : excluded) dropped_[observed[index].first].insert(observed[index].second);
    segment->rms_px = adjusted.final_rms_px;
    segment->observation_count = static_cast<int>(problem.observations.size() - excluded.size());
  }

  void Finish(const Segment& segment) {
    std::set<int> in_segment(segment.images.begin(), segment.images.end());
    for (int point = 0; point < static_cast<int>(segment.points.size()); ++point) {
      int kept = 0;
      for (const auto& [image, keypoint] : tracks_.tracks[segment.point_track[point]]) {
        if (!in_segment.count(image) || dropped_[image].count(keypoint)) continue;
        ++kept;
        ++result_.images[image].observations;
      }
      if (kept < 2) continue;
      result_.points.push_back(segment.points[point]);
      result_.point_segment.push_back(segment.id);
    }
    segment_rms_.emplace_back(segment.rms_px, segment.observation_count);
  }

  const vision::FeatureSequence& sequence_;
  const ReconstructionOptions& options_;
  SceneReconstruction& result_;
  Tracks tracks_;
  std::vector<std::set<int>> dropped_;  // [image]: keypoints whose observation was dropped
  std::vector<std::pair<double, int>> segment_rms_;
};

void Validate(const vision::FeatureSequence& sequence) {
  const size_t images = sequence.normalized.size();
  if (sequence.image_names.size() != images) {
    throw InputError("reconstruction: " + std::to_string(sequence.image_names.size()) +
                     " image names for " + std::to_string(images) + " images");
  }
  if (images < 2) throw InputError("reconstruction: needs at least 2 images");
  if (sequence.matches.size() != images - 1) {
    throw InputError("reconstruction: " + std::to_string(sequence.matches.size()) +
                     " match lists for " + std::to_string(images - 1) + " consecutive pairs");
  }
  for (size_t i = 0; i < images; ++i) {
    for (const Eigen::Vector2d& xy : sequence.normalized[i]) {
      if (!xy.allFinite()) throw InputError(sequence.image_names[i] + ": a keypoint is not finite");
    }
  }
  for (size_t i = 0; i + 1 < images; ++i) {
    const int first = static_cast<int>(sequence.normalized[i].size());
    const int second = static_cast<int>(sequence.normalized[i + 1].size());
    for (const vision::FeatureMatch& match : sequence.matches[i]) {
      if (match.first < 0 || match.first >= first || match.second < 0 || match.second >= second) {
        throw InputError("reconstruction: a match of " + sequence.image_names[i] + " and " +
                         sequence.image_names[i + 1] + " names keypoint (" +
                         std::to_string(match.first) + ", " + std::to_string(match.second) +
                         ") beyond their " + std::to_string(first) + " and " +
                         std::to_string(second) + " keypoints");
      }
    }
  }
}

}  // namespace

bool SceneReconstruction::IsOneSegment() const {
  return segment_count == 1 && PlacedImages() == static_cast<int>(cMw.size());
}

int SceneReconstruction::PlacedImages() const {
  return static_cast<int>(
      std::count_if(cMw.begin(), cMw.end(), [](const auto& pose) { return pose.has_value(); }));
}

SceneReconstruction ReconstructSequence(const vision::FeatureSequence& sequence,
                                        const ReconstructionOptions& options) {
  Validate(sequence);
  SceneReconstruction result;
  Reconstructor(sequence, options, &result).Run();
  return result;
}

}  // namespace eyeloop::autocalib
