#include "autocalib/two_view_motion.h"

#include "core/units.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace eyeloop::autocalib {
namespace {

using test::RotationErrorRad;

constexpr double kPi = 3.14159265358979323846;
constexpr double kFocalPx = 600.0;
// Image 1 spans +-0.4 in normalized coordinates (480 x 480 px at 600 px focal length); image 2
// keeps the points within +-0.5.
constexpr double kHalfField1 = 0.4;
constexpr double kHalfField2 = 0.5;

struct Scene {
  std::vector<Eigen::Vector2d> x1;
  std::vector<Eigen::Vector2d> x2;
  std::vector<bool> outlier;
};

// Depth along the ray of camera 1 through h1 = (x, y, 1), metres.
using DepthSampler = std::function<double(const Eigen::Vector3d& h1, std::mt19937&)>;

DepthSampler UniformDepth(double near_m, double far_m) {
  return [near_m, far_m](const Eigen::Vector3d&, std::mt19937& rng) {
    return std::uniform_real_distribution<double>(near_m, far_m)(rng);
  };
}

// The plane n^T X = d of camera 1's frame.
DepthSampler PlaneDepth(const Eigen::Vector3d& normal_c1, double distance_m) {
  return [normal_c1, distance_m](const Eigen::Vector3d& h1, std::mt19937&) {
    return distance_m / normal_c1.dot(h1);
  };
}

/// `count` points seen by both cameras, with Gaussian noise of `noise_px` per coordinate in both
/// images; a fraction `outlier_fraction` of them get a random point of image 2 instead, at least
/// 10 px away from the true one.
Scene MakeScene(std::mt19937& rng, const Eigen::Isometry3d& c1Mc2, int count,
                const DepthSampler& depth, double noise_px, double outlier_fraction = 0.0) {
  std::uniform_real_distribution<double> field(-kHalfField1, kHalfField1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px / kFocalPx);
  const Eigen::Isometry3d c2Mc1 = c1Mc2.inverse();
  Scene scene;
  for (int attempt = 0; attempt < 100 * count && static_cast<int>(scene.x1.size()) < count;
       ++attempt) {
    const Eigen::Vector3d h1{field(rng), field(rng), 1.0};
    const double z1 = depth(h1, rng);
    if (!(z1 > 0.05)) continue;
    const Eigen::Vector3d c2_point = c2Mc1 * (z1 * h1);
    if (c2_point.z() < 0.05) continue;
    const Eigen::Vector2d x2 = c2_point.hnormalized();
    if (x2.cwiseAbs().maxCoeff() > kHalfField2) continue;
    Eigen::Vector2d noisy1 = h1.head<2>() + Eigen::Vector2d{noise(rng), noise(rng)};
    Eigen::Vector2d noisy2 = x2 + Eigen::Vector2d{noise(rng), noise(rng)};
    const bool is_outlier = unit(rng) < outlier_fraction;
    if (is_outlier) {
      do {
        noisy2 = Eigen::Vector2d{field(rng), field(rng)};
      } while ((noisy2 - x2).norm() * kFocalPx < 10.0);
    }
    scene.x1.push_back(noisy1);
    scene.x2.push_back(noisy2);
    scene.outlier.push_back(is_outlier);
  }
  EXPECT_EQ(static_cast<int>(scene.x1.size()), count) << "the scene generator ran out of tries";
  return scene;
}

Eigen::Vector3d RandomUnitVector(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Eigen::Vector3d{normal(rng), normal(rng), normal(rng)}.normalized();
}

/// A rotation of 10 to 20 degrees about a random axis and a translation of 5 to 10 cm in a
/// random direction (both given as c1Mc2).
Eigen::Isometry3d RandomMotion(std::mt19937& rng, double min_translation_m = 0.05,
                               double max_translation_m = 0.10) {
  std::uniform_real_distribution<double> angle(10.0 * kDegree, 20.0 * kDegree);
  std::uniform_real_distribution<double> distance(min_translation_m, max_translation_m);
  Eigen::Isometry3d c1Mc2 = Eigen::Isometry3d::Identity();
  const double rotation_angle = angle(rng);
  c1Mc2.linear() = Eigen::AngleAxisd(rotation_angle, RandomUnitVector(rng)).toRotationMatrix();
  const double translation_norm = distance(rng);
  c1Mc2.translation() = translation_norm * RandomUnitVector(rng);
  return c1Mc2;
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double TranslationDirectionError(const TwoViewMotion& motion, const Eigen::Isometry3d& c1Mc2) {
  return AngleBetween(motion.c1Mc2.translation(), c1Mc2.translation());
}

double RotationError(const TwoViewMotion& motion, const Eigen::Isometry3d& c1Mc2) {
  return RotationErrorRad(motion.c1Mc2.linear(), c1Mc2.linear());
}

/// Sum over `indices` of the squared Sampson distances to the epipolar geometry of c1Mc2.
double SampsonCost(const Eigen::Isometry3d& c1Mc2, const Scene& scene,
                   const std::vector<int>& indices) {
  const Eigen::Isometry3d c2Mc1 = c1Mc2.inverse();
  const Eigen::Vector3d t = c2Mc1.translation().normalized();
  Eigen::Matrix3d skew;
  skew << 0.0, -t.z(), t.y(), t.z(), 0.0, -t.x(), -t.y(), t.x(), 0.0;
  const Eigen::Matrix3d E = skew * c2Mc1.linear();
  double cost = 0.0;
  for (int i : indices) {
    const Eigen::Vector3d h1 = scene.x1[i].homogeneous();
    const Eigen::Vector3d h2 = scene.x2[i].homogeneous();
    const Eigen::Vector3d E_h1 = E * h1;
    const Eigen::Vector3d Et_h2 = E.transpose() * h2;
    const double algebraic = h2.dot(E_h1);
    cost += algebraic * algebraic / (E_h1.head<2>().squaredNorm() + Et_h2.head<2>().squaredNorm());
  }
  return cost;
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

TwoViewOptions Options() {
  TwoViewOptions options;
  options.focal_px = kFocalPx;
  return options;
}

void Report(const std::string& what, double value, const std::string& unit) {
  std::cout << "[ measured ] " << what << ": " << value << " " << unit << std::endl;
  ::testing::Test::RecordProperty(what, std::to_string(value));
}

TEST(TwoViewMotionTest, ExactDataRecoversTheEssentialMotion) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Eigen::Isometry3d c1Mc2 = RandomMotion(rng);
    const Scene scene = MakeScene(rng, c1Mc2, 200, UniformDepth(0.4, 1.0), 0.0);
    const TwoViewMotion motion = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
    ASSERT_EQ(motion.model, TwoViewModel::kEssential) << motion.reason;
    EXPECT_TRUE(motion.usable());
    EXPECT_LT(RotationError(motion, c1Mc2), 1e-9);
    EXPECT_LT(TranslationDirectionError(motion, c1Mc2), 1e-9);
    EXPECT_NEAR(motion.c1Mc2.translation().norm(), 1.0, 32 * test::kEpsilon);
    EXPECT_EQ(motion.inliers.size(), scene.x1.size());
    EXPECT_LT(motion.rms_px, 1e-6);
    EXPECT_LT(motion.gric_essential, motion.gric_homography);
    EXPECT_LT(motion.gric_essential, motion.gric_rotation);
    EXPECT_NE(motion.reason.find("essential"), std::string::npos) << motion.reason;
  }
}

// 0.5 px noise, 200 points at 0.4 to 1.0 m, 10-20 deg and 5-10 cm motions.
TEST(TwoViewMotionTest, NoisyGeneralSceneGivesAnAccurateEssentialMotion) {
  std::mt19937 rng(12);
  std::vector<double> rotation_errors;
  std::vector<double> translation_errors;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Isometry3d c1Mc2 = RandomMotion(rng);
    const Scene scene = MakeScene(rng, c1Mc2, 200, UniformDepth(0.4, 1.0), 0.5);
    const TwoViewMotion motion = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
    ASSERT_EQ(motion.model, TwoViewModel::kEssential) << "trial " << trial << ": " << motion.reason;
    rotation_errors.push_back(RotationError(motion, c1Mc2));
    translation_errors.push_back(TranslationDirectionError(motion, c1Mc2));
    // The refinement reaches the minimum of its criterion: on the same inliers the true motion
    // has no smaller sum of squared Sampson distances, so the errors left are the noise's.
    EXPECT_LE(SampsonCost(motion.c1Mc2, scene, motion.inliers),
              SampsonCost(c1Mc2, scene, motion.inliers) * (1.0 + 1e-9));
    EXPECT_GT(motion.inliers.size(), 0.85 * scene.x1.size()) << motion.reason;
    EXPECT_NEAR(motion.rms_px, 0.5, 0.15) << motion.reason;
  }
  const double median_rotation = Median(rotation_errors) / kDegree;
  const double median_translation = Median(translation_errors) / kDegree;
  Report("essential median rotation error", median_rotation, "deg");
  Report("essential median translation direction error", median_translation, "deg");
  Report("essential worst rotation error",
         *std::max_element(rotation_errors.begin(), rotation_errors.end()) / kDegree, "deg");
  Report("essential worst translation direction error",
         *std::max_element(translation_errors.begin(), translation_errors.end()) / kDegree, "deg");
  // Measured 0.080 and 0.29 deg: with a 44 deg field of view, rotation and sideways translation
  // trade against each other, so the rotation is ~5 times less certain than without translation.
  EXPECT_LT(median_rotation, 0.12);
  EXPECT_LT(median_translation, 0.45);
}

