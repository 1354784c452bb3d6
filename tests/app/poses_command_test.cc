// Runs build/bin/eyeloop poses on synthetic images written to a temporary folder.
#include "core/pose.h"
#include "core/units.h"
#include "test_utilities/cli_fixture.h"
#include "test_utilities/eigen_compare.h"
#include "vision/aruco_textures.h"
#include "vision/synthetic_camera.h"

#include <gtest/gtest.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpPoseVector.h>
#include <visp3/core/vpQuaternionVector.h>
#include <visp3/core/vpTranslationVector.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace eyeloop {
namespace {

namespace fs = std::filesystem;
using test::PosesNear;

constexpr int kWidth = 640;
constexpr int kHeight = 480;

constexpr char kCameraXml[] = R"(<?xml version="1.0"?>
<root>
  <camera>
    <name>Camera</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>600</px>
      <py>602</py>
      <u0>321.5</u0>
      <v0>238.7</v0>
    </model>
  </camera>
</root>
)";

vision::CameraIntrinsics Intrinsics() {
  vision::CameraIntrinsics intrinsics =
      vision::MakeIntrinsicsWithoutDistortion(600.0, 602.0, 321.5, 238.7);
  return intrinsics;
}

using Result = test::CommandResult;

class PosesCommandTest : public test::CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    camera_xml_ = Path("camera.xml");
    std::ofstream(camera_xml_) << kCameraXml;
  }

  Result Run(const std::vector<std::string>& arguments) const {
    return CliFixture::Run("poses", arguments);
  }

  void Write(const vision::GrayImage& image, const std::string& name) const {
    const cv::Mat mat(image.height, image.width, CV_8UC1,
                      const_cast<std::uint8_t*>(image.pixels.data()));
    ASSERT_TRUE(cv::imwrite(Path(name), mat));
  }

  // A 9x6 board of 25 mm squares with pose cMo.
  void WriteBoard(const Eigen::Isometry3d& cMo, const std::string& name) {
    Write(test::RenderPlane(Intrinsics(), kWidth, kHeight, cMo,
                            test::ChessboardTexture(9, 6, 0.025), &rng_, 2.0, 0.7),
          name);
  }
  void WriteBlank(const std::string& name) {
    Write(test::RenderPlane(
              Intrinsics(), kWidth, kHeight, Eigen::Isometry3d::Identity(),
              [](double, double) { return test::kBackground; }, &rng_),
          name);
  }

  std::string camera_xml_;
  std::mt19937 rng_{2024};
};

Eigen::Isometry3d BoardPose(double spin, double tilt, double depth) {
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = (Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(tilt, Eigen::Vector3d(1, 1, 0).normalized()))
                     .toRotationMatrix();
  const Eigen::Vector3d o_centre(4 * 0.025, 2.5 * 0.025, 0.0);
  cMo.translation() = Eigen::Vector3d(0.01, -0.01, depth) - cMo.linear() * o_centre;
  return cMo;
}

Eigen::Isometry3d LoadVispPose(const fs::path& path) {
  vpPoseVector pose;
  EXPECT_TRUE(vpPoseVector::loadYAML(path.string(), pose)) << path;
  const vpHomogeneousMatrix aMb(pose);
  Eigen::Isometry3d result = Eigen::Isometry3d::Identity();
  for (unsigned row = 0; row < 3; ++row) {
    for (unsigned column = 0; column < 4; ++column) result.matrix()(row, column) = aMb[row][column];
  }
  return result;
}

