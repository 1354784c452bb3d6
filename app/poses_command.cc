// eyeloop poses: the target pose cMo in each image (an AprilTag 36h11 or a grid of them, a
// chessboard, circle grid, ChArUco or ArUco grid board), written as ViSP pose files
// pose_cPo_<index>.yaml and/or one CSV file.
#include "app/command.h"
#include "app/intrinsics_option.h"
#include "app/option_groups.h"
#include "app/option_parser.h"
#include "app/target_option.h"
#include "core/input_error.h"
#include "core/text.h"
#include "io/target_detections.h"
#include "vision/camera_intrinsics.h"
#include "vision/gray_image.h"
#include "vision/target_observation.h"

#include <Eigen/Geometry>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

namespace eyeloop::app {
namespace {

namespace fs = std::filesystem;

constexpr char kUsage[] =
    "poses --target TARGET (--tag-size M [--tag-id N] | --board COLSxROWS (--square M [--marker M "
    "--dictionary NAME] | --marker M --separation M --dictionary NAME | --tag-size M --spacing M)) "
    "--intrinsics FILE|PX,PY,U0,V0 "
    "[--camera-name NAME] [--image-size WxH] "
    "(--output-dir DIR | --csv FILE) IMAGES...";

constexpr char kDescriptionIntro[] =
    "Estimates the pose cMo of a calibration target (frame o) in the camera frame c for each\n"
    "image, with the camera intrinsics and lens distortion of a ViSP camera XML, OpenCV\n"
    "FileStorage or ROS camera_info file, or given directly without distortion.\n"
    "\n";

constexpr char kDescriptionOutputs[] =
    "\n"
    "Outputs, for the images with a detection only:\n"
    "  DIR/pose_cPo_<index>.yaml  cMo as a ViSP vpPoseVector (tx ty tz in m, theta-u in rad),\n"
    "      readable by vpPoseVector::loadYAML, and DIR/pose_cPo_detections.csv: one line\n"
    "      index,points,rejected_points,reprojection_rms_px,image per pose file, which\n"
    "      eyeloop calibrate DIR reports station by station. <index> is the number in the image "
    "file name\n"
    "      (the last run of digits: image-3.png -> 3) when every image name has one and they\n"
    "      differ; otherwise every image is numbered by its position among IMAGES, from 1.\n"
    "      A pose file left from an earlier run for a now skipped image is removed.\n"
    "  FILE (CSV)  image,cMo_tx,cMo_ty,cMo_tz,cMo_qw,cMo_qx,cMo_qy,cMo_qz,reprojection_rms_px,\n"
    "      points,rejected_points (metres; unit quaternion w,x,y,z with w >= 0; RMS reprojection\n"
    "      error in pixels; the target points the pose used, and those left out as outliers).\n"
    "Files are written atomically (a temporary file renamed). One line per image on stdout.\n"
    "\n"
    "Exit codes: 0 at least one image had a detection, 2 bad input or usage (unreadable image\n"
    "or camera file, several tags and no --tag-id, ...), 3 no image had a detection.";

// The largest --image-size side: beyond it a number is a typing error.
constexpr int kMaxImageSide = 100000;

struct Settings {
  TargetOptionText target;
  std::string camera_name;
  std::string image_size;
  std::string projection = "auto";
  std::string intrinsics;
  std::string output_dir;
  std::string csv;
  std::vector<std::string> images;
};

// The last run of digits in the file name without its extension, if any.
std::optional<long> NumberInFileName(const std::string& path) {
  const std::string stem = fs::path(path).stem().string();
  size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  if (begin == end || end - begin > 9) return std::nullopt;
  return std::stol(stem.substr(begin, end - begin));
}

// Indices for the pose files: the numbers in the file names when all have distinct ones, else
// the positions from 1.
std::vector<long> ImageIndices(const std::vector<std::string>& images, bool* from_names) {
  std::vector<long> indices;
  std::set<long> seen;
  for (const std::string& image : images) {
    const std::optional<long> number = NumberInFileName(image);
    if (!number || !seen.insert(*number).second) break;
    indices.push_back(*number);
  }
  *from_names = indices.size() == images.size();
  if (!*from_names) {
    indices.clear();
    for (size_t k = 0; k < images.size(); ++k) indices.push_back(static_cast<long>(k + 1));
  }
  return indices;
}

void WriteFileAtomically(const fs::path& path, const std::string& contents) {
  const fs::path temporary = path.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << contents;
    out.flush();
    if (!out) {
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw InputError(path.string() + ": cannot write the file");
    }
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw InputError(path.string() + ": cannot write the file (" + error.message() + ")");
  }
}

// vpPoseVector (tx, ty, tz, theta-u) in the layout of vpArray2D::saveYAML, at full precision
// (ViSP 3.5 itself writes 6 significant digits).
std::string VispPoseYaml(const Eigen::Isometry3d& cMo) {
  const Eigen::AngleAxisd angle_axis(cMo.linear());
  const Eigen::Vector3d theta_u = angle_axis.angle() * angle_axis.axis();
  std::ostringstream yaml;
  yaml << std::setprecision(17) << "rows: 6\ncols: 1\ndata: \n";
  for (int k = 0; k < 3; ++k) yaml << "  - [" << cMo.translation()(k) << "]\n";
  for (int k = 0; k < 3; ++k) yaml << "  - [" << theta_u(k) << "]\n";
  return yaml.str();
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) quoted += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string CsvRow(const std::string& image, const vision::TargetObservation& observation) {
  Eigen::Quaterniond q(observation.cMo.linear());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d& t = observation.cMo.translation();
  std::ostringstream row;
  row << std::setprecision(17) << CsvField(image) << ',' << t.x() << ',' << t.y() << ',' << t.z()
      << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z() << ','
      << observation.reprojection_rms_px << ',' << observation.image_points_px.size() << ','
      << observation.rejected_points << '\n';
  return row.str();
}

vision::CameraIntrinsics LoadIntrinsics(const Settings& settings, std::string* description) {
  vision::IntrinsicsSelection selection;
  selection.camera_name = settings.camera_name;
  if (!settings.image_size.empty()) {
    const auto size = ParseIntegerPair("image-size", settings.image_size,
                                       "WIDTHxHEIGHT, e.g. 640x480", kMaxImageSide);
    selection.image_width = static_cast<unsigned>(size.first);
    selection.image_height = static_cast<unsigned>(size.second);
  }
  if (settings.projection == "with-distortion") {
    selection.model = vision::ProjectionModel::kWithDistortion;
  } else if (settings.projection == "without-distortion") {
    selection.model = vision::ProjectionModel::kWithoutDistortion;
  } else if (settings.projection != "auto") {
    throw InputError("--projection: expected auto, with-distortion or without-distortion, got '" +
                     settings.projection + "'");
  }
  return ParseIntrinsicsOption(settings.intrinsics, selection, description);
}

}  // namespace