TEST(TwoViewMotionTest, ThirtyPercentOutliersAreExcluded) {
  std::mt19937 rng(13);
  std::vector<double> rotation_errors;
  std::vector<double> translation_errors;
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Eigen::Isometry3d c1Mc2 = RandomMotion(rng);
    const Scene scene = MakeScene(rng, c1Mc2, 300, UniformDepth(0.4, 1.0), 0.5, 0.3);
    const TwoViewMotion motion = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
    ASSERT_EQ(motion.model, TwoViewModel::kEssential) << motion.reason;
    int outliers = 0;
    int outliers_kept = 0;
    for (bool is_outlier : scene.outlier) outliers += is_outlier ? 1 : 0;
    for (int i : motion.inliers) outliers_kept += scene.outlier[i] ? 1 : 0;
    const int good = static_cast<int>(scene.x1.size()) - outliers;
    // An outlier lands within 1.5 px of its epipolar line by chance about once in 150.
    EXPECT_LE(outliers_kept, std::max(2, outliers / 30)) << motion.reason;
    EXPECT_GE(static_cast<int>(motion.inliers.size()) - outliers_kept, 0.85 * good)
        << motion.reason;
    EXPECT_TRUE(std::is_sorted(motion.inliers.begin(), motion.inliers.end()));
    rotation_errors.push_back(RotationError(motion, c1Mc2));
    translation_errors.push_back(TranslationDirectionError(motion, c1Mc2));
  }
  const double median_rotation = Median(rotation_errors) / kDegree;
  const double median_translation = Median(translation_errors) / kDegree;
  Report("30% outliers: median rotation error", median_rotation, "deg");
  Report("30% outliers: median translation direction error", median_translation, "deg");
  EXPECT_LT(median_rotation, 0.12);
  EXPECT_LT(median_translation, 0.45);
}