std::vector<std::vector<std::string>> ReadCsv(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream stream(line);
    std::string field;
    while (std::getline(stream, field, ',')) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

TEST_F(PosesCommandTest, ChessboardImagesGivePoseFilesNumberedByFileNameAndACsv) {
  const Eigen::Isometry3d cMo1 = BoardPose(0.3, 0.4, 0.6);
  const Eigen::Isometry3d cMo3 = BoardPose(-2.5, 0.3, 0.65);
  WriteBoard(cMo1, "image-1.png");
  WriteBlank("image-2.png");
  WriteBoard(cMo3, "image-3.png");
  const fs::path out = directory_ / "out";
  fs::create_directories(out);
  std::ofstream(out / "pose_cPo_2.yaml") << "stale\n";

  const Result result =
      Run({"--target", "chessboard", "--board", "9x6", "--square", "0.025", "--intrinsics",
           camera_xml_, "--output-dir", out.string(), "--csv", (out / "poses.csv").string(),
           Path("image-1.png"), Path("image-2.png"), Path("image-3.png")});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_NE(result.out.find("[2] " + Path("image-2.png") +
                            ": skipped: no chessboard with 9x6 inner corners found"),
            std::string::npos)
      << result.out;
  EXPECT_NE(result.out.find("2 of 3 images with a detection; skipped 1: " + Path("image-2.png")),
            std::string::npos)
      << result.out;
  EXPECT_FALSE(fs::exists(out / "pose_cPo_2.yaml")) << "the stale pose file must go";
  EXPECT_TRUE(PosesNear(LoadVispPose(out / "pose_cPo_1.yaml"), cMo1, 0.2 * kDegree, 1e-3));
  EXPECT_TRUE(PosesNear(LoadVispPose(out / "pose_cPo_3.yaml"), cMo3, 0.2 * kDegree, 1e-3));
  for (const fs::directory_entry& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  }

  const auto rows = ReadCsv(out / "poses.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"image", "cMo_tx", "cMo_ty", "cMo_tz", "cMo_qw",
                                               "cMo_qx", "cMo_qy", "cMo_qz", "reprojection_rms_px",
                                               "points", "rejected_points"}));
  const std::vector<Eigen::Isometry3d> truth = {cMo1, cMo3};
  for (size_t k = 0; k < 2; ++k) {
    ASSERT_EQ(rows[k + 1].size(), 11u);
    EXPECT_EQ(rows[k + 1][10], "0");
    EXPECT_EQ(rows[k + 1][0], Path(k == 0 ? "image-1.png" : "image-3.png"));
    std::vector<double> values;
    for (size_t column = 1; column < 9; ++column) values.push_back(std::stod(rows[k + 1][column]));
    const Eigen::Quaterniond q(values[3], values[4], values[5], values[6]);
    EXPECT_GE(q.w(), 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
    cMo.linear() = q.toRotationMatrix();
    cMo.translation() = Eigen::Vector3d(values[0], values[1], values[2]);
    EXPECT_TRUE(PosesNear(cMo, truth[k], 0.2 * kDegree, 1e-3)) << "row " << k + 1;
    EXPECT_LT(values[7], 0.1);
  }
}

TEST_F(PosesCommandTest, AprilTagWithIntrinsicsNumbersImagesByPosition) {
  const double tag_size = 0.1;
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal() *
                 Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix();
  cMo.translation() = Eigen::Vector3d(0.02, 0.01, 0.5);
  Write(test::RenderPlane(Intrinsics(), kWidth, kHeight, cMo, test::AprilTagTexture(4, tag_size),
                          &rng_, 2.0, 0.7),
        "left.png");
  WriteBlank("right.png");
  const fs::path out = directory_ / "tag";
  const Result result = Run({"--target", "apriltag", "--tag-size", "0.1", "--tag-id", "4",
                             "--intrinsics", "600,602,321.5,238.7", "--output-dir", out.string(),
                             Path("left.png"), Path("right.png")});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_NE(result.out.find("the position among the images, from 1"), std::string::npos);
  EXPECT_NE(result.out.find("[2] " + Path("right.png") + ": skipped: no AprilTag 36h11 found"),
            std::string::npos)
      << result.out;
  EXPECT_TRUE(PosesNear(LoadVispPose(out / "pose_cPo_1.yaml"), cMo, 0.2 * kDegree, 1e-3));
  EXPECT_FALSE(fs::exists(out / "pose_cPo_2.yaml"));
}

TEST_F(PosesCommandTest, SeveralTagsWithoutATagIdExit2NamingTheIds) {
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  cMo.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  Write(test::RenderPlane(Intrinsics(), kWidth, kHeight, cMo,
                          test::AprilTagTexture(2, 0.08, -0.07, 0.0, 1,
                                                test::AprilTagTexture(9, 0.08, 0.07, 0.0, 1)),
                          &rng_),
        "pair.png");
  const Result result = Run({"--target", "apriltag", "--tag-size", "0.08", "--intrinsics",
                             camera_xml_, "--csv", Path("poses.csv"), Path("pair.png")});
  EXPECT_EQ(result.exit_code, 2) << result.out << result.err;
  EXPECT_NE(result.err.find("(ids 2, 9) and no tag id chosen"), std::string::npos) << result.err;
  EXPECT_FALSE(fs::exists(Path("poses.csv")));
}

