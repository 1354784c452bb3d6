#include "sim/scene_camera.h"

#include "core/input_error.h"
#include "core/units.h"
#include "vision/camera_intrinsics.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace eyeloop::sim {
namespace {

// The camera looking straight at the scene from distance `distance_m` along z of w
// (cRw = diag(1, -1, -1), camera centre at w-point (0, 0, distance_m)), then orbited about the
// y axis of w through the w-point (0, 0, pivot_z) by `orbit_rad` (positive: the camera moves
// towards +x of w) and turned about its own optical axis by `roll_rad`.
Eigen::Isometry3d OrbitPose(double distance_m, double orbit_rad, double roll_rad = 0.0,
                            double pivot_z = 0.0) {
  Eigen::Isometry3d cMw_straight = Eigen::Isometry3d::Identity();
  cMw_straight.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal().toDenseMatrix();
  cMw_straight.translation() = Eigen::Vector3d(0.0, 0.0, distance_m - pivot_z);
  // w' is w turned about the pivot's y axis: the camera sees the scene turned the other way.
  Eigen::Isometry3d wMpivot = Eigen::Isometry3d::Identity();
  wMpivot.translation() = Eigen::Vector3d(0.0, 0.0, pivot_z);
  const Eigen::Isometry3d pivotMw = wMpivot.inverse();
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(-orbit_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Eigen::Isometry3d roll = Eigen::Isometry3d::Identity();
  roll.linear() = Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return roll * cMw_straight * turn * pivotMw;
}

vision::CameraIntrinsics Intrinsics(const SceneCameraOptions& camera) {
  return vision::MakeIntrinsicsWithoutDistortion(camera.px, camera.py, camera.u0, camera.v0);
}

cv::Mat ToMat(const vision::GrayImage& image) {
  return cv::Mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()))
      .clone();
}

