// A hand-eye result written for the ROS and OpenCV world (`calibrate --export FORMAT[=FILE]`):
// the transform parent_M_child (eMc eye-in-hand, fMc eye-to-hand; or the camera's mount frame
// instead of its optical frame, WithCameraMount) as
//   ros-static-tf  tf2_ros static_transform_publisher's arguments: x y z qx qy qz qw parent child
//   urdf           a fixed <joint> with <origin xyz rpy>: URDF's fixed-axis roll, pitch, yaw
//   easy-handeye   easy_handeye's calibration YAML: parameters (frames) and transformation
//                  {x, y, z, qx, qy, qz, qw}
//   matrix         the 4x4 homogeneous matrix, row by row
//   opencv-yaml    OpenCV FileStorage YAML: R (3x3) and t (3x1), cv::FileStorage reads it
// Every file states what it holds, its frames, its units (m, rad) and its quaternion order (ROS
// writes x, y, z, w; eyeloop's JSON w, x, y, z), in a comment. Numbers carry 12 significant
// digits.
#pragma once

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace eyeloop::io {

enum class ExportFormat { kRosStaticTf, kUrdf, kEasyHandeye, kMatrix, kOpenCvYaml };

/// "ros-static-tf", "urdf", "easy-handeye", "matrix", "opencv-yaml".
const char* ToString(ExportFormat format);

/// One --export: the format, and the file ("" for standard output).
struct ExportSpec {
  ExportFormat format = ExportFormat::kMatrix;
  std::string path;
};

/// "FORMAT" or "FORMAT=FILE".
/// @throws InputError "--export: unknown format '<name>'; one of ros-static-tf, urdf, ..." or
///         "--export: FORMAT= needs a file name".
ExportSpec ParseExportSpec(const std::string& text);

/// What the exported transform relates, in the exporting tool's words.
struct ExportFrames {
  bool eye_in_hand = true;
  std::string parent;  ///< the robot's flange (eye-in-hand) or base (eye-to-hand) frame
  std::string child;   ///< the camera's optical frame, or its mount frame
  std::string target;  ///< the calibration target's frame (easy_handeye's tracking_marker_frame)
  std::string what;    ///< e.g. "eMc (camera optical frame c in the flange frame e)"
};

/// The file's text for `parent_M_child`.
/// @throws InputError when the transform fails eyeloop::ValidatePose.
std::string ExportText(ExportFormat format, const Eigen::Isometry3d& parent_M_child,
                       const ExportFrames& frames);

/// URDF's roll, pitch, yaw of `R` (R = Rz(yaw) Ry(pitch) Rx(roll), radians; pitch in
/// [-pi/2, pi/2], roll 0 at the gimbal lock).
Eigen::Vector3d UrdfRpy(const Eigen::Matrix3d& R);

/// The transform to the camera's mount frame m: parent_M_c * inverse(m_M_c), where m_M_c is the
/// optical frame's pose in the mount frame (as the camera's URDF gives the joint from its mount
/// link, e.g. camera_link, to its optical frame).
Eigen::Isometry3d WithCameraMount(const Eigen::Isometry3d& parent_M_c,
                                  const Eigen::Isometry3d& m_M_c);

}  // namespace eyeloop::io