TEST_F(PosesCommandTest, NoDetectionInAnyImageExits3AndWritesNothing) {
  WriteBlank("a-1.png");
  WriteBlank("a-2.png");
  const Result result = Run({"--target", "chessboard", "--board", "9x6", "--square", "0.025",
                             "--intrinsics", camera_xml_, "--output-dir", Path("out"), "--csv",
                             Path("poses.csv"), Path("a-1.png"), Path("a-2.png")});
  EXPECT_EQ(result.exit_code, 3) << result.out << result.err;
  EXPECT_NE(result.err.find("no image had a detection"), std::string::npos) << result.err;
  EXPECT_FALSE(fs::exists(Path("poses.csv")));
  EXPECT_TRUE(fs::is_empty(Path("out")));
}

// A ChArUco board seen in part: a pose from the corners seen, their number on stdout and in the
// CSV.
TEST_F(PosesCommandTest, ChArUcoBoardInPartialView) {
  const vision::CharucoOptions board = test::SevenByFiveCharuco();
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  cMo.translation() = Eigen::Vector3d(0.02, -0.03, 0.35);  // the board's right part out of view
  Write(test::RenderPlane(Intrinsics(), kWidth, kHeight, cMo, test::CharucoTexture(board), &rng_,
                          2.0, 0.7),
        "charuco-1.png");
  const Result result = Run({"--target", "charuco", "--board", "7x5", "--square", "0.03",
                             "--marker", "0.022", "--dictionary", "DICT_5X5_100", "--intrinsics",
                             camera_xml_, "--csv", Path("c.csv"), Path("charuco-1.png")});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  const auto rows = ReadCsv(Path("c.csv"));
  ASSERT_EQ(rows.size(), 2u);
  const int points = std::stoi(rows[1][9]);
  EXPECT_GE(points, 6);
  EXPECT_LT(points, 24);
  EXPECT_NE(result.out.find("detected, " + std::to_string(points) + " points"), std::string::npos)
      << result.out;
  EXPECT_NEAR(std::stod(rows[1][3]), cMo.translation().z(), 1e-3);
}

TEST_F(PosesCommandTest, ArucoGridBoard) {
  vision::ArucoGridOptions board;
  board.markers_x = 5;
  board.markers_y = 4;
  board.marker_m = 0.03;
  board.separation_m = 0.008;
  board.dictionary = "6X6_50";
  board.first_marker = 10;
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() =
      Eigen::AngleAxisd(-0.5, Eigen::Vector3d(0.3, 1, 0).normalized()).toRotationMatrix();
  cMo.translation() = Eigen::Vector3d(-0.09, -0.07, 0.5);
  Write(test::RenderPlane(Intrinsics(), kWidth, kHeight, cMo, test::ArucoGridTexture(board), &rng_,
                          2.0, 0.7),
        "grid-1.png");
  const Result result =
      Run({"--target", "aruco-grid", "--board", "5x4", "--marker", "0.03", "--separation", "0.008",
           "--dictionary", "6X6_50", "--first-marker", "10", "--intrinsics", camera_xml_, "--csv",
           Path("g.csv"), Path("grid-1.png")});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  const auto rows = ReadCsv(Path("g.csv"));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1][9], "80");  // every corner of the 20 markers
  EXPECT_NEAR(std::stod(rows[1][3]), cMo.translation().z(), 1e-3);
}

TEST_F(PosesCommandTest, AprilTagGrid) {
  // Tags 0..5 of 3 cm, 4.5 cm apart, in 3 columns and 2 rows; frame o is tag 0's.
  test::PlaneTexture page = [](double x, double y) {
    return (x > -0.045 && x < 0.135 && y < 0.045 && y > -0.09) ? test::kLight : test::kBackground;
  };
  for (int id = 0; id < 6; ++id) {
    page = test::AprilTagTexture(id, 0.03, (id % 3) * 0.045, -(id / 3) * 0.045, 1, page);
  }
  Eigen::Isometry3d cMo = Eigen::Isometry3d::Identity();
  cMo.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();  // seen from the front
  cMo.linear() = cMo.linear() * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cMo.translation() = Eigen::Vector3d(-0.045, -0.02, 0.4);
  Write(test::RenderPlane(Intrinsics(), kWidth, kHeight, cMo, page, &rng_, 2.0, 0.7), "tags-1.png");
  const Result result =
      Run({"--target", "apriltag-grid", "--board", "3x2", "--tag-size", "0.03", "--spacing",
           "0.045", "--intrinsics", camera_xml_, "--csv", Path("t.csv"), Path("tags-1.png")});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  const auto rows = ReadCsv(Path("t.csv"));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1][9], "24");  // 6 tags x 4 corners
  EXPECT_NEAR(std::stod(rows[1][1]), cMo.translation().x(), 1e-3);
  EXPECT_NEAR(std::stod(rows[1][3]), cMo.translation().z(), 1e-3);
}

