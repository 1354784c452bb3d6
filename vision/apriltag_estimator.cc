#include "vision/apriltag_estimator.h"

#include "core/input_error.h"

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpPoint.h>
#include <visp3/detection/vpDetectorAprilTag.h>
#include <visp3/vision/vpPose.h>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

namespace eyeloop::vision {
namespace {

// AprilTag 36h11 has 587 codes, ids 0..586.

// AprilTag puts the centre of the top-left pixel at (0.5, 0.5) (its maintainers in
// AprilRobotics/apriltag#121); ViSP and OpenCV, and CameraIntrinsics, at (0, 0). ViSP 3.5 passes
// AprilTag's corners on unchanged, which shifts its poses by half a pixel (0.4 mm at 0.5 m with
// px = 600); on synthetic images the mean corner offset is 0.50 px in u and v.
constexpr double kAprilTagPixelCentre = 0.5;

// The two planar poses are reported as distinct above this rotation between them.
constexpr double kDistinctPoseAngleRad = M_PI / 180.0;

// ViSP's camera for its pose candidates: ViSP's own kud model as such; any other lens as the
// pinhole alone, since ViSP 3.5 knows no other distortion. The candidates are refined below on
// corners undistorted in the lens's own model, which removes what the pinhole left.
vpCameraParameters ToVisp(const CameraIntrinsics& intrinsics) {
  vpCameraParameters camera;
  if (intrinsics.distortion.model == DistortionModel::kVisp) {
    camera.initPersProjWithDistortion(intrinsics.px, intrinsics.py, intrinsics.u0, intrinsics.v0,
                                      intrinsics.distortion.coefficients[0],
                                      intrinsics.distortion.kdu);
  } else {
    camera.initPersProjWithoutDistortion(intrinsics.px, intrinsics.py, intrinsics.u0,
                                         intrinsics.v0);
  }
  return camera;
}

Eigen::Isometry3d ToEigen(const vpHomogeneousMatrix& aMb) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (unsigned row = 0; row < 3; ++row) {
    for (unsigned column = 0; column < 4; ++column) pose.matrix()(row, column) = aMb[row][column];
  }
  return pose;
}

bool IsUsable(const vpHomogeneousMatrix& cMo) {
  for (unsigned row = 0; row < 3; ++row) {
    for (unsigned column = 0; column < 4; ++column) {
      if (!std::isfinite(cMo[row][column])) return false;
    }
  }
  return cMo[2][3] > 0.0;  // the tag is in front of the camera
}

double RmsReprojectionPx(const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& cMo,
                         const std::vector<Eigen::Vector3d>& model_points_o,
                         const std::vector<Eigen::Vector2d>& image_points_px) {
  double sum_squared = 0.0;
  for (size_t k = 0; k < model_points_o.size(); ++k) {
    sum_squared +=
        (ProjectToPixel(intrinsics, cMo * model_points_o[k]) - image_points_px[k]).squaredNorm();
  }
  const double rms = std::sqrt(sum_squared / static_cast<double>(model_points_o.size()));
  return std::isfinite(rms) ? rms : std::numeric_limits<double>::infinity();
}

std::string IdList(const std::vector<int>& ids) {
  std::vector<int> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  std::ostringstream list;
  for (size_t k = 0; k < sorted.size(); ++k) list << (k == 0 ? "" : ", ") << sorted[k];
  return list.str();
}

// Bilinear grey levels (pixel centres at integers) at origin + (first + j step) direction for
// j = 0 .. samples->size() - 1. False when one of them is outside the image, where no 2 x 2
// neighbourhood of pixels surrounds it.
bool SampleAlongLine(const GrayImage& image, const Eigen::Vector2d& origin,
                     const Eigen::Vector2d& direction, double first, double step,
                     std::vector<double>* samples) {
  const double u_limit = image.width - 1;
  const double v_limit = image.height - 1;
  const std::uint8_t* pixels = image.pixels.data();
  const size_t width = static_cast<size_t>(image.width);
  for (size_t j = 0; j < samples->size(); ++j) {
    const double s = first + static_cast<double>(j) * step;
    const double u = origin.x() + s * direction.x();
    const double v = origin.y() + s * direction.y();
    if (!(u >= 0.0 && v >= 0.0 && u < u_limit && v < v_limit)) return false;
    const int u_floor = static_cast<int>(u);  // u, v >= 0: truncation is floor
    const int v_floor = static_cast<int>(v);
    const double a = u - u_floor;
    const double b = v - v_floor;
    const std::uint8_t* top = pixels + static_cast<size_t>(v_floor) * width + u_floor;
    const std::uint8_t* bottom = top + width;
    const double upper = top[0] + a * (top[1] - top[0]);
    const double lower = bottom[0] + a * (bottom[1] - bottom[0]);
    (*samples)[j] = upper + b * (lower - upper);
  }
  return true;
}

// The edge crossing nearest `start` along unit normal `normal`: the centroid of the intensity
// derivative (signed, so noise in flat parts averages out) over +-`radius` px, re-centred until
// it settles. For an area-sampled step edge read through bilinear interpolation this centroid is
// the edge position exactly (a squared-gradient weight would be biased by up to 0.1 px).
// The derivative at offset o is the difference of the grey levels at o + 0.5 and o - 0.5 px,
// both read from one profile sampled every kStep px from -radius - 0.5 to radius + 0.5, so each
// sample serves two derivatives. `profile` is scratch space. Empty when there is no edge.
std::optional<Eigen::Vector2d> LocateEdge(const GrayImage& image, const Eigen::Vector2d& start,
                                          const Eigen::Vector2d& normal, double radius,
                                          std::vector<double>* profile) {
  constexpr double kStep = 0.05;
  constexpr int kStepsPerPixel = 20;  // 1 px / kStep
  const int offsets = static_cast<int>(std::floor((2.0 * radius + 1e-9) / kStep)) + 1;
  profile->resize(static_cast<size_t>(offsets + kStepsPerPixel));
  Eigen::Vector2d centre = start;
  for (int iteration = 0; iteration < 6; ++iteration) {
    if (!SampleAlongLine(image, centre, normal, -radius - 0.5, kStep, profile)) {
      return std::nullopt;
    }
    double weight_sum = 0.0;
    double moment = 0.0;
    double magnitude = 0.0;
    for (int i = 0; i < offsets; ++i) {
      const double derivative = (*profile)[i + kStepsPerPixel] - (*profile)[i];
      weight_sum += derivative;
      moment += derivative * (-radius + i * kStep);
      magnitude += std::abs(derivative);
    }
    // A real edge has a derivative of one sign; require most of it to add up.
    if (!(std::abs(weight_sum) > 0.5 * magnitude)) return std::nullopt;
    const double shift = moment / weight_sum;
    centre += shift * normal;
    if ((centre - start).norm() > radius) return std::nullopt;
    if (std::abs(shift) < 1e-3) break;
  }
  return centre;
}

// A line n . p = c (|n| = 1) fitted by total least squares to normalized image points, dropping
// points farther than 3 robust standard deviations from a first fit.
std::optional<Eigen::Vector3d> FitLine(std::vector<Eigen::Vector2d> points) {
  for (int pass = 0; pass < 2; ++pass) {
    if (points.size() < 5) return std::nullopt;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& p : points) mean += p;
    mean /= static_cast<double>(points.size());
    Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
    for (const Eigen::Vector2d& p : points) scatter += (p - mean) * (p - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
    const Eigen::Vector2d normal = solver.eigenvectors().col(0);  // smallest eigenvalue
    const Eigen::Vector3d line(normal.x(), normal.y(), normal.dot(mean));
    if (pass == 1) return line;
    std::vector<double> distances;
    for (const Eigen::Vector2d& p : points) distances.push_back(std::abs(normal.dot(p) - line.z()));
    std::vector<double> sorted = distances;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                     sorted.end());
    const double limit = std::max(3.0 * 1.4826 * sorted[sorted.size() / 2], 1e-12);
    std::vector<Eigen::Vector2d> kept;
    for (size_t k = 0; k < points.size(); ++k) {
      if (distances[k] <= limit) kept.push_back(points[k]);
    }
    points.swap(kept);
  }
  return std::nullopt;
}