::testing::AssertionResult ThrowsNaming(const std::function<void()>& make,
                                        const std::string& option) {
  try {
    make();
  } catch (const InputError& error) {
    if (std::string(error.what()).find(option) != std::string::npos) {
      return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure() << "message \"" << error.what() << "\" lacks " << option;
  }
  return ::testing::AssertionFailure() << "no InputError for " << option;
}

TEST(SceneCameraTest, RejectsBadOptionsNamingThem) {
  const TexturedScene scene = MakePlanarScene();
  const auto camera_with = [&](const std::function<void(SceneCameraOptions&)>& change) {
    return [&scene, change]() {
      SceneCameraOptions options;
      change(options);
      SceneCamera camera(options, scene);
    };
  };
  EXPECT_TRUE(ThrowsNaming(camera_with([](SceneCameraOptions& o) { o.width = 0; }), "width"));
  EXPECT_TRUE(ThrowsNaming(camera_with([](SceneCameraOptions& o) { o.px = -1.0; }), "px"));
  EXPECT_TRUE(ThrowsNaming(camera_with([](SceneCameraOptions& o) { o.v0 = NAN; }), "v0"));
  EXPECT_TRUE(ThrowsNaming(camera_with([](SceneCameraOptions& o) { o.noise_grey_levels = -1.0; }),
                           "noise_grey_levels"));
  EXPECT_TRUE(
      ThrowsNaming(camera_with([](SceneCameraOptions& o) { o.background_grey_level = 300.0; }),
                   "background_grey_level"));
  EXPECT_TRUE(ThrowsNaming(camera_with([](SceneCameraOptions& o) { o.samples_per_pixel = 0; }),
                           "samples_per_pixel"));

  const auto scene_with = [](const std::function<void(SceneOptions&)>& change) {
    return [change]() {
      SceneOptions options = PlanarSceneOptions();
      change(options);
      TexturedScene scene(options);
    };
  };
  EXPECT_TRUE(ThrowsNaming(scene_with([](SceneOptions& o) { o.patches.clear(); }), "patches"));
  EXPECT_TRUE(ThrowsNaming(scene_with([](SceneOptions& o) { o.smallest_feature_m = 0.0; }),
                           "smallest_feature_m"));
  EXPECT_TRUE(ThrowsNaming(scene_with([](SceneOptions& o) { o.smallest_feature_m = 1e-5; }),
                           "smallest_feature_m"));
  EXPECT_TRUE(ThrowsNaming(scene_with([](SceneOptions& o) { o.largest_feature_m = 0.001; }),
                           "largest_feature_m"));
  EXPECT_TRUE(ThrowsNaming(scene_with([](SceneOptions& o) { o.coverage = 0.0; }), "coverage"));
  EXPECT_TRUE(ThrowsNaming(scene_with([](SceneOptions& o) { o.light_grey_level = 10.0; }),
                           "light_grey_level"));
  EXPECT_TRUE(ThrowsNaming(scene_with([](SceneOptions& o) { o.patches[0].width_m = 0.0; }),
                           "patches[0]: width_m"));
  EXPECT_TRUE(
      ThrowsNaming(scene_with([](SceneOptions& o) { o.patches[0].wMp.linear()(0, 1) = 0.5; }),
                   "patches[0]: the rotation of wMp"));

  SceneCamera camera(SceneCameraOptions(), scene);
  Eigen::Isometry3d bad = OrbitPose(0.6, 0.0);
  bad.translation().x() = NAN;
  EXPECT_THROW(camera.Render(bad), InputError);
  EXPECT_THROW(camera.PointSeenAt(bad, 1.0, 2.0), InputError);
  EXPECT_THROW(scene.TextureGreyLevel(1, 0.0, 0.0), InputError);
}

TEST(SceneCameraTest, PointSeenAtProjectsToItsPixelOnTheExpectedPatch) {
  const SceneCameraOptions options;
  const SceneCamera camera(options, MakeLayeredScene());
  const vision::CameraIntrinsics intrinsics = Intrinsics(options);

  // Straight in front, 0.6 m away: the image centre sees the wall, 0.8 m away, and box B's front
  // face centre, w-point (0.10, -0.085, 0.2), is seen 0.4 m away at pixel (470, 367.5).
  const Eigen::Isometry3d straight = OrbitPose(0.6, 0.0);
  const auto centre = camera.PointSeenAt(straight, 320.0, 240.0);
  ASSERT_TRUE(centre.has_value());
  EXPECT_LT((*centre - Eigen::Vector3d(0.0, 0.0, 0.8)).norm(), 1e-12);
  const auto box_b = camera.PointSeenAt(straight, 470.0, 367.5);
  ASSERT_TRUE(box_b.has_value());
  EXPECT_LT((*box_b - Eigen::Vector3d(0.10, 0.085, 0.4)).norm(), 1e-12);

  // Anywhere, at any pose: the point is on a patch (z = 0 of its frame, inside its rectangle)
  // and projects back to its pixel.
  const std::vector<Eigen::Isometry3d> poses = {straight, OrbitPose(0.6, 15.0 * kDegree, 0.3),
                                                OrbitPose(0.5, -25.0 * kDegree, -0.2)};
  const SceneOptions& scene = camera.scene().options();
  int seen = 0;
  for (const Eigen::Isometry3d& cMw : poses) {
    for (double v = 0.25; v < options.height; v += 37.0) {
      for (double u = 0.75; u < options.width; u += 41.0) {
        const auto c_p = camera.PointSeenAt(cMw, u, v);
        if (!c_p) continue;
        ++seen;
        const Eigen::Vector2d uv = vision::ProjectToPixel(intrinsics, *c_p);
        EXPECT_LT((uv - Eigen::Vector2d(u, v)).norm(), 1e-9) << "pixel " << u << ", " << v;
        const Eigen::Vector3d w_p = cMw.inverse() * *c_p;
        bool on_a_patch = false;
        for (const ScenePatch& patch : scene.patches) {
          const Eigen::Vector3d p_p = patch.wMp.inverse() * w_p;
          on_a_patch = on_a_patch || (std::abs(p_p.z()) < 1e-12 &&
                                      std::abs(p_p.x()) <= 0.5 * patch.width_m + 1e-12 &&
                                      std::abs(p_p.y()) <= 0.5 * patch.height_m + 1e-12);
        }
        EXPECT_TRUE(on_a_patch) << "pixel " << u << ", " << v;
      }
    }
  }
  EXPECT_EQ(seen, 3 * 13 * 16);  // the wall fills every view
}

// With one ray per pixel and no noise, each pixel is the texture of the patch that
// TexturedScene::Intersect finds on the ray through its centre (another code path than
// rendering), or the background for a back face.
TEST(SceneCameraTest, PixelsShowTheNearestPatchsTexture) {
  SceneCameraOptions options;
  options.samples_per_pixel = 1;
  options.noise_grey_levels = 0.0;
  options.background_grey_level = 77.0;
  SceneCamera camera(options, MakeLayeredScene(5));
  const TexturedScene& scene = camera.scene();
  for (const Eigen::Isometry3d& cMw :
       {OrbitPose(0.6, 20.0 * kDegree, 0.1), OrbitPose(0.7, -30.0 * kDegree, -0.3, -0.1)}) {
    const vision::GrayImage image = camera.Render(cMw);
    const Eigen::Isometry3d wMc = cMw.inverse();
    int mismatches = 0;
    int back_faces = 0;
    std::vector<int> pixels_of_patch(static_cast<size_t>(scene.patch_count()), 0);
    for (int v = 0; v < image.height; ++v) {
      for (int u = 0; u < image.width; ++u) {
        const Eigen::Vector3d c_direction((u - options.u0) / options.px,
                                          (v - options.v0) / options.py, 1.0);
        const auto hit = scene.Intersect(wMc.translation(), wMc.linear() * c_direction);
        double expected = options.background_grey_level;
        if (hit && hit->front_face) {
          const ScenePatch& patch = scene.options().patches[static_cast<size_t>(hit->patch)];
          const Eigen::Vector3d p_p = patch.wMp.inverse() * hit->w_p;
          expected = scene.TextureGreyLevel(hit->patch, p_p.x(), p_p.y());
          ++pixels_of_patch[static_cast<size_t>(hit->patch)];
        } else if (hit) {
          ++back_faces;
        }
        mismatches += image.pixels[static_cast<size_t>(v * image.width + u)] !=
                      static_cast<std::uint8_t>(std::lround(expected));
      }
    }
    // Rays on a shape's or patch's edge may go either way by rounding.
    EXPECT_LT(mismatches, 30);
    // The boxes' front faces and the panels hide parts of the wall and are seen themselves.
    for (const int k : {1, 6, 11, 12}) EXPECT_GT(pixels_of_patch[k], 1000) << "patch " << k;
    std::printf("mismatches %d, back faces %d, wall pixels %d\n", mismatches, back_faces,
                pixels_of_patch[0]);
  }
}

// Through a strongly distorted lens (k1 = -0.3, as eyeloop's servo tests use) each pixel shows
// the scene where its ray, undistorted by the lens model, meets it; the points seen project back
// through the model to their pixels; a model that folds over inside the image is refused.
TEST(SceneCameraTest, ALensBendsTheRaysAsItsModelSays) {
  SceneCameraOptions options;
  options.samples_per_pixel = 1;
  options.noise_grey_levels = 0.0;
  options.background_grey_level = 77.0;
  options.distortion.model = vision::DistortionModel::kRadialTangential;
  options.distortion.coefficients = {-0.3, 0.08, 0.001, -0.0005, 0.0};
  SceneCamera camera(options, MakeLayeredScene(5));
  vision::CameraIntrinsics intrinsics = Intrinsics(options);
  intrinsics.distortion = options.distortion;
  const TexturedScene& scene = camera.scene();
  const Eigen::Isometry3d cMw = OrbitPose(0.6, 20.0 * kDegree, 0.1);
  const vision::GrayImage image = camera.Render(cMw);
  const Eigen::Isometry3d wMc = cMw.inverse();
  int mismatches = 0, points_seen = 0;
  double worst_reprojection_px = 0.0;
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const Eigen::Vector2d xy = vision::PixelToNormalized(intrinsics, Eigen::Vector2d(u, v));
      ASSERT_TRUE(xy.allFinite()) << "pixel " << u << ", " << v;
      const auto hit =
          scene.Intersect(wMc.translation(), wMc.linear() * Eigen::Vector3d(xy.x(), xy.y(), 1.0));
      double expected = options.background_grey_level;
      if (hit && hit->front_face) {
        const ScenePatch& patch = scene.options().patches[static_cast<size_t>(hit->patch)];
        const Eigen::Vector3d p_p = patch.wMp.inverse() * hit->w_p;
        expected = scene.TextureGreyLevel(hit->patch, p_p.x(), p_p.y());
      }
      mismatches += image.pixels[static_cast<size_t>(v * image.width + u)] !=
                    static_cast<std::uint8_t>(std::lround(expected));
      if (u % 37 == 0 && v % 29 == 0) {
        // The lens widens the view: the corners' rays may pass the scene's wall.
        const auto c_p = camera.PointSeenAt(cMw, u, v);
        if (!c_p) continue;
        ++points_seen;
        worst_reprojection_px =
            std::max(worst_reprojection_px,
                     (vision::ProjectToPixel(intrinsics, *c_p) - Eigen::Vector2d(u, v)).norm());
      }
    }
  }
  // Rays on an edge may go either way by rounding (the lens's rays are kept in floats).
  EXPECT_LT(mismatches, 60);
  EXPECT_GT(points_seen, 250);  // of 18 x 17
  EXPECT_LT(worst_reprojection_px, 1e-6);
  // Not the pinhole image: the lens moves the image's corners by tens of pixels.
  SceneCameraOptions pinhole = options;
  pinhole.distortion = {};
  EXPECT_NE(SceneCamera(pinhole, MakeLayeredScene(5)).Render(cMw).pixels, image.pixels);

  SceneCameraOptions folding = options;
  folding.distortion.coefficients = {-2.0, 0.0, 0.0, 0.0, 0.0};
  EXPECT_THROW(SceneCamera(folding, MakeLayeredScene(5)), InputError);
}