int RunPoses(const Arguments& arguments) {
  Settings settings;
  OptionParser parser(kUsage, std::string(kDescriptionIntro) + kTargetHelp + kDescriptionOutputs);
  AddTargetOptions(parser, &settings.target);
  AddIntrinsicsOption(parser, &settings.intrinsics);
  AddCameraNameOption(parser, &settings.camera_name);
  parser.AddOption("image-size", "WxH",
                   "the images' size: selects the calibration of a ViSP XML file, must match "
                   "the size\n      other files state (default: any)",
                   &settings.image_size);
  parser.AddOption("projection", "auto|with-distortion|without-distortion",
                   "a ViSP XML's model to use; auto takes the one with distortion if present",
                   &settings.projection);
  parser.AddOption("output-dir", "DIR", "write DIR/pose_cPo_<index>.yaml per detection",
                   &settings.output_dir);
  parser.AddOption("csv", "FILE", "write all detections to one CSV file", &settings.csv);
  parser.AddPositionals("IMAGES...", "image files (PNG, JPEG, PGM, ...), read as 8-bit grey",
                        &settings.images, 1);
  if (const std::optional<int> exit_code = parser.Parse(arguments, std::cout, std::cerr)) {
    return *exit_code;
  }

  // Check every option before reading any image.
  TargetEstimator estimator(settings.target);
  if (settings.intrinsics.empty()) {
    throw InputError("--intrinsics FILE|PX,PY,U0,V0 is required (the camera's intrinsics)");
  }
  if (settings.output_dir.empty() && settings.csv.empty()) {
    throw InputError("give --output-dir DIR, --csv FILE or both: there is nothing to write");
  }

  std::string intrinsics_description;
  const vision::CameraIntrinsics intrinsics = LoadIntrinsics(settings, &intrinsics_description);
  std::cout << "camera: " << intrinsics_description << "\n";
  if (const std::optional<std::string> warning = estimator.FrameWarning()) {
    std::cerr << "eyeloop poses: warning: " << *warning << "\n";
  }

  bool indices_from_names = false;
  const std::vector<long> indices = ImageIndices(settings.images, &indices_from_names);
  std::cout << "pose file index: "
            << (indices_from_names ? "the number in each image file name"
                                   : "the position among the images, from 1")
            << "\n";

  // Estimate everything first, so that bad input stops the command before any file is written.
  std::vector<vision::TargetObservation> observations;
  for (const std::string& path : settings.images) {
    observations.push_back(estimator.Estimate(vision::ReadGrayImage(path), intrinsics));
  }

  size_t detected_count = 0;
  for (const vision::TargetObservation& observation : observations) {
    detected_count += observation.detected ? 1 : 0;
  }
  if (!settings.output_dir.empty()) {
    std::error_code error;
    fs::create_directories(settings.output_dir, error);
    if (error || !fs::is_directory(settings.output_dir)) {
      throw InputError(settings.output_dir + ": cannot create the output directory");
    }
  }

  std::vector<std::string> skipped;
  std::vector<io::TargetDetection> detections;  // beside the pose files, for calibrate
  std::string csv =
      "image,cMo_tx,cMo_ty,cMo_tz,cMo_qw,cMo_qx,cMo_qy,cMo_qz,reprojection_rms_px,points,"
      "rejected_points\n";
  for (size_t k = 0; k < observations.size(); ++k) {
    const vision::TargetObservation& observation = observations[k];
    const std::string& image = settings.images[k];
    std::cout << "[" << indices[k] << "] " << image << ": ";
    const fs::path pose_file =
        settings.output_dir.empty()
            ? fs::path()
            : fs::path(settings.output_dir) / ("pose_cPo_" + std::to_string(indices[k]) + ".yaml");
    if (observation.detected) {
      std::cout << "detected, " << observation.image_points_px.size() << " points";
      if (observation.rejected_points > 0) {
        std::cout << " (" << observation.rejected_points << " left out as outliers)";
      }
      std::cout << ", reprojection RMS " << std::fixed << std::setprecision(3)
                << observation.reprojection_rms_px << " px" << std::defaultfloat;
      if (!pose_file.empty()) {
        WriteFileAtomically(pose_file, VispPoseYaml(observation.cMo));
        std::cout << " -> " << pose_file.string();
        detections.push_back({indices[k], static_cast<int>(observation.image_points_px.size()),
                              observation.rejected_points, observation.reprojection_rms_px, image});
      }
      csv += CsvRow(image, observation);
    } else {
      skipped.push_back(image);
      std::cout << "skipped: " << observation.reason;
      std::error_code error;
      if (!pose_file.empty() && fs::exists(pose_file, error)) {
        fs::remove(pose_file, error);
        std::cout << " (removed the stale " << pose_file.string() << ")";
      }
    }
    std::cout << "\n";
  }

  std::cout << detected_count << " of " << observations.size() << " images with a detection";
  if (!skipped.empty()) {
    std::cout << "; skipped " << skipped.size() << ":";
    for (const std::string& image : skipped) std::cout << " " << image;
  }
  std::cout << "\n";
  if (detected_count == 0) {
    std::cerr << "eyeloop poses: no image had a detection; nothing written\n";
    return kExitUndetermined;
  }
  if (!settings.output_dir.empty()) {
    const fs::path path = fs::path(settings.output_dir) / io::kTargetDetectionsFile;
    WriteFileAtomically(path, io::TargetDetectionsCsv(detections));
    std::cout << "wrote " << path.string() << " (the points and RMS of each pose file)\n";
  }
  if (!settings.csv.empty()) {
    const fs::path csv_path(settings.csv);
    if (csv_path.has_parent_path()) {
      std::error_code error;
      fs::create_directories(csv_path.parent_path(), error);
    }
    WriteFileAtomically(csv_path, csv);
    std::cout << "wrote " << csv_path.string() << "\n";
  }
  return kExitOk;
}

}  // namespace eyeloop::app