TEST(TwoViewMotionTest, RefinementImprovesOnOpenCVsRobustEstimate) {
  std::mt19937 rng(14);
  std::vector<double> rotation_refined;
  std::vector<double> rotation_raw;
  std::vector<double> translation_refined;
  std::vector<double> translation_raw;
  TwoViewOptions raw_options = Options();
  raw_options.refine = false;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Isometry3d c1Mc2 = RandomMotion(rng);
    const Scene scene = MakeScene(rng, c1Mc2, 200, UniformDepth(0.4, 1.0), 0.5, 0.2);
    const TwoViewMotion refined = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
    const TwoViewMotion raw = EstimateTwoViewMotion(scene.x1, scene.x2, raw_options);
    ASSERT_EQ(refined.model, TwoViewModel::kEssential) << refined.reason;
    ASSERT_EQ(raw.model, TwoViewModel::kEssential) << raw.reason;
    rotation_refined.push_back(RotationError(refined, c1Mc2));
    rotation_raw.push_back(RotationError(raw, c1Mc2));
    translation_refined.push_back(TranslationDirectionError(refined, c1Mc2));
    translation_raw.push_back(TranslationDirectionError(raw, c1Mc2));
  }
  Report("OpenCV USAC median rotation error", Median(rotation_raw) / kDegree, "deg");
  Report("refined median rotation error", Median(rotation_refined) / kDegree, "deg");
  Report("OpenCV USAC median translation direction error", Median(translation_raw) / kDegree,
         "deg");
  Report("refined median translation direction error", Median(translation_refined) / kDegree,
         "deg");
  EXPECT_LT(Median(rotation_refined), 0.8 * Median(rotation_raw));
  EXPECT_LT(Median(translation_refined), 0.8 * Median(translation_raw));
}