// AprilTag's corners are off by 0.05-0.1 px, and by up to 0.2 px on edges aligned with the
// pixel grid (AprilRobotics/apriltag#334 reports such an offset of 0.125 px), on synthetic
// images; that tilts a near-frontal 120 px tag by up to a degree. This refines them: sub-pixel
// points along each outer edge of the black border, undistorted (edges are straight in normalized
// coordinates), a line fitted to each edge, corners where adjacent lines meet. Empty when an edge
// has too few points; the caller then keeps AprilTag's corners.
std::optional<std::vector<Eigen::Vector2d>> RefineCornersOnEdges(
    const GrayImage& image, const CameraIntrinsics& intrinsics,
    const std::vector<Eigen::Vector2d>& corners_px, int cells_across_border) {
  double shortest_edge = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < 4; ++k) {
    shortest_edge = std::min(shortest_edge, (corners_px[(k + 1) % 4] - corners_px[k]).norm());
  }
  // Stay within the black border cell on one side and the white quiet zone on the other.
  const double radius = std::clamp(0.4 * shortest_edge / cells_across_border, 1.5, 3.0);
  std::vector<Eigen::Vector3d> lines;
  std::vector<double> profile;
  for (size_t k = 0; k < 4; ++k) {
    const Eigen::Vector2d& a = corners_px[k];
    const Eigen::Vector2d& b = corners_px[(k + 1) % 4];
    const double length = (b - a).norm();
    const Eigen::Vector2d along = (b - a) / length;
    const Eigen::Vector2d normal(-along.y(), along.x());
    const double keep_off = radius + 2.0;  // the other edge's gradient near the corners
    std::vector<Eigen::Vector2d> points;
    for (double t = keep_off; t <= length - keep_off; t += 1.0) {
      if (const auto edge = LocateEdge(image, a + t * along, normal, radius, &profile)) {
        points.push_back(PixelToNormalized(intrinsics, *edge));
      }
    }
    const auto line = FitLine(points);
    if (!line) return std::nullopt;
    lines.push_back(*line);
  }
  std::vector<Eigen::Vector2d> refined;
  for (size_t k = 0; k < 4; ++k) {
    // Corner k joins edge k - 1 (from corner k - 1) and edge k (to corner k + 1).
    const Eigen::Vector3d& first = lines[(k + 3) % 4];
    const Eigen::Vector3d& second = lines[k];
    Eigen::Matrix2d normals;
    normals << first.x(), first.y(), second.x(), second.y();
    if (std::abs(normals.determinant()) < 1e-6) return std::nullopt;
    const Eigen::Vector2d xy = normals.inverse() * Eigen::Vector2d(first.z(), second.z());
    const Eigen::Vector2d uv = ProjectToPixel(intrinsics, Eigen::Vector3d(xy.x(), xy.y(), 1.0));
    if (!uv.allFinite() || (uv - corners_px[k]).norm() > 2.0) return std::nullopt;
    refined.push_back(uv);
  }
  return refined;
}

