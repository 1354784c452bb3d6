#include "io/handeye_export.h"

#include "core/input_error.h"
#include "core/pose.h"
#include "core/text.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace eyeloop::io {
namespace {

constexpr ExportFormat kFormats[] = {ExportFormat::kRosStaticTf, ExportFormat::kUrdf,
                                     ExportFormat::kEasyHandeye, ExportFormat::kMatrix,
                                     ExportFormat::kOpenCvYaml};

// 12 significant digits; "-0" written as "0".
std::string Num(double value) {
  if (value == 0.0) value = 0.0;
  char text[32];
  std::snprintf(text, sizeof(text), "%.12g", value);
  return text;
}

std::string Nums(std::initializer_list<double> values, const char* separator = " ") {
  std::string text;
  for (double value : values) text += (text.empty() ? "" : separator) + Num(value);
  return text;
}

// The quaternion of `R` in ROS's order (x, y, z, w), w >= 0.
Eigen::Vector4d RosQuaternion(const Eigen::Matrix3d& R) {
  const Eigen::Vector4d wxyz = eyeloop::QuaternionWxyz(R);
  return {wxyz(1), wxyz(2), wxyz(3), wxyz(0)};
}

std::string RosStaticTf(const Eigen::Isometry3d& M, const ExportFrames& frames) {
  const Eigen::Vector3d t = M.translation();
  const Eigen::Vector4d q = RosQuaternion(M.linear());
  std::ostringstream out;
  out << "# eyeloop: " << frames.what << ", as tf2_ros static_transform_publisher's arguments:\n"
      << "# x y z in m, qx qy qz qw a unit quaternion in ROS's x, y, z, w order, frame_id, "
         "child_frame_id\n"
      << "# ROS 2: ros2 run tf2_ros static_transform_publisher --x " << Num(t.x()) << " --y "
      << Num(t.y()) << " --z " << Num(t.z()) << " --qx " << Num(q(0)) << " --qy " << Num(q(1))
      << " --qz " << Num(q(2)) << " --qw " << Num(q(3)) << " --frame-id " << frames.parent
      << " --child-frame-id " << frames.child << "\n"
      << Nums({t.x(), t.y(), t.z(), q(0), q(1), q(2), q(3)}) << " " << frames.parent << " "
      << frames.child << "\n";
  return out.str();
}

std::string Urdf(const Eigen::Isometry3d& M, const ExportFrames& frames) {
  const Eigen::Vector3d t = M.translation();
  const Eigen::Vector3d rpy = UrdfRpy(M.linear());
  const Eigen::Vector4d q = RosQuaternion(M.linear());
  std::ostringstream out;
  out << "<!-- eyeloop: " << frames.what << ". xyz in m; rpy in rad, URDF's fixed axes: roll "
      << "about x, then pitch about y, then yaw about z (R = Rz(yaw) Ry(pitch) Rx(roll)). The "
      << "same rotation as a quaternion in ROS's x, y, z, w order: "
      << Nums({q(0), q(1), q(2), q(3)}) << " -->\n"
      << "<joint name=\"" << frames.child << "_joint\" type=\"fixed\">\n"
      << "  <parent link=\"" << frames.parent << "\"/>\n"
      << "  <child link=\"" << frames.child << "\"/>\n"
      << "  <origin xyz=\"" << Nums({t.x(), t.y(), t.z()}) << "\" rpy=\""
      << Nums({rpy(0), rpy(1), rpy(2)}) << "\"/>\n"
      << "</joint>\n";
  return out.str();
}

// easy_handeye's HandeyeCalibration.to_dict, as yaml.dump writes it (keys sorted).
std::string EasyHandeye(const Eigen::Isometry3d& M, const ExportFrames& frames) {
  const Eigen::Vector3d t = M.translation();
  const Eigen::Vector4d q = RosQuaternion(M.linear());
  const std::string base = frames.eye_in_hand ? "base_link" : frames.parent;
  const std::string effector = frames.eye_in_hand ? frames.parent : "tool0";
  std::ostringstream out;
  out << "# eyeloop: " << frames.what << ", in easy_handeye's calibration layout:\n"
      << "# transformation x, y, z in m; qx, qy, qz, qw a unit quaternion (ROS's x, y, z, w)\n"
      << "parameters:\n"
      << "  eye_on_hand: " << (frames.eye_in_hand ? "true" : "false") << "\n"
      << "  freehand_robot_movement: false\n"
      << "  move_group: manipulator\n"
      << "  move_group_namespace: /\n"
      << "  namespace: /eyeloop_calibration/\n"
      << "  robot_base_frame: " << base << "\n"
      << "  robot_effector_frame: " << effector << "\n"
      << "  tracking_base_frame: " << frames.child << "\n"
      << "  tracking_marker_frame: " << frames.target << "\n"
      << "transformation:\n"
      << "  qw: " << Num(q(3)) << "\n"
      << "  qx: " << Num(q(0)) << "\n"
      << "  qy: " << Num(q(1)) << "\n"
      << "  qz: " << Num(q(2)) << "\n"
      << "  x: " << Num(t.x()) << "\n"
      << "  y: " << Num(t.y()) << "\n"
      << "  z: " << Num(t.z()) << "\n";
  return out.str();
}

std::string Matrix(const Eigen::Isometry3d& M, const ExportFrames& frames) {
  std::ostringstream out;
  out << "# eyeloop: " << frames.what << ", " << frames.parent << " to " << frames.child
      << ": the 4x4 homogeneous matrix [R t; 0 0 0 1], row by row; t in m\n";
  const Eigen::Matrix4d m = M.matrix();
  for (int i = 0; i < 4; ++i) out << Nums({m(i, 0), m(i, 1), m(i, 2), m(i, 3)}) << "\n";
  return out.str();
}

// FileStorage's YAML, as cv::FileStorage writes a cv::Mat of doubles.
std::string OpenCvYaml(const Eigen::Isometry3d& M, const ExportFrames& frames) {
  const Eigen::Matrix3d R = M.linear();
  const Eigen::Vector3d t = M.translation();
  std::ostringstream out;
  out << "%YAML:1.0\n"
      << "# eyeloop: " << frames.what << ", " << frames.parent << " to " << frames.child
      << ": R the 3x3 rotation, t the translation in m\n"
      << "---\n"
      << "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ "
      << Nums({R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)},
              ", ")
      << " ]\n"
      << "t: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ "
      << Nums({t.x(), t.y(), t.z()}, ", ") << " ]\n";
  return out.str();
}

}  // namespace