TEST(TwoViewMotionTest, PureRotationIsAHomographyRotation) {
  std::mt19937 rng(15);
  std::vector<double> rotation_errors;
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    Eigen::Isometry3d c1Mc2 = RandomMotion(rng);
    c1Mc2.translation().setZero();
    const Scene scene = MakeScene(rng, c1Mc2, 200, UniformDepth(0.4, 1.0), 0.5, 0.2);
    const TwoViewMotion motion = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
    ASSERT_EQ(motion.model, TwoViewModel::kHomographyRotation) << motion.reason;
    EXPECT_EQ(motion.c1Mc2.translation(), Eigen::Vector3d::Zero());
    EXPECT_LT(motion.gric_rotation, motion.gric_essential) << motion.reason;
    EXPECT_LT(motion.gric_rotation, motion.gric_homography) << motion.reason;
    EXPECT_LT(motion.median_parallax_px, 1.2) << motion.reason;
    EXPECT_EQ(motion.plane_normal_c1, Eigen::Vector3d::Zero());
    EXPECT_TRUE(motion.plane_alternatives.empty());
    rotation_errors.push_back(RotationError(motion, c1Mc2));
  }
  const double median_rotation = Median(rotation_errors) / kDegree;
  Report("pure rotation: median rotation error", median_rotation, "deg");
  EXPECT_LT(median_rotation, 0.02);
}

TEST(TwoViewMotionTest, ExactPureRotationIsRecoveredToRounding) {
  std::mt19937 rng(16);
  Eigen::Isometry3d c1Mc2 = RandomMotion(rng);
  c1Mc2.translation().setZero();
  const Scene scene = MakeScene(rng, c1Mc2, 100, UniformDepth(0.4, 1.0), 0.0);
  const TwoViewMotion motion = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
  ASSERT_EQ(motion.model, TwoViewModel::kHomographyRotation) << motion.reason;
  EXPECT_LT(RotationError(motion, c1Mc2), 1e-9);
  EXPECT_EQ(motion.inliers.size(), scene.x1.size());
}

