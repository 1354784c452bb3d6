// io/moveit_samples.h: MoveIt's pose samples, the real set and malformed ones.
#include "io/moveit_samples.h"

#include "test_utilities/station_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace eyeloop::io {
namespace {

// ---- MoveIt samples ----

TEST_F(StationIoTest, MoveItSamplesGiveFiftyStationsInTheirFrames) {
  if (!fs::exists(kMoveItSamples)) GTEST_SKIP() << "no shared data at " << kMoveItSamples;
  const std::vector<Station> stations = ReadMoveItSamples(kMoveItSamples);
  ASSERT_EQ(stations.size(), 50u);
  // The first item's matrices, copied from the file (row-major).
  Eigen::Matrix4d eef_wrt_world;
  eef_wrt_world << -0.7577318022980202, 0.29814056617749213, 0.580478008701069, 0.263275187959874,
      -0.4583853477623783, -0.8762966149533764, -0.14828053000315794, 0.11594185945790944,
      0.4644624729113832, -0.3784394871318509, 0.8006610805056183, 0.03908420968284165, 0, 0, 0, 1;
  Eigen::Matrix4d obj_wrt_sensor;
  obj_wrt_sensor << -0.6639175139734922, -0.7463262579230647, 0.047017564524481935,
      0.2174373617805338, -0.7470987509137303, 0.664710924967738, 0.0016860046497180023,
      0.07975562167402647, -0.03251139834586367, -0.03400739571165743, -0.9988926398840412,
      0.9215995861113058, 0, 0, 0, 1;
  EXPECT_TRUE(MatricesNear(stations[0].fMe.matrix(), eef_wrt_world, 0.0));
  EXPECT_TRUE(MatricesNear(stations[0].cMo.matrix(), obj_wrt_sensor, 0.0));

  // Frames: eye-to-hand, eMo = inv(fMe) fMc cMo is the same at every station, with fMc the
  // reference camera pose of the data README.
  Eigen::Isometry3d fMc = Eigen::Isometry3d::Identity();
  fMc.linear() = (Eigen::AngleAxisd(0.230, Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(-2.540, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(1.950, Eigen::Vector3d::UnitZ()))
                     .toRotationMatrix();
  fMc.translation() = Eigen::Vector3d(0.659, -0.249, 0.830);
  // Measured spread from station 0: 0.67 deg, 11.6 mm (the reference is rounded to 1 mm and
  // 1 mrad); with fMe not inverted, or cMo inverted, it exceeds 69 deg and 0.9 m.
  const double kMoveItAngleSpread = 2.0 * M_PI / 180, kMoveItDistanceSpread = 0.03;
  const Eigen::Isometry3d eMo_0 = stations[0].fMe.inverse() * fMc * stations[0].cMo;
  for (size_t i = 1; i < stations.size(); ++i) {
    EXPECT_TRUE(PosesNear(stations[i].fMe.inverse() * fMc * stations[i].cMo, eMo_0,
                          kMoveItAngleSpread, kMoveItDistanceSpread))
        << "station " << i;
  }
}

class MoveItErrorTest : public StationIoTest {
 protected:
  static std::string Matrix(double tx) {
    return "[[1,0,0," + std::to_string(tx) + "],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
  }
  static std::string Item(double tx) { return "[" + Matrix(tx) + "," + Matrix(0.5) + "]"; }
  std::string Error(const std::string& json) const {
    const std::string path = Path("samples.json");
    WriteText(path, json);
    return InputErrorMessage([&] { ReadMoveItSamples(path); });
  }
  const std::string three_ = Item(0.1) + "," + Item(0.2) + "," + Item(0.3);
};

TEST_F(MoveItErrorTest, ReadsSyntheticSamples) {
  const std::string path = Path("samples.json");
  WriteText(path, "[" + three_ + "]");
  const std::vector<Station> stations = ReadMoveItSamples(path);
  ASSERT_EQ(stations.size(), 3u);
  EXPECT_EQ(stations[2].fMe.translation().x(), 0.3);
  EXPECT_EQ(stations[2].cMo.translation().x(), 0.5);
}

TEST_F(MoveItErrorTest, BadJsonAndStructure) {
  EXPECT_THAT(InputErrorMessage([&] { ReadMoveItSamples(Path("absent.json")); }),
              AllOf(HasSubstr("absent.json"), HasSubstr("cannot open file")));
  EXPECT_THAT(Error("[" + three_ + ",]"),
              AllOf(HasSubstr("samples.json: not valid JSON"), HasSubstr("line 1")));
  EXPECT_THAT(Error("{\"a\": 1}"), HasSubstr("samples.json: expected a JSON list"));
  EXPECT_THAT(Error("[" + three_ + ",[" + Matrix(0.4) + "]]"),
              HasSubstr("samples.json: item [3]: expected [eef_wrt_world, obj_wrt_sensor], "
                        "found a list of 1"));
  EXPECT_THAT(Error("[" + three_ + ",[[[1,0,0],[0,1,0],[0,0,1],[0,0,0]]," + Matrix(0) + "]]"),
              HasSubstr("samples.json: item [3][0] (eef_wrt_world): row 0 is not a list of 4"));
  EXPECT_THAT(
      Error("[" + three_ + ",[" + Matrix(0.4) + ",[[1,0,0,\"x\"],[0,1,0,0],[0,0,1,0],[0,0,0,1]]]]"),
      HasSubstr("item [3][1] (obj_wrt_sensor): element (0, 3) is not a number: \"x\""));
  EXPECT_THAT(
      Error("[" + three_ + ",[[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]]," + Matrix(0) + "]]"),
      HasSubstr("item [3][0] (eef_wrt_world): bottom row is [0, 0, 1, 1]"));
  EXPECT_THAT(
      Error("[" + three_ + ",[[[1,0,0,0],[0,1,0.1,0],[0,0,1,0],[0,0,0,1]]," + Matrix(0) + "]]"),
      HasSubstr("item [3][0] (eef_wrt_world): rotation is not orthonormal"));
}

TEST_F(MoveItErrorTest, DuplicatesAndTooFewSamples) {
  EXPECT_THAT(Error("[" + three_ + "," + Item(0.2) + "]"),
              HasSubstr("samples.json: item [3] is identical to item [1]"));
  EXPECT_THAT(Error("[" + Item(0.1) + "," + Item(0.2) + "]"),
              HasSubstr("samples.json: 2 sample(s); at least 3"));
}

TEST_F(MoveItErrorTest, DeepElementTrailingGarbageAndAFolderAreRefusedByName) {
  // A 100000-deep array as a matrix element: refused before anything recurses into it.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_THAT(Error("[" + three_ + ",[" + Matrix(0.4) + ",[[1,0,0," + deep +
                    "],[0,1,0,0],[0,0,1,0],[0,0,0,1]]]]"),
              HasSubstr("samples.json: line 1, column"));
  // Control: a shallow array there is named as not a number, its text cut short.
  std::string long_list = "[1";
  for (int k = 0; k < 500; ++k) long_list += ",1";
  const std::string message = Error("[" + three_ + ",[" + Matrix(0.4) + ",[[1,0,0," + long_list +
                                    "]],[0,1,0,0],[0,0,1,0],[0,0,0,1]]]]");
  EXPECT_THAT(message, HasSubstr("element (0, 3) is not a number: [1,1,1"));
  EXPECT_LT(message.size(), 300u);
  EXPECT_THAT(Error("[" + three_ + "] []"), HasSubstr("samples.json: not valid JSON at line 1"));
  EXPECT_THAT(InputErrorMessage([&] { ReadMoveItSamples(folder_.string()); }),
              HasSubstr(": cannot open file: it is a folder"));
}

}  // namespace
}  // namespace eyeloop::io
