// Pose streams in CSV (io/pose_stream_csv.h): ETH's headerless layout and named columns in any
// order and time unit read alike; malformed files refused with the line and the reason.
#include "io/pose_stream_csv.h"

#include "core/input_error.h"
#include "test_utilities/input_error.h"
#include "test_utilities/test_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace eyeloop::io {
namespace {

using ::testing::HasSubstr;

class PoseStreamCsvTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    const std::string path = (folder_ / "stream.csv").string();
    std::ofstream(path) << text;
    return path;
  }
  std::string Refusal(const std::string& text) {
    const std::string path = Write(text);
    return test::InputErrorMessage([&] { ReadPoseStreamCsv(path); });
  }
  std::filesystem::path folder_ = test::FreshTestFolder("eyeloop_pose_stream");
};

TEST_F(PoseStreamCsvTest, EthsLayoutAndNamedColumnsReadAlike) {
  // 90 deg about z at t = 1.5 s: quaternion (w, x, y, z) = (c, 0, 0, s).
  const double c = std::sqrt(0.5);
  const std::string eth = "1.0,0.1,0.2,0.3,0,0,0,1\n1.5,0.1,0.2,0.4,0,0," + std::to_string(c) +
                          "," + std::to_string(c) + "\n";
  const std::string named =
      "# exported\nqz,t_ns,x,y,z,qx,qy,qw,extra\n0,1000000000,0.1,0.2,0.3,0,"
      "0,1,7\n" +
      std::to_string(c) + ",1500000000,0.1,0.2,0.4,0,0," + std::to_string(c) + ",8\n";
  for (const std::string& text : {eth, named}) {
    const std::vector<calib::TimedPose> poses = ReadPoseStreamCsv(Write(text));
    ASSERT_EQ(poses.size(), 2u);
    EXPECT_DOUBLE_EQ(poses[1].t_s, 1.5);
    EXPECT_NEAR(poses[1].pose.translation().z(), 0.4, 1e-15);
    EXPECT_NEAR(Eigen::AngleAxisd(poses[1].pose.linear()).angle(), M_PI / 2, 1e-6);
    EXPECT_NEAR(poses[1].pose.linear()(1, 0), 1.0, 1e-6) << "about z";
  }
}

TEST_F(PoseStreamCsvTest, MalformedStreamsAreRefusedWithTheLine) {
  EXPECT_THAT(Refusal("t_s,x,y,z,qx,qy,qz\n"), HasSubstr(":1: the header has no column qw"));
  EXPECT_THAT(Refusal("x,y,z,qw,qx,qy,qz\n"), HasSubstr("no column a time"));
  EXPECT_THAT(Refusal("1,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,1\n"),
              HasSubstr(":2: time 1 is not after the line before's"));
  EXPECT_THAT(Refusal("1,0,0,0,0,0,0,1\n2,0,0,0,0,0,0\n"), HasSubstr(":2: 7 columns, expected 8"));
  EXPECT_THAT(Refusal("1,0,0,0,0,0,0,1\n2,0,0,nan,0,0,0,1\n"),
              HasSubstr(":2: 'nan' is not a finite number"));
  EXPECT_THAT(Refusal("1,0,0,0,0,0,0,2\n2,0,0,0,0,0,0,1\n"), HasSubstr(":1: quaternion"));
  EXPECT_THAT(Refusal("1,0,0,0,0,0,0,1\n"), HasSubstr("1 pose(s); a stream needs at least 2"));
}

}  // namespace
}  // namespace eyeloop::io