TEST_F(PosesCommandTest, ChArUcoOptionsAreCheckedBeforeAnyImage) {
  WriteBlank("x.png");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--target", "charuco", "--board", "7x5", "--square", "0.03", "--intrinsics", camera_xml_,
        "--csv", Path("o.csv"), Path("x.png")},
       "--target charuco needs --marker M and --dictionary NAME"},
      {{"--target", "charuco", "--board", "7x5", "--square", "0.03", "--marker", "0.04",
        "--dictionary", "5X5_100", "--intrinsics", camera_xml_, "--csv", Path("o.csv"),
        Path("x.png")},
       "--marker: a marker (0.04 m) must be smaller than a square (0.03 m)"},
      {{"--target", "charuco", "--board", "7x5", "--square", "0.03", "--marker", "0.02",
        "--dictionary", "5X5_7", "--intrinsics", camera_xml_, "--csv", Path("o.csv"),
        Path("x.png")},
       "unknown ArUco dictionary '5X5_7'"},
      {{"--target", "charuco", "--board", "30x30", "--square", "0.03", "--marker", "0.02",
        "--dictionary", "4X4_50", "--intrinsics", camera_xml_, "--csv", Path("o.csv"),
        Path("x.png")},
       "has 450 markers, more than the 50 of ArUco dictionary 4X4_50"},
      {{"--target", "chessboard", "--board", "9x6", "--square", "0.03", "--marker", "0.02",
        "--intrinsics", camera_xml_, "--csv", Path("o.csv"), Path("x.png")},
       "--marker is only for --target charuco or aruco-grid"},
      {{"--target", "aruco-grid", "--board", "5x4", "--marker", "0.03", "--dictionary", "6X6_50",
        "--intrinsics", camera_xml_, "--csv", Path("o.csv"), Path("x.png")},
       "--target aruco-grid needs --board COLSxROWS, --marker M, --separation M and --dictionary"},
      {{"--target", "aruco-grid", "--board", "5x4", "--marker", "0.03", "--separation", "0.01",
        "--dictionary", "6X6_50", "--first-marker", "40", "--intrinsics", camera_xml_, "--csv",
        Path("o.csv"), Path("x.png")},
       "beyond the 50 of ArUco dictionary 6X6_50"},
  };
  for (const auto& [arguments, message] : cases) {
    const Result result = Run(arguments);
    EXPECT_EQ(result.exit_code, 2) << message << "\n" << result.err;
    EXPECT_NE(result.err.find(message), std::string::npos) << result.err;
  }
}

// ViSP's calibration grid photographs (Debian's visp-images-data): four poses, one CSV line each.
TEST_F(PosesCommandTest, CircleGridOnViSPsGridPhotographs) {
  const std::string folder = std::string(EYELOOP_VISP_IMAGES_DIR) + "/calibration";
  if (!fs::exists(folder + "/grid36-01.pgm")) {
    GTEST_SKIP() << folder << "/grid36-01.pgm is absent (Debian's visp-images-data)";
  }
  std::vector<std::string> arguments = {
      "--target", "circle-grid",  "--board",         "6x6",   "--square",
      "0.034",    "--intrinsics", "551,543,309,246", "--csv", Path("grid.csv")};
  for (int k = 1; k <= 4; ++k)
    arguments.push_back(folder + "/grid36-0" + std::to_string(k) + ".pgm");
  const Result result = Run(arguments);
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  std::ifstream csv(Path("grid.csv"));
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 5);  // the header and one line per image
}