// A scene 40 to 80 baselines away (2 cm at 0.8 to 1.6 m): cv::recoverPose's default distance
// limit of 50 baselines must not drop its points.
TEST(TwoViewMotionTest, DistantSceneStillGivesTheEssentialMotion) {
  std::mt19937 rng(23);
  std::vector<double> translation_errors;
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Eigen::Isometry3d c1Mc2 = RandomMotion(rng, 0.02, 0.02);
    const Scene scene = MakeScene(rng, c1Mc2, 200, UniformDepth(0.8, 1.6), 0.5);
    const TwoViewMotion motion = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
    ASSERT_EQ(motion.model, TwoViewModel::kEssential) << motion.reason;
    EXPECT_GT(motion.inliers.size(), 0.9 * scene.x1.size()) << motion.reason;
    translation_errors.push_back(TranslationDirectionError(motion, c1Mc2));
  }
  Report("distant scene: median translation direction error", Median(translation_errors) / kDegree,
         "deg");
  EXPECT_LT(Median(translation_errors), 5.0 * kDegree);
}

// Camera 2 translated by 1 mm with the scene at about 0.6 m: no image shows the translation.
TEST(TwoViewMotionTest, NearPureRotationTakesTheRotationPath) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    Eigen::Isometry3d c1Mc2 = RandomMotion(rng);
    c1Mc2.translation() = 0.001 * RandomUnitVector(rng);
    const Scene scene = MakeScene(rng, c1Mc2, 200, UniformDepth(0.5, 0.7), 0.5);
    const TwoViewMotion motion = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
    ASSERT_EQ(motion.model, TwoViewModel::kHomographyRotation) << motion.reason;
    EXPECT_EQ(motion.c1Mc2.translation(), Eigen::Vector3d::Zero());
    // The rotation absorbs the sideways part of the translation, 1 mm / 0.6 m = 0.1 deg.
    EXPECT_LT(RotationError(motion, c1Mc2), 0.2 * kDegree) << motion.reason;
  }
}

bool PlaneSolutionMatches(const PlaneSolution& solution, const Eigen::Isometry3d& c1Mc2,
                          const Eigen::Vector3d& normal_c1) {
  return RotationErrorRad(solution.c1Mc2.linear(), c1Mc2.linear()) < 1.0 * kDegree &&
         AngleBetween(solution.c1Mc2.translation(), c1Mc2.translation()) < 6.0 * kDegree &&
         AngleBetween(solution.plane_normal_c1, normal_c1) < 6.0 * kDegree;
}

