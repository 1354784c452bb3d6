// eyeloop autocalibrate: hand-eye calibration without a target, from the images of an unknown
// static scene taken at known robot poses (Andreff et al., RR-3507, chapter 4).
#include "app/autocalibration_report.h"
#include "app/command.h"
#include "app/estimate_json.h"
#include "app/estimate_summary.h"
#include "app/export_option.h"
#include "app/image_order.h"
#include "app/intrinsics_option.h"
#include "app/option_groups.h"
#include "app/option_parser.h"
#include "app/progress_line.h"
#include "autocalib/autocalibration.h"
#include "core/file_io.h"
#include "core/input_error.h"
#include "core/json_file.h"
#include "core/units.h"
#include "io/stations_csv.h"
#include "io/visp_pose_yaml.h"
#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"

#include <filesystem>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

namespace eyeloop::app {
namespace {

// --intrinsics FILE|PX,PY,U0,V0 (app/intrinsics_option.h).
vision::CameraIntrinsics ReadIntrinsics(const std::string& text, const std::string& camera_name) {
  if (text.empty()) {
    throw InputError("--intrinsics is required (a camera intrinsics file or PX,PY,U0,V0)");
  }
  vision::IntrinsicsSelection selection;
  selection.camera_name = camera_name;
  return ParseIntrinsicsOption(text, selection);
}

std::vector<Eigen::Isometry3d> ReadRobotPoses(const std::string& input,
                                              const std::string& pattern) {
  if (input.empty()) throw InputError("--robot-poses is required (a CSV file or a folder)");
  if (std::filesystem::is_directory(input)) return io::ReadVispRobotPoseFolder(input, pattern);
  if (!pattern.empty()) {
    throw InputError("--robot-pattern names the files of a folder, and --robot-poses " + input +
                     " is not one");
  }
  return io::ReadRobotPosesCsv(input);
}

}  // namespace

int RunAutocalibrate(const Arguments& arguments) {
  std::vector<std::string> image_paths;
  std::string intrinsics_text, camera_name, poses_path, json_path, ply_path;
  std::string max_features = "4000", noise_px = "0.5", seed, max_rotation_sigma = "0.5",
              max_translation_sigma = "5", max_scale_sigma = "1", principal_point_sigma = "0.5";
  ExportOptionText exports;
  std::string robot_pattern;
  bool quiet = false;
  OptionParser parser(
      "autocalibrate --intrinsics FILE --robot-poses POSES [options] IMAGES...",
      "Estimates the hand-eye transform eMc (camera pose in the end-effector frame) without a\n"
      "calibration target: from images of any static, textured scene taken at the robot poses\n"
      "fMe (Andreff, Espiau and Horaud, INRIA RR-3507, chapter 4). SIFT features are matched\n"
      "between consecutive images; each pair's motion is read from an essential matrix or, when\n"
      "the images are related by a homography (no translation, or a planar scene: Lingrand,\n"
      "INRIA RR-3682, section 6), from the homography, the choice and its reason reported per\n"
      "pair. The sequence is chained into one reconstruction up to one scale (triangulation,\n"
      "PnP, bundle adjustment), and eMc comes out with the scale lambda: metric camera\n"
      "translation = lambda x reconstructed translation (RR-3507 eq. 4.1). When the chain breaks,\n"
      "each motion gets its own scale (eq. 4.4). When the robot only rotates, lambda is\n"
      "unobservable (4.2) and is reported so. Each camera motion is checked against the\n"
      "robot's (equal rotation angles, RR-3507 3.2.2) and left out when it breaks that. Every\n"
      "component (eMc's rotation, its translation, lambda) comes with a covariance and counts\n"
      "as determined only when its one-sigma bound is within --max-*-sigma; otherwise it is\n"
      "reported as not determined (null in the JSON), with its sigma and the reason.\n"
      "Exit codes: 0 ok (the verdict says what is determined; components not determined are\n"
      "null), 2 bad input (unreadable image, too few features, unequal numbers of images and\n"
      "poses, ...), 3 the data determine nothing (not even the rotation).");
  parser.AddPositionals("IMAGES",
                        "the image taken at each robot pose, in the poses' order (any format "
                        "OpenCV reads); names that\n      end with distinct numbers are taken in "
                        "the numbers' order (image-2.png before image-10.png)",
                        &image_paths, 0);
  AddIntrinsicsOption(parser, &intrinsics_text);
  AddCameraNameOption(parser, &camera_name);
  parser.AddOption("robot-poses", "POSES",
                   "the robot poses fMe: a CSV file with the header "
                   "fMe_tx,fMe_ty,fMe_tz,fMe_qw,fMe_qx,fMe_qy,fMe_qz\n      (metres, unit "
                   "quaternion w x y z), or a folder of ViSP pose_fPe_<i>.yaml files",
                   &poses_path);
  parser.AddOption("robot-pattern", "PATTERN",
                   "--robot-poses a folder: its pose files, one %d for the index, e.g. "
                   "'franka_pose_rPe_%d.yaml'\n      (default: the folder's one series "
                   "<prefix>pose_fPe_%d.yaml or <prefix>pose_rPe_%d.yaml)",
                   &robot_pattern);
  parser.AddOption("json", "FILE",
                   "write the result as JSON: as `eyeloop calibrate --json`, plus an "
                   "\"autocalibration\"\n      section (per-pair model and reason, per-image "
                   "placement, scale model)",
                   &json_path);
  parser.AddOption("ply", "FILE",
                   "write the reconstructed scene points as an ASCII PLY file (frame w of "
                   "their segment: the\n      camera of the image it started at; metres when "
                   "lambda is determined)",
                   &ply_path);
  AddExportOptions(parser, &exports);
  parser.AddFlag("quiet",
                 "no progress line on standard error (shown only when it is a terminal: "
                 "features, matching, two-view motions, placement, bundle adjustment)",
                 &quiet);
  parser.AddOption("max-features", "N", "SIFT keypoints kept per image", &max_features);
  parser.AddOption("noise-px", "SIGMA",
                   "image noise of a keypoint, pixels per coordinate: model selection, and "
                   "every inlier and\n      outlier threshold in proportion (3, 4 and 6 sigma)",
                   &noise_px);
  AddSeedOption(parser, &seed, "the robust estimations' random draws");
  parser.AddOption("principal-point-sigma", "PX",
                   "how well the intrinsics' principal point is known: its error turns eMc "
                   "unseen by any\n      residual, so eMc's rotation covariance includes it",
                   &principal_point_sigma);
  parser.AddOption("max-rotation-sigma", "DEG",
                   "eMc's rotation counts as determined when its one-sigma bound is within this",
                   &max_rotation_sigma);
  parser.AddOption("max-translation-sigma", "MM",
                   "eMc's translation counts as determined when its one-sigma bound is within "
                   "this",
                   &max_translation_sigma);
  parser.AddOption("max-scale-sigma", "PERCENT",
                   "lambda counts as determined when its one-sigma bound is within this",
                   &max_scale_sigma);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;
  if (image_paths.empty()) throw InputError("no IMAGES given: one image per robot pose");
  CheckExportOptions(exports);
  if (std::vector<std::string> ordered = OrderedByIndexInName(image_paths);
      ordered != image_paths) {
    std::cerr << "eyeloop autocalibrate: the images are taken in the order of the numbers their "
                 "names end with ("
              << ordered.front() << " first, " << ordered.back() << " last)\n";
    image_paths = std::move(ordered);
  }

  autocalib::AutocalibrationOptions options;
  options.features.max_features =
      static_cast<int>(ParseInteger("max-features", max_features, 100, 100000));
  const double sigma = ParseNumber("noise-px", noise_px);
  if (!(sigma > 0.0 && sigma <= 10.0)) throw InputError("--noise-px: must be in (0, 10] pixels");
  // Every pixel threshold in proportion to the noise; at 0.5 px these are the defaults.
  autocalib::ReconstructionOptions& reconstruction = options.reconstruction;
  reconstruction.two_view.noise_sigma_px = sigma;
  reconstruction.two_view.inlier_threshold_px = 3.0 * sigma;
  reconstruction.two_view.min_parallax_px = 2.0 * sigma;
  reconstruction.pnp_threshold_px = 4.0 * sigma;
  reconstruction.max_residual_px = 6.0 * sigma;
  reconstruction.bundle.huber_threshold_px = 3.0 * sigma;
  reconstruction.two_view.seed = ParseSeed(seed);
  options.calibration.subsets.seed = reconstruction.two_view.seed;
  options.principal_point_sigma_px =
      ParseNumberInRange("principal-point-sigma", principal_point_sigma, 0.0, 100.0, "px");
  autocalib::DeterminationOptions& determination = options.determination;
  determination.max_rotation_sigma_rad =
      ParseNumberInRange("max-rotation-sigma", max_rotation_sigma, 1e-6, 180.0, "deg") * kDegree;
  determination.max_translation_sigma_m =
      1e-3 * ParseNumberInRange("max-translation-sigma", max_translation_sigma, 1e-6, 1e6, "mm");
  determination.max_scale_relative_sigma =
      1e-2 * ParseNumberInRange("max-scale-sigma", max_scale_sigma, 1e-6, 1e4, "%");

  const vision::CameraIntrinsics intrinsics = ReadIntrinsics(intrinsics_text, camera_name);
  const std::vector<Eigen::Isometry3d> fMe = ReadRobotPoses(poses_path, robot_pattern);
  if (fMe.size() != image_paths.size()) {
    throw InputError(poses_path + ": " + std::to_string(fMe.size()) + " robot poses but " +
                     std::to_string(image_paths.size()) + " images: one image per robot pose");
  }
  std::vector<vision::GrayImage> images;
  for (const std::string& path : image_paths) images.push_back(vision::ReadGrayImage(path));

  ProgressLine progress(std::cerr, "eyeloop autocalibrate", ProgressLine::ForTerminal(quiet));
  options.progress = progress.Callback();
  const autocalib::AutocalibrationResult result =
      autocalib::Autocalibrate(fMe, images, intrinsics, options);
  progress.Done();
  PrintAutocalibrationReport(std::cout, result, image_paths);
  EstimateJsonContext context;
  context.scale_requested = true;
  context.station_count = static_cast<int>(images.size());
  PrintSummary(std::cout, result.estimate, context);
  if (!json_path.empty()) {
    nlohmann::ordered_json json = EstimateToJson(result.estimate, context);
    json["autocalibration"] = AutocalibrationToJson(result, image_paths);
    eyeloop::WriteFileAtomically(json_path, JsonFileText(json));
    std::cout << "wrote " << json_path << "\n";
  }
  if (!ply_path.empty()) {
    const int points =
        WriteScenePly(ply_path, result, image_paths, "eyeloop autocalibrate: scene points");
    std::cout << "wrote " << ply_path << " (" << points << " points)\n";
  }
  if (!result.estimate.IsRotationUsable()) return kExitUndetermined;
  if (!WriteExports(exports, result.estimate, false, std::cout, std::cerr)) {
    return kExitUndetermined;
  }
  return kExitOk;
}

}  // namespace eyeloop::app
