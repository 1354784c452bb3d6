// easy_handeye's calibration YAML (io/easy_handeye_yaml.h): the current layout and the older one
// read; every malformed file refused with its line and reason.
#include "io/easy_handeye_yaml.h"

#include "core/input_error.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"
#include "test_utilities/test_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace eyeloop::io {
namespace {

using ::testing::HasSubstr;

class EasyHandeyeYamlTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    const std::string path = (folder_ / "calibration.yaml").string();
    std::ofstream(path) << text;
    return path;
  }
  std::string Refusal(const std::string& text) {
    const std::string path = Write(text);
    return test::InputErrorMessage([&] { ReadEasyHandeyeYaml(path); });
  }
  std::filesystem::path folder_ = test::FreshTestFolder("eyeloop_easy_handeye");
};

// As easy_handeye's yaml.dump writes it (its unit quaternion: 90 deg about z).
constexpr const char* kCurrent =
    "parameters:\n"
    "  eye_on_hand: true\n"
    "  freehand_robot_movement: false\n"
    "  move_group: manipulator\n"
    "  move_group_namespace: /\n"
    "  namespace: /my_eih_calib/\n"
    "  robot_base_frame: panda_link0\n"
    "  robot_effector_frame: panda_hand\n"
    "  tracking_base_frame: camera_color_optical_frame\n"
    "  tracking_marker_frame: aruco_marker_frame\n"
    "transformation:\n"
    "  qw: 0.7071067811865476\n"
    "  qx: 0.0\n"
    "  qy: 0.0\n"
    "  qz: 0.7071067811865476\n"
    "  x: 0.05\n"
    "  y: -0.02\n"
    "  z: 0.1\n";

TEST_F(EasyHandeyeYamlTest, ReadsTheCurrentLayout) {
  const EasyHandeyeCalibration calibration = ReadEasyHandeyeYaml(Write(kCurrent));
  EXPECT_EQ(calibration.eye_on_hand, true);
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  expected.translation() << 0.05, -0.02, 0.1;
  EXPECT_TRUE(test::PosesNear(calibration.transform, expected, 1e-12, 1e-12));
  EXPECT_TRUE(LooksLikeEasyHandeyeYaml(kCurrent));
  EXPECT_FALSE(LooksLikeEasyHandeyeYaml("rows: 6\ncols: 1\ndata:\n  - [0]\n"));
}

TEST_F(EasyHandeyeYamlTest, ReadsTheOlderLayoutWithItsFramesAtTheTopLevel) {
  const EasyHandeyeCalibration calibration = ReadEasyHandeyeYaml(
      Write("eye_on_hand: false\nrobot_base_frame: base_link\ntracking_base_frame: camera\n"
            "transformation: # the camera in the base\n  x: 1.0\n  y: 0.5\n  z: 0.8\n"
            "  qx: 0\n  qy: 0\n  qz: 0\n  qw: 1\n"));
  EXPECT_EQ(calibration.eye_on_hand, false);
  EXPECT_NEAR(calibration.transform.translation().x(), 1.0, 1e-15);
}

TEST_F(EasyHandeyeYamlTest, RefusesWhatItCannotReadWithTheLineAndTheReason) {
  EXPECT_THAT(Refusal("transformation: {x: 0, y: 0, z: 0, qx: 0, qy: 0, qz: 0, qw: 1}\n"),
              HasSubstr(":1: transformation: a flow map or list"));
  EXPECT_THAT(Refusal("transformation:\n  x: 0\n  y: 0\n  z: 0\n  qx: 0\n  qy: 0\n  qz: 0\n"),
              HasSubstr("transformation has no qw"));
  EXPECT_THAT(Refusal("transformation:\n  x: 0\n  x: 1\n"),
              HasSubstr(":3: 'x' again (first on line 2)"));
  EXPECT_THAT(Refusal("transformation:\n  x: one\n  y: 0\n  z: 0\n  qx: 0\n  qy: 0\n  qz: 0\n"
                      "  qw: 1\n"),
              HasSubstr(":2: transformation x: 'one' is not a number"));
  EXPECT_THAT(Refusal("transformation:\n  x: 0\n  y: 0\n  z: 0\n  qx: 0\n  qy: 0\n  qz: 0\n"
                      "  qw: 0.5\n"),
              HasSubstr("transformation: quaternion"));
  EXPECT_THAT(Refusal("parameters:\n  eye_on_hand: maybe\ntransformation:\n  x: 0\n"),
              HasSubstr(":2: eye_on_hand must be true or false"));
  EXPECT_THAT(Refusal("- x: 0\n"), HasSubstr(":1: expected 'key: value' or 'key:'"));
  EXPECT_THAT(Refusal("  x: 0\n"), HasSubstr(":1: indented key 'x' under no map"));
}

}  // namespace
}  // namespace eyeloop::io