TEST(SceneCameraTest, ANearerPatchHidesAFartherOneWhateverTheirOrder) {
  SceneOptions options;
  ScenePatch wall;
  wall.wMp.translation() = Eigen::Vector3d(0.0, 0.0, -0.2);
  wall.width_m = 1.0;
  wall.height_m = 1.0;
  wall.texture_seed = 3;
  ScenePatch card = wall;
  card.wMp.translation() = Eigen::Vector3d(0.05, 0.0, 0.1);
  card.width_m = 0.2;
  card.height_m = 0.1;
  card.texture_seed = 4;
  SceneCameraOptions camera_options;
  camera_options.noise_grey_levels = 0.0;
  options.patches = {wall, card};
  SceneCamera wall_first(camera_options, TexturedScene(options));
  options.patches = {card, wall};
  SceneCamera card_first(camera_options, TexturedScene(options));
  const Eigen::Isometry3d cMw = OrbitPose(0.6, 10.0 * kDegree);
  EXPECT_EQ(wall_first.Render(cMw).pixels, card_first.Render(cMw).pixels);
  // The card's centre is seen 0.5 m away, in front of the wall.
  const Eigen::Vector3d c_card = cMw * card.wMp.translation();
  const Eigen::Vector2d uv = vision::ProjectToPixel(Intrinsics(camera_options), c_card);
  for (const SceneCamera* camera : {&wall_first, &card_first}) {
    const auto c_p = camera->PointSeenAt(cMw, uv.x(), uv.y());
    ASSERT_TRUE(c_p.has_value());
    EXPECT_LT((*c_p - c_card).norm(), 1e-12);
  }
  // Without the card, the wall is seen there, farther.
  options.patches = {wall};
  const SceneCamera wall_only(camera_options, TexturedScene(options));
  const auto c_wall = wall_only.PointSeenAt(cMw, uv.x(), uv.y());
  ASSERT_TRUE(c_wall.has_value());
  EXPECT_GT(c_wall->z(), c_card.z() + 0.25);
}

