#include "app/autocalibration_demo.h"

#include "app/autocalibration_report.h"
#include "app/command.h"
#include "app/estimate_json.h"
#include "app/estimate_summary.h"
#include "autocalib/autocalibration.h"
#include "core/file_io.h"
#include "core/input_error.h"
#include "core/json_file.h"
#include "core/pose_json.h"
#include "core/units.h"
#include "io/stations_csv.h"
#include "sim/scene_camera.h"
#include "sim/scene_stations.h"
#include "sim/station_simulator.h"
#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>

namespace eyeloop::app {
namespace {

// The digits of an image's number in its name: enough for the demo's largest --stations.
constexpr size_t kImageNumberDigits = 3;

}  // namespace

int RunAutocalibrationDemo(const AutocalibrationDemoOptions& options, std::ostream& out) {
  namespace fs = std::filesystem;
  const auto start = std::chrono::steady_clock::now();
  const fs::path folder = fs::path(options.output) / "autocalibration";
  std::error_code error;
  fs::create_directories(folder, error);
  if (error) throw InputError(folder.string() + ": cannot create the folder: " + error.message());

  sim::SceneStationOptions station_options;
  station_options.station_count = options.stations;
  station_options.seed = options.seed;
  station_options.pure_rotations = options.pure_rotations;
  const sim::SceneStations truth = sim::SimulateSceneStations(station_options);

  out << "1. the arm takes the camera to " << options.stations << " stations round an unknown "
      << (options.planar_scene ? "textured plane" : "scene of textured planes at several depths")
      << (options.pure_rotations ? ", the flange only rotating" : "") << "\n";
  const sim::SceneCameraOptions camera_options;
  sim::SceneCamera camera(camera_options, options.planar_scene
                                              ? sim::MakePlanarScene(options.seed)
                                              : sim::MakeLayeredScene(options.seed));
  std::vector<vision::GrayImage> images;
  std::vector<std::string> names;
  for (size_t i = 0; i < truth.cMw.size(); ++i) {
    images.push_back(camera.Render(truth.cMw[i]));
    // Zero-padded, so that the shell's image-*.png lists them in the robot poses' order.
    std::string number = std::to_string(i);
    number.insert(0, number.size() < kImageNumberDigits ? kImageNumberDigits - number.size() : 0,
                  '0');
    names.push_back((folder / ("image-" + number + ".png")).string());
    images.back().name = names.back();
    vision::WriteGrayImage(names.back(), images.back());
    out << "   rendered " << names.back() << "\n" << std::flush;
  }
  const std::string poses_path = (folder / "robot_poses.csv").string();
  io::WriteRobotPosesCsv(poses_path, truth.fMe);

  out << "2. autocalibration from the images and the robot poses alone (the same as\n"
      << "   eyeloop autocalibrate --intrinsics " << camera_options.px << "," << camera_options.py
      << "," << camera_options.u0 << "," << camera_options.v0 << " --robot-poses " << poses_path
      << " " << (folder / "image-*.png").string() << ")\n"
      << std::flush;
  const vision::CameraIntrinsics intrinsics = vision::MakeIntrinsicsWithoutDistortion(
      camera_options.px, camera_options.py, camera_options.u0, camera_options.v0);
  autocalib::AutocalibrationOptions autocalibration;
  autocalibration.reconstruction.two_view.seed = options.seed;  // as autocalibrate --seed
  autocalibration.calibration.subsets.seed = options.seed;
  const autocalib::AutocalibrationResult result =
      autocalib::Autocalibrate(truth.fMe, images, intrinsics, autocalibration);
  PrintAutocalibrationReport(out, result, names);
  EstimateJsonContext context;
  context.scale_requested = true;
  context.station_count = static_cast<int>(images.size());
  PrintSummary(out, result.estimate, context);

  nlohmann::ordered_json comparison;
  out << "3. against the simulator's truth:\n" << std::fixed;
  const calib::HandEyeEstimate& estimate = result.estimate;
  if (estimate.IsRotationUsable()) {
    const double rotation_deg =
        Eigen::AngleAxisd(estimate.eMc.linear() * truth.eMc.linear().transpose()).angle() / kDegree;
    out << "   eMc rotation off by " << std::setprecision(3) << rotation_deg << " deg\n";
    comparison["rotation_error_deg"] = rotation_deg;
  }
  if (estimate.IsTranslationUsable()) {
    const double translation_mm =
        (estimate.eMc.translation() - truth.eMc.translation()).norm() * 1e3;
    out << "   eMc translation off by " << std::setprecision(2) << translation_mm << " mm\n";
    comparison["translation_error_mm"] = translation_mm;
  }
  if (estimate.scale && result.scale_model == calib::ScaleModel::kCommon) {
    const int origin = result.reconstruction.segment_origin.front();
    // The truth: the metric length of the reconstruction's unit, the distance between the
    // centres of its segment's first two cameras.
    const double lambda = sim::DistanceBetweenCameras(truth, origin, origin + 1);
    const double lambda_error = *estimate.scale / lambda - 1.0;
    out << "   lambda " << std::setprecision(5) << *estimate.scale << " m per unit, truth "
        << lambda << ": off by " << std::setprecision(3) << 100.0 * lambda_error << " %\n";
    comparison["lambda_true"] = lambda;
    comparison["lambda_error"] = lambda_error;
  } else if (!estimate.scale_observable) {
    out << "   lambda not reported: the robot only rotated, which leaves it unobservable "
           "(RR-3507 4.2), as it should\n";
  }
  out << std::defaultfloat;

  nlohmann::ordered_json json = EstimateToJson(estimate, context);
  json["autocalibration"] = AutocalibrationToJson(result, names);
  json["truth"] = {{"eMc", PoseToJson(truth.eMc)}, {"comparison", comparison}};
  const std::string json_path = (fs::path(options.output) / "autocalibration.json").string();
  eyeloop::WriteFileAtomically(json_path, JsonFileText(json));
  if (!options.json_copy.empty()) {
    eyeloop::WriteFileAtomically(options.json_copy, JsonFileText(json));
  }
  const std::string ply_path = (fs::path(options.output) / "scene.ply").string();
  const int points = WriteScenePly(ply_path, result, names,
                                   "eyeloop demo --autocalibrate: reconstructed scene points");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out << "wrote " << json_path << " and " << ply_path << " (" << points << " points) in "
      << std::setprecision(3) << seconds << " s\n";
  return estimate.IsRotationUsable() ? kExitOk : kExitUndetermined;
}

}  // namespace eyeloop::app