// A plane 0.6 m away, tilted by 25 deg, seen by a camera that moves mostly sideways by 5-10 cm,
// with 20 % outliers.
TEST(TwoViewMotionTest, PlanarSceneGivesThePlaneAndThePhysicalMotion) {
  std::mt19937 rng(18);
  std::vector<double> rotation_errors;
  std::vector<double> translation_errors;
  std::vector<double> normal_errors;
  int trials = 0;
  int chosen_right = 0;
  int ambiguous = 0;
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    Eigen::Isometry3d c1Mc2 = RandomMotion(rng);
    // Sideways: the translation within about 30 deg of camera 1's image plane.
    Eigen::Vector3d direction = RandomUnitVector(rng);
    direction.z() *= 0.5;
    c1Mc2.translation() = c1Mc2.translation().norm() * direction.normalized();
    const Eigen::Vector3d tilt_axis(std::cos(trial), std::sin(trial), 0.0);
    const Eigen::Vector3d normal_c1 =
        Eigen::AngleAxisd(25.0 * kDegree, tilt_axis) * Eigen::Vector3d::UnitZ();
    const double distance_m = 0.6;
    const Scene scene = MakeScene(rng, c1Mc2, 200, PlaneDepth(normal_c1, distance_m), 0.5, 0.2);
    const TwoViewMotion motion = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
    ASSERT_EQ(motion.model, TwoViewModel::kHomographyPlane) << motion.reason;
    ++trials;
    EXPECT_LT(motion.gric_homography, motion.gric_essential) << motion.reason;
    EXPECT_LT(motion.gric_homography, motion.gric_rotation) << motion.reason;
    EXPECT_NEAR(motion.c1Mc2.translation().norm(), 1.0, 1e-12);
    EXPECT_NEAR(motion.plane_normal_c1.norm(), 1.0, 1e-12);
    EXPECT_LE(motion.plane_alternatives.size(), 1u);
    if (!motion.plane_alternatives.empty()) {
      ++ambiguous;
      EXPECT_NE(motion.reason.find("ambiguous"), std::string::npos) << motion.reason;
    }
    PlaneSolution chosen;
    chosen.c1Mc2 = motion.c1Mc2;
    chosen.plane_normal_c1 = motion.plane_normal_c1;
    chosen.plane_distance = motion.plane_distance;
    // The physical solution is the chosen one or, when the images cannot tell, the alternative.
    bool found = PlaneSolutionMatches(chosen, c1Mc2, normal_c1);
    for (const PlaneSolution& alternative : motion.plane_alternatives) {
      found = found || PlaneSolutionMatches(alternative, c1Mc2, normal_c1);
    }
    EXPECT_TRUE(found) << motion.reason;
    if (!PlaneSolutionMatches(chosen, c1Mc2, normal_c1)) continue;
    ++chosen_right;
    const double translation_m = c1Mc2.translation().norm();
    EXPECT_NEAR(motion.plane_distance, distance_m / translation_m, 0.1 * distance_m / translation_m)
        << motion.reason;
    rotation_errors.push_back(RotationError(motion, c1Mc2));
    translation_errors.push_back(TranslationDirectionError(motion, c1Mc2));
    normal_errors.push_back(AngleBetween(motion.plane_normal_c1, normal_c1));
  }
  Report("plane: trials", trials, "");
  Report("plane: ambiguous trials", ambiguous, "");
  Report("plane: physical solution chosen", chosen_right, "trials");
  Report("plane: median rotation error", Median(rotation_errors) / kDegree, "deg");
  Report("plane: median translation direction error", Median(translation_errors) / kDegree, "deg");
  Report("plane: median normal error", Median(normal_errors) / kDegree, "deg");
  EXPECT_GE(chosen_right, 18);
  EXPECT_LT(Median(rotation_errors), 0.25 * kDegree);
  EXPECT_LT(Median(translation_errors), 2.0 * kDegree);
  EXPECT_LT(Median(normal_errors), 1.5 * kDegree);
}

TEST(TwoViewMotionTest, ExactPlanarSceneIsRecoveredToRounding) {
  std::mt19937 rng(19);
  Eigen::Isometry3d c1Mc2 = Eigen::Isometry3d::Identity();
  c1Mc2.linear() = Eigen::AngleAxisd(15.0 * kDegree, Eigen::Vector3d(0.2, 1.0, 0.1).normalized())
                       .toRotationMatrix();
  c1Mc2.translation() = Eigen::Vector3d(0.08, -0.02, 0.01);
  const Eigen::Vector3d normal_c1 = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const Scene scene = MakeScene(rng, c1Mc2, 100, PlaneDepth(normal_c1, 0.7), 0.0);
  const TwoViewMotion motion = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
  ASSERT_EQ(motion.model, TwoViewModel::kHomographyPlane) << motion.reason;
  EXPECT_LT(RotationError(motion, c1Mc2), 1e-9) << motion.reason;
  EXPECT_LT(TranslationDirectionError(motion, c1Mc2), 1e-9) << motion.reason;
  EXPECT_LT(AngleBetween(motion.plane_normal_c1, normal_c1), 1e-9) << motion.reason;
  EXPECT_NEAR(motion.plane_distance, 0.7 / c1Mc2.translation().norm(), 1e-8);
  // Here the other decomposition's plane would put some points behind camera 1.
  EXPECT_TRUE(motion.plane_alternatives.empty()) << motion.reason;
}