// Seen from behind, a patch hides what is behind it and shows no texture: behind the wall,
// looking at its back, the camera sees only the background.
TEST(SceneCameraTest, BackFacesHideButAreNotTextured) {
  SceneCameraOptions options;
  options.noise_grey_levels = 0.0;
  options.background_grey_level = 50.0;
  SceneCamera camera(options, MakeLayeredScene());
  Eigen::Isometry3d cMw = Eigen::Isometry3d::Identity();  // optical axis along +z of w
  cMw.translation() = Eigen::Vector3d(0.0, 0.0, 0.8);     // camera centre at w (0, 0, -0.8)
  const vision::GrayImage image = camera.Render(cMw);
  EXPECT_EQ(image.pixels, std::vector<std::uint8_t>(image.pixels.size(), 50));
  const auto c_p = camera.PointSeenAt(cMw, 320.0, 240.0);
  ASSERT_TRUE(c_p.has_value());
  EXPECT_LT((*c_p - Eigen::Vector3d(0.0, 0.0, 0.6)).norm(), 1e-12);
  const auto hit =
      camera.scene().Intersect(Eigen::Vector3d(0.0, 0.0, -0.8), Eigen::Vector3d(0.0, 0.0, 1.0));
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->patch, 0);
  EXPECT_FALSE(hit->front_face);
  // In front of the scene but looking away from it, nothing is hit.
  cMw.translation() = Eigen::Vector3d(0.0, 0.0, -0.6);  // camera centre at w (0, 0, 0.6)
  EXPECT_FALSE(camera.PointSeenAt(cMw, 320.0, 240.0).has_value());
  EXPECT_EQ(camera.Render(cMw).pixels, image.pixels);
}

