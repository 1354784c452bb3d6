#include "vision/intrinsics_file.h"

#include "core/input_error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace eyeloop::vision {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A ROS camera_info YAML as camera_calibration_parsers writes it.
constexpr char kRosPlumbBob[] = R"(image_width: 640
image_height: 480
camera_name: wrist_camera
camera_matrix:
  rows: 3
  cols: 3
  data: [612.5, 0, 318.25, 0, 613.0, 242.75, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.30678, 0.0825017, 0.0028784, -0.00015829, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [538.63, 0, 457.698, 0, 0, 539.723, 297.003, 0, 0, 0, 1, 0]
)";

class IntrinsicsFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::path(::testing::TempDir()) /
                 ("eyeloop_intrinsics_file_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }

  std::string Write(const std::string& name, const std::string& text) const {
    const std::string path = (directory_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  // A file as OpenCV's own FileStorage writes it (cv::calibrateCamera's users save these).
  std::string WriteOpenCv(const std::string& name, const cv::Mat& distortion,
                          const std::string& extra_key = "", int extra_value = 0) const {
    const std::string path = (directory_ / name).string();
    cv::FileStorage storage(path, cv::FileStorage::WRITE);
    storage << "image_width" << 1280 << "image_height" << 720;
    storage << "camera_matrix"
            << (cv::Mat_<double>(3, 3) << 900.5, 0, 640.25, 0, 901.5, 359.75, 0, 0, 1);
    storage << "distortion_coefficients" << distortion;
    if (!extra_key.empty()) storage << extra_key << extra_value;
    return path;
  }

  static std::string ErrorOf(const std::string& path) {
    try {
      LoadIntrinsicsFile(path);
    } catch (const InputError& error) {
      return error.what();
    }
    return "no error";
  }

  fs::path directory_;
};

TEST_F(IntrinsicsFileTest, ReadsRosCameraInfo) {
  IntrinsicsFormat format = IntrinsicsFormat::kVispXml;
  const CameraIntrinsics camera = LoadIntrinsicsFile(Write("ros.yaml", kRosPlumbBob), {}, &format);
  EXPECT_EQ(format, IntrinsicsFormat::kRosCameraInfo);
  EXPECT_EQ(camera.px, 612.5);
  EXPECT_EQ(camera.py, 613.0);
  EXPECT_EQ(camera.u0, 318.25);
  EXPECT_EQ(camera.v0, 242.75);
  EXPECT_EQ(camera.image_width, 640u);
  EXPECT_EQ(camera.image_height, 480u);
  EXPECT_EQ(camera.distortion.model, DistortionModel::kRadialTangential);
  EXPECT_EQ(camera.distortion.coefficients[0], -0.30678);
  EXPECT_EQ(camera.distortion.coefficients[3], -0.00015829);
  EXPECT_EQ(camera.distortion.coefficients[5], 0.0);
}

TEST_F(IntrinsicsFileTest, ReadsRosRationalAndEquidistantModels) {
  std::string rational = kRosPlumbBob;
  rational.replace(rational.find("plumb_bob"), 9, "rational_polynomial");
  rational.replace(rational.find("cols: 5"), 7, "cols: 8");
  rational.replace(rational.find("-0.00015829, 0]"), 15, "-0.00015829, 0.01, 0.2, 0.03, 0.004]");
  const CameraIntrinsics camera = LoadIntrinsicsFile(Write("rational.yaml", rational));
  EXPECT_EQ(camera.distortion.model, DistortionModel::kRadialTangential);
  EXPECT_EQ(camera.distortion.coefficients[7], 0.004);

  std::string fisheye = kRosPlumbBob;
  fisheye.replace(fisheye.find("plumb_bob"), 9, "equidistant");
  fisheye.replace(fisheye.find("cols: 5"), 7, "cols: 4");
  fisheye.replace(fisheye.find("[-0.30678, 0.0825017, 0.0028784, -0.00015829, 0]"), 48,
                  "[-0.013, 0.021, -0.017, 0.004]");
  const CameraIntrinsics lens = LoadIntrinsicsFile(Write("fisheye.yaml", fisheye));
  EXPECT_EQ(lens.distortion.model, DistortionModel::kEquidistant);
  EXPECT_EQ(lens.distortion.coefficients[0], -0.013);
  EXPECT_EQ(lens.distortion.coefficients[3], 0.004);
}

TEST_F(IntrinsicsFileTest, ReadsOpenCvYamlAndXmlWithEveryCoefficientCount) {
  for (const int count : {4, 5, 8, 12, 14}) {
    cv::Mat distortion = cv::Mat::zeros(count, 1, CV_64F);
    distortion.at<double>(0) = -0.1;
    distortion.at<double>(3) = 0.001;
    if (count >= 12) distortion.at<double>(11) = 0.0003;
    for (const std::string extension : {".yaml", ".xml"}) {
      IntrinsicsFormat format = IntrinsicsFormat::kVispXml;
      const CameraIntrinsics camera = LoadIntrinsicsFile(
          WriteOpenCv("camera" + std::to_string(count) + extension, distortion), {}, &format);
      EXPECT_EQ(format, IntrinsicsFormat::kOpenCvStorage) << count << extension;
      EXPECT_EQ(camera.px, 900.5);
      EXPECT_EQ(camera.v0, 359.75);
      EXPECT_EQ(camera.image_width, 1280u);
      EXPECT_EQ(camera.distortion.model, DistortionModel::kRadialTangential);
      EXPECT_EQ(camera.distortion.coefficients[0], -0.1);
      EXPECT_EQ(camera.distortion.coefficients[3], 0.001);
      EXPECT_EQ(camera.distortion.coefficients[11], count >= 12 ? 0.0003 : 0.0);
    }
  }
}

TEST_F(IntrinsicsFileTest, ReadsOpenCvFisheyeFiles) {
  const cv::Mat coefficients = (cv::Mat_<double>(4, 1) << -0.013, 0.021, -0.017, 0.004);
  const CameraIntrinsics flagged =
      LoadIntrinsicsFile(WriteOpenCv("flagged.yaml", coefficients, "fisheye_model", 1));
  EXPECT_EQ(flagged.distortion.model, DistortionModel::kEquidistant);
  EXPECT_EQ(flagged.distortion.coefficients[1], 0.021);
  // Control: four coefficients without the flag are OpenCV's k1 k2 p1 p2.
  const CameraIntrinsics plain = LoadIntrinsicsFile(WriteOpenCv("plain.yaml", coefficients));
  EXPECT_EQ(plain.distortion.model, DistortionModel::kRadialTangential);
}

TEST_F(IntrinsicsFileTest, DetectsTheFormatFromTheContentNotTheName) {
  EXPECT_EQ(DetectIntrinsicsFormat(kRosPlumbBob, "x.xml"), IntrinsicsFormat::kRosCameraInfo);
  EXPECT_EQ(DetectIntrinsicsFormat("%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n", "x"),
            IntrinsicsFormat::kOpenCvStorage);
  EXPECT_EQ(DetectIntrinsicsFormat("\xEF\xBB\xBF <?xml version=\"1.0\"?>\n<opencv_storage>", "x"),
            IntrinsicsFormat::kOpenCvStorage);
  EXPECT_EQ(DetectIntrinsicsFormat("<?xml version=\"1.0\"?>\n<root><camera>", "x"),
            IntrinsicsFormat::kVispXml);
  EXPECT_THAT(ErrorOf(Write("notes.txt", "fx = 600\n")),
              HasSubstr("notes.txt: not a camera intrinsics file"));
}

TEST_F(IntrinsicsFileTest, NamesTheFieldThatIsWrong) {
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string text = kRosPlumbBob;
    text.replace(text.find(from), from.size(), to);
    return Write("edited.yaml", text);
  };
  EXPECT_THAT(ErrorOf(with("data: [612.5, 0,", "data: [612.5, 3,")), HasSubstr("skew"));
  EXPECT_THAT(ErrorOf(with("cols: 5", "cols: 6")), HasSubstr("'distortion_coefficients' says 1x6"));
  EXPECT_THAT(ErrorOf(with("plumb_bob", "kannala_brandt")),
              HasSubstr("distortion_model 'kannala_brandt' is not one eyeloop knows"));
  EXPECT_THAT(ErrorOf(with("image_width: 640", "image_width: -3")), HasSubstr("'image_width'"));
  EXPECT_THAT(ErrorOf(with("image_height: 480\n", "")), HasSubstr("'image_height'"));
  EXPECT_THAT(ErrorOf(with("612.5", "abc")), HasSubstr("'camera_matrix'"));
  EXPECT_THAT(ErrorOf(with("612.5", "1e400")), HasSubstr("camera_matrix"));
  EXPECT_THAT(ErrorOf(with("612.5", "-612.5")), HasSubstr("px > 0"));
  EXPECT_THAT(ErrorOf(with("camera_matrix:", "camera_matrices:")), HasSubstr("camera_matrix"));
  EXPECT_THAT(ErrorOf(with("data: [1, 0, 0, 0, 1, 0", "data: [1, 0, 0, 0, 1, 0 {{{")),
              HasSubstr("edited.yaml: cannot parse the file"));
  // A lens model that folds over inside the image is not that lens.
  EXPECT_THAT(ErrorOf(with("-0.30678, 0.0825017", "-0.9, 0.0")), HasSubstr("no inverse at pixel"));
}

// OpenCV 4.6's YAML parser throws std::length_error on a key that starts with ':', and loops
// forever on another (both found by camera_intrinsics_fuzzer): an empty key is refused, naming
// the line, before OpenCV reads the file.
TEST_F(IntrinsicsFileTest, AnEmptyKeyThatBreaksOpenCvsParserIsRefused) {
  const std::string aborts =
      "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
      "   :tdaa [ 600., 0., 320., 0., 600., 240., 0., 0., 1. ]\n";
  EXPECT_THAT(ErrorOf(Write("broken.yaml", aborts)),
              HasSubstr("broken.yaml:7: a YAML key is empty"));
  const std::string hangs =
      "%YAML:1.!opencv-matrix\n   rows: 3\n   cols: 3\n : [ -0.013, 0.021, -0.7, .0004 ]\n"
      "fispepeye_model: 0\n";
  EXPECT_THAT(ErrorOf(Write("hangs.yaml", hangs)),
              HasSubstr("hangs.yaml:1: not a %YAML directive"));
  const std::string key_hangs =
      "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 3\n : [ -0.013, 0.021 ]\n";
  EXPECT_THAT(ErrorOf(Write("key.yaml", key_hangs)), HasSubstr("key.yaml:4: a YAML key is empty"));
  // An indented first key, then a less indented line with "---" in it: another endless loop.
  EXPECT_THAT(
      ErrorOf(Write("indented.yaml", "%YAML:1.0\n  camera_matrix: [1]\nx---\nfisheye_model: 1\n")),
      HasSubstr("indented.yaml:2: the first key is indented"));
  EXPECT_THAT(ErrorOf(Write("commented.yaml", "%YAML:1.0\n# a comment\n\n a: 1\nx ---y\n#c\n")),
              HasSubstr("commented.yaml:4: the first key is indented"));
  // A line starting with '-' that is not "---" alone: "----t" then "-" loops too.
  EXPECT_THAT(ErrorOf(Write("dashes.yaml", "%YAML:1.0\n---- image_width: 640\n-\n\n")),
              HasSubstr("dashes.yaml:2: a line starting with '-' that is not the document marker"));
  EXPECT_THAT(ErrorOf(Write("item.yaml", "%YAML:1.0\n---\nimage_width: 640\n- 1\n")),
              HasSubstr("item.yaml:4: a line starting with '-'"));
  // A second document would escape the rules above: refused, whatever it holds.
  EXPECT_THAT(
      ErrorOf(Write("second.yaml", "%YAML:1.0\na: 1\n...\n---\n  data: [1]\ndi---\ne: 1\n")),
      HasSubstr("second.yaml:3: a second YAML document"));
  EXPECT_THAT(ErrorOf(Write("ros.yaml", "camera_matrix: 1\n---\n  data: [1]\ndi---\ne: 1\n")),
              HasSubstr("ros.yaml:2: a second YAML document"));
  EXPECT_THAT(ErrorOf(Write("dots.yaml", "%YAML:1.0\na: 1\n...\n ---- image_width: 640\n -\n\n")),
              HasSubstr("dots.yaml:3: a second YAML document"));
}

// OpenCV 4.6's parser dereferences a null pointer on this OpenCV XML with NUL and 0xFF bytes
// (found by camera_intrinsics_fuzzer): such a file is refused as not text before OpenCV reads it.
TEST_F(IntrinsicsFileTest, BinaryBytesNeverReachOpenCvsParser) {
  std::string text =
      "<?xml version=\"1.0\"?>\n<opencv_storage>\n<camera_matrix type_id=\"opencv-matrix";
  text +=
      std::string(2, '\xff') + std::string(1, '\0') + "\">\n</camera_matrix>\n</opencv_storage>\n";
  EXPECT_THAT(ErrorOf(Write("binary.xml", text)), HasSubstr("binary.xml:3: not text"));
  EXPECT_THAT(ErrorOf(Write("nul.yaml", std::string("%YAML:1.0\n---\na: 1") + '\0' + "\n")),
              HasSubstr("nul.yaml:3: not text"));
}

TEST_F(IntrinsicsFileTest, RefusesTiltedSensorsAndWrongCounts) {
  cv::Mat tilted = cv::Mat::zeros(14, 1, CV_64F);
  tilted.at<double>(12) = 0.01;
  EXPECT_THAT(ErrorOf(WriteOpenCv("tilted.yaml", tilted)), HasSubstr("tilted-sensor"));
  EXPECT_THAT(ErrorOf(WriteOpenCv("six.yaml", cv::Mat::zeros(6, 1, CV_64F))),
              HasSubstr("has 6 values"));
  EXPECT_THAT(
      ErrorOf(WriteOpenCv("fisheye5.yaml", cv::Mat::zeros(5, 1, CV_64F), "fisheye_model", 1)),
      HasSubstr("equidistant (fisheye) model has 4"));
}

TEST_F(IntrinsicsFileTest, TheImageSizeAskedForMustMatchTheFile) {
  IntrinsicsSelection selection;
  selection.image_width = 1280;
  selection.image_height = 720;
  const std::string path = Write("ros.yaml", kRosPlumbBob);
  try {
    LoadIntrinsicsFile(path, selection);
    ADD_FAILURE() << "a 640x480 calibration was taken for 1280x720 images";
  } catch (const InputError& error) {
    EXPECT_THAT(error.what(), HasSubstr("for 640x480 images, not 1280x720"));
  }
  selection.image_width = 640;
  selection.image_height = 480;
  EXPECT_NO_THROW(LoadIntrinsicsFile(path, selection));
}

}  // namespace
}  // namespace eyeloop::vision