TEST_F(PosesCommandTest, AnUnreadableImageExits2NamingItBeforeWritingAnything) {
  WriteBoard(BoardPose(0.0, 0.2, 0.55), "good-1.png");
  std::ofstream(Path("bad-2.png")) << "not an image";
  const Result result =
      Run({"--target", "chessboard", "--board", "9x6", "--square", "0.025", "--intrinsics",
           camera_xml_, "--output-dir", Path("out"), Path("good-1.png"), Path("bad-2.png")});
  EXPECT_EQ(result.exit_code, 2) << result.out << result.err;
  EXPECT_NE(result.err.find(Path("bad-2.png") + ": not a readable image"), std::string::npos)
      << result.err;
  EXPECT_FALSE(fs::exists(Path("out")));
}

TEST_F(PosesCommandTest, BadOptionsExit2) {
  WriteBlank("x.png");
  const std::string image = Path("x.png");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--board", "9x6", "--square", "0.02", "--intrinsics", camera_xml_, "--csv", Path("o.csv"),
        image},
       "--target is required"},
      {{"--target", "qr", "--intrinsics", camera_xml_, "--csv", Path("o.csv"), image},
       "--target: expected apriltag, apriltag-grid, apriltag-bundle, chessboard, circle-grid, "
       "charuco or aruco-grid, got 'qr'"},
      {{"--target", "apriltag", "--intrinsics", camera_xml_, "--csv", Path("o.csv"), image},
       "needs --tag-size"},
      {{"--target", "apriltag", "--tag-size", "0.1", "--board", "9x6", "--intrinsics", camera_xml_,
        "--csv", Path("o.csv"), image},
       "--board is only for --target chessboard, circle-grid, charuco or a grid"},
      {{"--target", "chessboard", "--board", "9-6", "--square", "0.02", "--intrinsics", camera_xml_,
        "--csv", Path("o.csv"), image},
       "--board: expected COLSxROWS"},
      {{"--target", "chessboard", "--board", "9x6", "--square", "0.02", "--intrinsics", image,
        "--csv", Path("o.csv"), image},
       "not a camera intrinsics file"},
      {{"--target", "chessboard", "--board", "9x6", "--square", "0.02", "--csv", Path("o.csv"),
        image},
       "--intrinsics FILE|PX,PY,U0,V0 is required"},
      {{"--target", "chessboard", "--board", "9x6", "--square", "0.02", "--intrinsics",
        "600,600,320", "--csv", Path("o.csv"), image},
       "--intrinsics: expected 4"},
      {{"--target", "chessboard", "--board", "9x6", "--square", "0.02", "--intrinsics", camera_xml_,
        image},
       "nothing to write"},
      {{"--target", "chessboard", "--board", "9x6", "--square", "0.02", "--intrinsics", camera_xml_,
        "--camera-name", "Elbow", "--csv", Path("o.csv"), image},
       "no camera named 'Elbow'"},
      {{"--target", "chessboard", "--board", "9x6", "--square", "0.02", "--intrinsics",
        Path("missing.xml"), "--csv", Path("o.csv"), image},
       "missing.xml: cannot open file"},
      {{"--target", "chessboard", "--board", "9x6", "--square", "0.02", "--frobnicate"},
       "unknown option --frobnicate"},
  };
  for (const auto& [arguments, message] : cases) {
    const Result result = Run(arguments);
    EXPECT_EQ(result.exit_code, 2) << message << "\n" << result.out << result.err;
    EXPECT_NE(result.err.find(message), std::string::npos) << "expected '" << message << "' in:\n"
                                                           << result.err;
  }
}

TEST_F(PosesCommandTest, HelpDescribesTheOutputsAndExits0) {
  const Result result = Run({"--help"});
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.out.find("pose_cPo_<index>.yaml"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("--target apriltag|apriltag-grid|chessboard"), std::string::npos)
      << result.out;
}