// The local standard deviation over 8 x 8 blocks: the texture has contrast everywhere.
TEST(SceneCameraTest, ImagesAreTexturedAndSeeded) {
  SceneCameraOptions options;
  const TexturedScene scene = MakeLayeredScene();  // copies share the textures
  SceneCamera camera(options, scene);
  const Eigen::Isometry3d cMw = OrbitPose(0.6, 5.0 * kDegree);
  const vision::GrayImage image = camera.Render(cMw);
  std::vector<double> deviations;
  for (int v = 0; v + 8 <= image.height; v += 8) {
    for (int u = 0; u + 8 <= image.width; u += 8) {
      double sum = 0.0, sum_squares = 0.0;
      for (int j = v; j < v + 8; ++j) {
        for (int i = u; i < u + 8; ++i) {
          const double value = image.pixels[static_cast<size_t>(j * image.width + i)];
          sum += value;
          sum_squares += value * value;
        }
      }
      deviations.push_back(std::sqrt(std::max(0.0, sum_squares / 64 - (sum / 64) * (sum / 64))));
    }
  }
  std::sort(deviations.begin(), deviations.end());
  const double tenth = deviations[deviations.size() / 10];
  const double median = deviations[deviations.size() / 2];
  std::printf("8x8 block grey-level deviation: 10th percentile %.1f, median %.1f\n", tenth, median);
  EXPECT_GT(tenth, 10.0);
  EXPECT_GT(median, 30.0);

  // Same options, same images; another seed, another noise; no noise, the pose alone.
  SceneCamera same(options, scene);
  EXPECT_EQ(image.pixels, same.Render(cMw).pixels);
  options.seed = 2;
  SceneCamera other_noise(options, scene);
  EXPECT_NE(image.pixels, other_noise.Render(cMw).pixels);
  options.noise_grey_levels = 0.0;
  SceneCamera noiseless(options, scene);
  options.seed = 3;
  SceneCamera noiseless_other(options, scene);
  EXPECT_EQ(noiseless.Render(cMw).pixels, noiseless_other.Render(cMw).pixels);
  // Another scene seed, another texture.
  SceneCamera other_texture(options, MakeLayeredScene(2));
  EXPECT_NE(noiseless.Render(cMw).pixels, other_texture.Render(cMw).pixels);
}

int SiftKeypoints(const vision::GrayImage& image) {
  std::vector<cv::KeyPoint> keypoints;
  cv::SIFT::create()->detect(ToMat(image), keypoints);
  return static_cast<int>(keypoints.size());
}