TEST(TwoViewMotionTest, TooFewCorrespondencesAreUnusable) {
  std::mt19937 rng(20);
  const Eigen::Isometry3d c1Mc2 = RandomMotion(rng);
  const Scene scene = MakeScene(rng, c1Mc2, 20, UniformDepth(0.4, 1.0), 0.5);
  const TwoViewMotion motion = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
  EXPECT_EQ(motion.model, TwoViewModel::kUnusable);
  EXPECT_FALSE(motion.usable());
  EXPECT_NE(motion.reason.find("20 correspondences"), std::string::npos) << motion.reason;
  EXPECT_TRUE(motion.inliers.empty());

  const TwoViewMotion empty = EstimateTwoViewMotion({}, {}, Options());
  EXPECT_EQ(empty.model, TwoViewModel::kUnusable);
}

TEST(TwoViewMotionTest, UnrelatedPointsAreUnusable) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> field(-kHalfField1, kHalfField1);
  std::vector<Eigen::Vector2d> x1;
  std::vector<Eigen::Vector2d> x2;
  for (int i = 0; i < 200; ++i) {
    x1.push_back({field(rng), field(rng)});
    x2.push_back({field(rng), field(rng)});
  }
  const TwoViewMotion motion = EstimateTwoViewMotion(x1, x2, Options());
  EXPECT_EQ(motion.model, TwoViewModel::kUnusable) << motion.reason;
  EXPECT_NE(motion.reason.find("min_inliers"), std::string::npos) << motion.reason;
  EXPECT_EQ(motion.c1Mc2.matrix(), Eigen::Matrix4d::Identity());

  // All points equal: every solver is degenerate, and the answer says so without throwing.
  const std::vector<Eigen::Vector2d> same(50, Eigen::Vector2d(0.1, 0.2));
  EXPECT_EQ(EstimateTwoViewMotion(same, same, Options()).model, TwoViewModel::kUnusable);
}

TEST(TwoViewMotionTest, SameSeedGivesTheSameAnswer) {
  std::mt19937 rng(22);
  const Eigen::Isometry3d c1Mc2 = RandomMotion(rng);
  const Scene scene = MakeScene(rng, c1Mc2, 200, UniformDepth(0.4, 1.0), 0.5, 0.3);
  const TwoViewMotion first = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
  const TwoViewMotion second = EstimateTwoViewMotion(scene.x1, scene.x2, Options());
  EXPECT_EQ(first.c1Mc2.matrix(), second.c1Mc2.matrix());
  EXPECT_EQ(first.inliers, second.inliers);
  EXPECT_EQ(first.reason, second.reason);
}

TEST(TwoViewMotionTest, MalformedInputThrows) {
  const std::vector<Eigen::Vector2d> three(3, Eigen::Vector2d(0.1, 0.1));
  const std::vector<Eigen::Vector2d> two(2, Eigen::Vector2d(0.1, 0.1));
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { EstimateTwoViewMotion(three, two); },
                                                        "3 points in image 1 but 2 in image 2"));
  std::vector<Eigen::Vector2d> with_nan = three;
  with_nan[1].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { EstimateTwoViewMotion(three, with_nan); }, "correspondence 1 (0-based)"));
  TwoViewOptions options;
  options.focal_px = 0.0;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { EstimateTwoViewMotion(three, three, options); }, "focal_px"));
  options = TwoViewOptions();
  options.ransac_confidence = 1.0;
  options.min_inliers = 4;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { EstimateTwoViewMotion(three, three, options); }, "ransac_confidence"));
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { EstimateTwoViewMotion(three, three, options); }, "min_inliers"));
}

TEST(TwoViewMotionTest, ModelNames) {
  EXPECT_STREQ(TwoViewModelName(TwoViewModel::kEssential), "essential");
  EXPECT_STREQ(TwoViewModelName(TwoViewModel::kHomographyRotation), "homography-rotation");
  EXPECT_STREQ(TwoViewModelName(TwoViewModel::kHomographyPlane), "homography-plane");
  EXPECT_STREQ(TwoViewModelName(TwoViewModel::kUnusable), "unusable");
}

}  // namespace
}  // namespace eyeloop::autocalib