void ValidateAprilTagOptions(const AprilTagOptions& options) {
  if (!(options.tag_size_m >= kMinAprilTagSizeM && options.tag_size_m <= kMaxAprilTagSizeM)) {
    std::ostringstream message;
    message << "AprilTag size must be a length of " << kMinAprilTagSizeM << ".."
            << kMaxAprilTagSizeM << " m, got " << options.tag_size_m;
    throw InputError(message.str());
  }
  if (options.tag_id && (*options.tag_id < 0 || *options.tag_id >= kTag36h11Count)) {
    throw InputError("AprilTag 36h11 id must be in 0.." + std::to_string(kTag36h11Count - 1) +
                     ", got " + std::to_string(*options.tag_id));
  }
  if (!std::isfinite(options.quad_decimate) || !(options.quad_decimate >= 1.0f)) {
    std::ostringstream message;
    message << "AprilTag quad_decimate must be finite and >= 1, got " << options.quad_decimate;
    throw InputError(message.str());
  }
  if (!(options.quad_sigma >= 0.0f && options.quad_sigma <= kMaxQuadSigmaPx)) {
    std::ostringstream message;
    message << "AprilTag quad_sigma must be in 0.." << kMaxQuadSigmaPx << " px, got "
            << options.quad_sigma;
    throw InputError(message.str());
  }
}

// The image-dependent preconditions (apriltag_estimator.h).
void CheckDecimatedImage(const GrayImage& image, const AprilTagOptions& options) {
  const auto [width, height] = DecimatedImageSize(image.width, image.height, options.quad_decimate);
  const int kernel = BlurKernelSizePx(options.quad_sigma);
  if (std::min(width, height) < std::max(kMinDecimatedImageSidePx, kernel)) {
    std::ostringstream message;
    message << image.name << ": a " << image.width << "x" << image.height
            << " image is too small for AprilTag: it is " << width << "x" << height
            << " after quad_decimate " << options.quad_decimate << ", and AprilTag needs at least "
            << std::max(kMinDecimatedImageSidePx, kernel) << " px on each side";
    if (kernel > kMinDecimatedImageSidePx) message << " (the blur kernel of quad_sigma)";
    throw InputError(message.str());
  }
}

}  // namespace