// The texture has corners and blobs at the scales SIFT sees from 0.4 m to 1.0 m.
TEST(SceneCameraTest, SiftFindsHundredsOfKeypointsFromNearAndFar) {
  SceneCamera camera(SceneCameraOptions(), MakePlanarScene());
  for (const double distance_m : {0.4, 1.0}) {
    const int keypoints = SiftKeypoints(camera.Render(OrbitPose(distance_m, 10.0 * kDegree)));
    std::printf("planar scene %.1f m away: %d SIFT keypoints\n", distance_m, keypoints);
    EXPECT_GE(keypoints, 300) << distance_m << " m";
  }
}

struct MatchFigures {
  int keypoints_first = 0;
  int keypoints_second = 0;
  int matches = 0;
  int visible = 0;     // matches whose first-view point is seen, not hidden, in view two
  int within_1px = 0;  // of the visible matches
  double median_error_px = 0.0;
};

// SIFT on two views; each match of the ratio test is checked against the truth: the point seen
// through the first keypoint, projected into the second view.
MatchFigures MatchViews(SceneCamera& camera, const Eigen::Isometry3d& cMw_first,
                        const Eigen::Isometry3d& cMw_second) {
  const cv::Mat first = ToMat(camera.Render(cMw_first));
  const cv::Mat second = ToMat(camera.Render(cMw_second));
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  std::vector<cv::KeyPoint> keypoints_first, keypoints_second;
  cv::Mat descriptors_first, descriptors_second;
  sift->detectAndCompute(first, cv::noArray(), keypoints_first, descriptors_first);
  sift->detectAndCompute(second, cv::noArray(), keypoints_second, descriptors_second);
  MatchFigures figures;
  figures.keypoints_first = static_cast<int>(keypoints_first.size());
  figures.keypoints_second = static_cast<int>(keypoints_second.size());
  if (keypoints_first.empty() || keypoints_second.empty()) return figures;
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> candidates;
  matcher.knnMatch(descriptors_first, descriptors_second, candidates, 2);
  const vision::CameraIntrinsics intrinsics = Intrinsics(camera.options());
  const Eigen::Isometry3d cMc_second_first = cMw_second * cMw_first.inverse();
  std::vector<double> errors;
  for (const std::vector<cv::DMatch>& pair : candidates) {
    if (pair.size() < 2 || pair[0].distance > 0.8f * pair[1].distance) continue;
    ++figures.matches;
    const cv::Point2f& kp1 = keypoints_first[static_cast<size_t>(pair[0].queryIdx)].pt;
    const cv::Point2f& kp2 = keypoints_second[static_cast<size_t>(pair[0].trainIdx)].pt;
    const auto c1_p = camera.PointSeenAt(cMw_first, kp1.x, kp1.y);
    if (!c1_p) continue;
    const Eigen::Vector3d c2_p = cMc_second_first * *c1_p;
    const Eigen::Vector2d expected = vision::ProjectToPixel(intrinsics, c2_p);
    const auto c2_seen = camera.PointSeenAt(cMw_second, expected.x(), expected.y());
    if (!c2_seen || (*c2_seen - c2_p).norm() > 1e-3) continue;
    ++figures.visible;
    const double error = (expected - Eigen::Vector2d(kp2.x, kp2.y)).norm();
    figures.within_1px += error < 1.0;
    errors.push_back(error);
  }
  if (!errors.empty()) {
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    figures.median_error_px = errors[errors.size() / 2];
  }
  return figures;
}

void PrintFigures(const char* what, const MatchFigures& figures) {
  std::printf(
      "%s: keypoints %d and %d, ratio-test matches %d, visible %d, within 1 px %d (%.1f %%), "
      "median error %.3f px\n",
      what, figures.keypoints_first, figures.keypoints_second, figures.matches, figures.visible,
      figures.within_1px, 100.0 * figures.within_1px / std::max(1, figures.visible),
      figures.median_error_px);
}