const char* ToString(ExportFormat format) {
  switch (format) {
    case ExportFormat::kRosStaticTf:
      return "ros-static-tf";
    case ExportFormat::kUrdf:
      return "urdf";
    case ExportFormat::kEasyHandeye:
      return "easy-handeye";
    case ExportFormat::kMatrix:
      return "matrix";
    case ExportFormat::kOpenCvYaml:
      return "opencv-yaml";
  }
  return "unknown";
}

ExportSpec ParseExportSpec(const std::string& text) {
  const size_t equals = text.find('=');
  const std::string name = text.substr(0, equals);
  ExportSpec spec;
  bool known = false;
  std::string names;
  for (ExportFormat format : kFormats) {
    names += std::string(names.empty() ? "" : ", ") + ToString(format);
    if (name == ToString(format)) {
      spec.format = format;
      known = true;
    }
  }
  if (!known) throw InputError("--export: unknown format " + Quote(name) + "; one of " + names);
  if (equals != std::string::npos) {
    spec.path = text.substr(equals + 1);
    if (spec.path.empty()) throw InputError("--export: " + name + "= needs a file name");
  }
  return spec;
}

std::string ExportText(ExportFormat format, const Eigen::Isometry3d& parent_M_child,
                       const ExportFrames& frames) {
  eyeloop::ValidatePose(parent_M_child, std::string("--export ") + ToString(format));
  switch (format) {
    case ExportFormat::kRosStaticTf:
      return RosStaticTf(parent_M_child, frames);
    case ExportFormat::kUrdf:
      return Urdf(parent_M_child, frames);
    case ExportFormat::kEasyHandeye:
      return EasyHandeye(parent_M_child, frames);
    case ExportFormat::kMatrix:
      return Matrix(parent_M_child, frames);
    case ExportFormat::kOpenCvYaml:
      return OpenCvYaml(parent_M_child, frames);
  }
  return "";
}

Eigen::Vector3d UrdfRpy(const Eigen::Matrix3d& R) {
  const double sin_pitch = std::max(-1.0, std::min(1.0, -R(2, 0)));
  const double pitch = std::asin(sin_pitch);
  if (std::abs(sin_pitch) > 1.0 - 1e-12) {
    // Gimbal lock: only yaw - roll (pitch = pi/2) or yaw + roll (-pi/2) is defined; roll = 0.
    return {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};
  }
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Eigen::Isometry3d WithCameraMount(const Eigen::Isometry3d& parent_M_c,
                                  const Eigen::Isometry3d& m_M_c) {
  return parent_M_c * m_M_c.inverse();
}

}  // namespace eyeloop::io