std::vector<Eigen::Vector3d> AprilTagCorners(double tag_size_m) {
  const double half = tag_size_m / 2.0;
  // The corner order of AprilTag 3 detections (det->p[0..3]), in ViSP's default tag frame.
  return {{-half, -half, 0.0}, {half, -half, 0.0}, {half, half, 0.0}, {-half, half, 0.0}};
}

std::pair<int, int> DecimatedImageSize(int width, int height, float quad_decimate) {
  if (quad_decimate == 1.5f) return {width / 3 * 2, height / 3 * 2};
  // Integer division by floor(quad_decimate), which may exceed every int.
  const double factor = std::floor(static_cast<double>(quad_decimate));
  return {static_cast<int>(std::floor(width / factor)),
          static_cast<int>(std::floor(height / factor))};
}

int BlurKernelSizePx(float quad_sigma) {
  if (!(quad_sigma > 0.0f)) return 1;
  int size = static_cast<int>(4.0f * quad_sigma);
  if ((size & 1) == 0) ++size;
  return size;
}

// getPose's method is HOMOGRAPHY: its VIRTUAL_VS would refine the pose on AprilTag's own corners,
// which Estimate then refines again on the refined ones; once is enough. AprilTag's second
// solution starts from the homography pose either way.
struct AprilTagEstimator::Detector {
  explicit Detector(const AprilTagOptions& options)
      : detector(vpDetectorAprilTag::TAG_36h11, vpDetectorAprilTag::HOMOGRAPHY) {
    detector.setAprilTagQuadDecimate(options.quad_decimate);
    detector.setAprilTagQuadSigma(options.quad_sigma);
    detector.setAprilTagNbThreads(1);
    detector.setZAlignedWithCameraAxis(false);
  }
  vpDetectorAprilTag detector;
  // The image handed to the detector, kept from one call to the next so that a stream of images
  // of one size is not reallocated every time. A copy, not a view of the caller's pixels:
  // with quad_decimate 1 and quad_sigma > 0, AprilTag 3.1 blurs its input in place.
  vpImage<unsigned char> image;
};

AprilTagEstimator::AprilTagEstimator(const AprilTagOptions& options) : options_(options) {
  ValidateAprilTagOptions(options);
  detector_ = std::make_unique<Detector>(options);
}

AprilTagEstimator::~AprilTagEstimator() = default;

TargetObservation EstimateAprilTagPose(const GrayImage& image, const CameraIntrinsics& intrinsics,
                                       const AprilTagOptions& options) {
  return AprilTagEstimator(options).Estimate(image, intrinsics);
}

std::vector<DetectedTag> AprilTagEstimator::DetectTags(const GrayImage& image,
                                                       const CameraIntrinsics& intrinsics) {
  std::vector<DetectedTag> tags = DetectUnrefined(image, intrinsics);
  for (DetectedTag& tag : tags) Refine(image, intrinsics, &tag);
  return tags;
}

void AprilTagEstimator::Refine(const GrayImage& image, const CameraIntrinsics& intrinsics,
                               DetectedTag* tag) const {
  if (tag->corners_px.size() != 4 || !options_.refine_corners) return;
  // 36h11: the outer edge of the black border is 8 cells across.
  if (const auto refined = RefineCornersOnEdges(image, intrinsics, tag->corners_px, 8)) {
    tag->corners_px = *refined;
  }
}

std::vector<DetectedTag> AprilTagEstimator::DetectUnrefined(const GrayImage& image,
                                                            const CameraIntrinsics& intrinsics) {
  vpDetectorAprilTag& detector = detector_->detector;
  ValidateGrayImage(image);
  ValidateIntrinsicsForImage(intrinsics, image.width, image.height, image.name);
  CheckDecimatedImage(image, options_);

  vpImage<unsigned char>& visp_image = detector_->image;
  if (visp_image.getHeight() != static_cast<unsigned>(image.height) ||
      visp_image.getWidth() != static_cast<unsigned>(image.width)) {
    visp_image.resize(static_cast<unsigned>(image.height), static_cast<unsigned>(image.width));
  }
  std::copy(image.pixels.begin(), image.pixels.end(), visp_image.bitmap);

  std::vector<DetectedTag> tags;
  if (!detector.detect(visp_image) || detector.getNbObjects() == 0) return tags;
  const std::vector<int> ids = detector.getTagsId();
  const std::vector<std::vector<vpImagePoint>> corners = detector.getTagsCorners();
  for (size_t k = 0; k < ids.size() && k < corners.size(); ++k) {
    DetectedTag tag;
    tag.id = ids[k];
    for (const vpImagePoint& corner : corners[k]) {
      tag.corners_px.emplace_back(corner.get_u() - kAprilTagPixelCentre,
                                  corner.get_v() - kAprilTagPixelCentre);
    }
    tags.push_back(std::move(tag));
  }
  return tags;
}