// Issue 16: what poses saw in each image (the points its pose used, their reprojection RMS)
// goes with the pose files, and calibrate DIR reports it station by station, naming the image
// of a station it leaves out as an outlier.
TEST_F(PosesCommandTest, CalibrateReportsEachStationsPointsAndRmsFromThePoseFolder) {
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();
  eMc.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  eMc.translation() = Eigen::Vector3d(0.03, -0.02, 0.08);
  Eigen::Isometry3d fMo = Eigen::Isometry3d::Identity();
  fMo.translation() = Eigen::Vector3d(0.6, 0.1, -0.2);
  const fs::path out = directory_ / "out";
  fs::create_directories(out);
  std::vector<std::string> images;
  constexpr int kStations = 8;
  constexpr int kKnocked = 5;  // its robot pose is off by 3 degrees: an outlier
  for (int k = 1; k <= kStations; ++k) {
    const Eigen::Isometry3d cMo = BoardPose(0.8 * k, 0.15 + 0.05 * (k % 4), 0.55 + 0.02 * (k % 3));
    Eigen::Isometry3d fMe = fMo * cMo.inverse() * eMc.inverse();
    if (k == kKnocked) {
      fMe.linear() = fMe.linear() * Eigen::AngleAxisd(3.0 * kDegree, Eigen::Vector3d::UnitX());
    }
    const Eigen::Vector4d q = QuaternionWxyz(fMe.linear());
    vpPoseVector pose(vpHomogeneousMatrix(
        vpTranslationVector(fMe.translation().x(), fMe.translation().y(), fMe.translation().z()),
        vpQuaternionVector(q(1), q(2), q(3), q(0))));
    pose.saveYAML((out / ("pose_rPe_" + std::to_string(k) + ".yaml")).string(), pose);
    images.push_back(Path("view-" + std::to_string(k) + ".png"));
    WriteBoard(cMo, "view-" + std::to_string(k) + ".png");
  }
  std::vector<std::string> arguments = {"--target",     "chessboard", "--board",      "9x6",
                                        "--square",     "0.025",      "--intrinsics", camera_xml_,
                                        "--output-dir", out.string()};
  arguments.insert(arguments.end(), images.begin(), images.end());
  const Result poses = Run(arguments);
  ASSERT_EQ(poses.exit_code, 0) << poses.out << poses.err;
  ASSERT_TRUE(fs::exists(out / "pose_cPo_detections.csv")) << poses.out;

  const Result calibrate = CliFixture::Run("calibrate", {out.string(), "--json", Path("eMc.json")});
  ASSERT_EQ(calibrate.exit_code, 0) << calibrate.out << calibrate.err;
  EXPECT_NE(calibrate.out.find("target detections (" + (out / "pose_cPo_detections.csv").string() +
                               "): 8 of 8 stations, 54..54 points per pose (median 54)"),
            std::string::npos)
      << calibrate.out;
  EXPECT_NE(calibrate.out.find("station 4 (index 5, " + Path("view-5.png") + ": 54 points, RMS "),
            std::string::npos)
      << calibrate.out;
  std::ifstream file(Path("eMc.json"));
  const nlohmann::json report = nlohmann::json::parse(file);
  const nlohmann::json& stations = report.at("detections").at("stations");
  ASSERT_EQ(stations.size(), 8u);
  for (int k = 0; k < kStations; ++k) {
    const nlohmann::json& station = stations[static_cast<size_t>(k)];
    EXPECT_EQ(station.at("index"), k + 1);
    EXPECT_EQ(station.at("image"), images[static_cast<size_t>(k)]);
    EXPECT_EQ(station.at("points"), 54);
    EXPECT_LT(station.at("reprojection_rms_px").get<double>(), 0.2);
    EXPECT_EQ(station.at("outlier"), k + 1 == kKnocked) << "station " << k;
  }
}

TEST_F(PosesCommandTest, ABadDetectionsFileIsRefusedNamingItsLine) {
  std::mt19937 rng(3);
  const fs::path out = directory_ / "out";
  fs::create_directories(out);
  for (int k = 1; k <= 4; ++k) {
    for (const char* kind : {"rPe", "cPo"}) {
      vpPoseVector pose(0.1 * k, 0.02 * k * k, 0.3, 0.1 * k, -0.2 * k, 0.05 * k * k);
      pose.saveYAML(
          (out / ("pose_" + std::string(kind) + "_" + std::to_string(k) + ".yaml")).string(), pose);
    }
  }
  std::ofstream(out / "pose_cPo_detections.csv")
      << "index,points,rejected_points,reprojection_rms_px,image\n1,54,0,nan,a.png\n";
  const Result calibrate = CliFixture::Run("calibrate", {out.string()});
  EXPECT_EQ(calibrate.exit_code, 2) << calibrate.out;
  EXPECT_NE(calibrate.err.find("pose_cPo_detections.csv:2: column reprojection_rms_px"),
            std::string::npos)
      << calibrate.err;
}

}  // namespace
}  // namespace eyeloop