// What matters for autocalibration from images: SIFT finds many keypoints, and matches between
// two views 10 degrees apart are right (they agree with the true geometry within a pixel).
TEST(SceneCameraTest, SiftMatchesAgreeWithTheTrueGeometry) {
  SceneCamera camera(SceneCameraOptions(), MakeLayeredScene());
  const MatchFigures layered =
      MatchViews(camera, OrbitPose(0.6, -5.0 * kDegree), OrbitPose(0.6, 5.0 * kDegree, 0.05));
  PrintFigures("layered scene, 10 degrees apart", layered);
  EXPECT_GE(layered.keypoints_first, 300);
  EXPECT_GE(layered.keypoints_second, 300);
  EXPECT_GE(layered.visible, 200);
  EXPECT_GE(layered.within_1px, 0.9 * layered.visible);
  EXPECT_GE(layered.within_1px, 0.6 * layered.matches);
  EXPECT_LT(layered.median_error_px, 0.3);

  SceneCamera planar_camera(SceneCameraOptions(), MakePlanarScene());
  const MatchFigures planar =
      MatchViews(planar_camera, OrbitPose(0.6, 0.0), OrbitPose(0.7, 10.0 * kDegree, -0.1));
  PrintFigures("planar scene, 10 degrees apart", planar);
  EXPECT_GE(planar.keypoints_first, 300);
  EXPECT_GE(planar.visible, 200);
  EXPECT_GE(planar.within_1px, 0.9 * planar.visible);
  EXPECT_LT(planar.median_error_px, 0.3);
}

TEST(SceneCameraTest, AChessboardPatchAlternatesItsGreyLevelsBySquare) {
  const TexturedScene scene(ChessboardSceneOptions());
  ASSERT_EQ(scene.patch_count(), 1);
  const SceneOptions& options = scene.options();
  const double half_width = 0.5 * options.patches[0].width_m;
  const double half_height = 0.5 * options.patches[0].height_m;
  EXPECT_NEAR(half_width, 0.36, 1e-15);
  EXPECT_NEAR(half_height, 0.27, 1e-15);
  for (int column = 0; column < 36; ++column) {
    for (int row = 0; row < 27; ++row) {
      // The centre of square (column, row), counted from the corner (-half_width, -half_height).
      const double x = -half_width + 0.02 * (column + 0.5);
      const double y = -half_height + 0.02 * (row + 0.5);
      const double expected =
          (column + row) % 2 == 0 ? options.dark_grey_level : options.light_grey_level;
      ASSERT_EQ(scene.TextureGreyLevel(0, x, y), expected) << column << ", " << row;
    }
  }
  SceneOptions bad = ChessboardSceneOptions();
  bad.patches[0].chessboard_square_m = -0.02;
  EXPECT_TRUE(ThrowsNaming([&] { TexturedScene{bad}; }, "chessboard_square_m"));
}

TEST(SceneCameraTest, TheFeaturePoorSceneIsSixSmallSquaresOnTheLayers) {
  const SceneOptions options = FeaturePoorSceneOptions(3);
  ASSERT_EQ(options.patches.size(), 6u);
  for (const ScenePatch& patch : options.patches) {
    EXPECT_EQ(patch.width_m, 0.06);
    EXPECT_EQ(patch.height_m, 0.06);
    EXPECT_EQ(patch.chessboard_square_m, 0.0);
    const Eigen::Vector3d& w_centre = patch.wMp.translation();
    EXPECT_LE(std::abs(w_centre.x()), 0.45);
    EXPECT_LE(std::abs(w_centre.y()), 0.35);
    const double layer = (w_centre.z() + 0.2) / 0.1;
    EXPECT_NEAR(layer, std::round(layer), 1e-12);
  }
  EXPECT_NE(FeaturePoorSceneOptions(4).patches[0].wMp.translation(),
            options.patches[0].wMp.translation());
  // Few keypoints: what makes the scene adverse (autocalib refuses images below 100).
  SceneCamera camera(SceneCameraOptions{}, TexturedScene(options));
  const int keypoints = SiftKeypoints(camera.Render(OrbitPose(0.6, 5.0 * kDegree)));
  std::printf("feature-poor scene 0.6 m away: %d SIFT keypoints\n", keypoints);
  EXPECT_GT(keypoints, 20);
  EXPECT_LT(keypoints, 600);
}

}  // namespace
}  // namespace eyeloop::sim