TargetObservation AprilTagEstimator::Estimate(const GrayImage& image,
                                              const CameraIntrinsics& intrinsics) {
  const AprilTagOptions& options = options_;
  // Only the chosen tag's corners are refined.
  std::vector<DetectedTag> tags = DetectUnrefined(image, intrinsics);
  if (tags.empty()) return NotDetected("no AprilTag 36h11 found");
  std::vector<int> ids;
  for (const DetectedTag& tag : tags) ids.push_back(tag.id);

  size_t index = 0;
  if (options.tag_id) {
    const long count = std::count(ids.begin(), ids.end(), *options.tag_id);
    if (count == 0) {
      return NotDetected("AprilTag " + std::to_string(*options.tag_id) +
                         " not found (tags seen: " + IdList(ids) + ")");
    }
    if (count > 1) {
      return NotDetected("AprilTag " + std::to_string(*options.tag_id) + " seen " +
                         std::to_string(count) + " times");
    }
    index = static_cast<size_t>(std::find(ids.begin(), ids.end(), *options.tag_id) - ids.begin());
  } else if (ids.size() > 1) {
    throw InputError((image.name.empty() ? std::string("image") : image.name) + ": " +
                     std::to_string(ids.size()) + " AprilTags seen (ids " + IdList(ids) +
                     ") and no tag id chosen");
  }

  TargetObservation observation;
  observation.model_points_o = AprilTagCorners(options.tag_size_m);
  Refine(image, intrinsics, &tags[index]);
  observation.image_points_px = tags[index].corners_px;
  if (observation.image_points_px.size() != observation.model_points_o.size()) {
    return NotDetected("AprilTag detection without 4 corners");
  }

  vpDetectorAprilTag& detector = detector_->detector;
  const vpCameraParameters camera = ToVisp(intrinsics);
  vpHomogeneousMatrix cMo_first;
  vpHomogeneousMatrix cMo_second;
  try {
    if (!detector.getPose(index, options.tag_size_m, camera, cMo_first, &cMo_second)) {
      return NotDetected("ViSP could not estimate the tag pose");
    }
  } catch (const vpException& error) {
    return NotDetected(std::string("ViSP could not estimate the tag pose: ") + error.getMessage());
  }

  // Refine both candidates on the same undistorted corners and keep the better one.
  std::vector<vpPoint> points;
  for (size_t k = 0; k < observation.model_points_o.size(); ++k) {
    const Eigen::Vector3d& o_p = observation.model_points_o[k];
    const Eigen::Vector2d xy = PixelToNormalized(intrinsics, observation.image_points_px[k]);
    vpPoint point;
    point.setWorldCoordinates(o_p.x(), o_p.y(), o_p.z());
    point.set_x(xy.x());
    point.set_y(xy.y());
    points.push_back(point);
  }
  std::vector<std::pair<double, Eigen::Isometry3d>> fits;  // (rms, cMo)
  for (const vpHomogeneousMatrix& candidate : {cMo_first, cMo_second}) {
    if (!IsUsable(candidate)) continue;
    vpHomogeneousMatrix refined = candidate;
    try {
      vpPose pose;
      pose.addPoints(points);
      pose.computePose(vpPose::VIRTUAL_VS, refined);
    } catch (const vpException&) {
      refined = candidate;
    }
    if (!IsUsable(refined)) continue;
    const Eigen::Isometry3d cMo = ToEigen(refined);
    const double rms =
        RmsReprojectionPx(intrinsics, cMo, observation.model_points_o, observation.image_points_px);
    if (std::isfinite(rms)) fits.emplace_back(rms, cMo);
  }
  if (fits.empty()) return NotDetected("no usable pose of AprilTag fits its corners");
  std::sort(fits.begin(), fits.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  observation.detected = true;
  observation.reprojection_rms_px = fits.front().first;
  observation.cMo = fits.front().second;
  if (fits.size() > 1) {
    const Eigen::AngleAxisd difference(fits.front().second.rotation().transpose() *
                                       fits.back().second.rotation());
    if (difference.angle() > kDistinctPoseAngleRad) {
      observation.alternative_cMo = fits.back().second;
      observation.alternative_reprojection_rms_px = fits.back().first;
    }
  }
  return observation;
}

}  // namespace eyeloop::vision
