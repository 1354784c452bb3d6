#include "io/moveit_samples.h"
#include "io/stations_csv.h"
#include "io/visp_pose_yaml.h"

#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpPoseVector.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace eyeloop::io {

using calib::Station;
namespace {

namespace fs = std::filesystem;
using test::MatricesNear;
using test::PosesNear;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kVispTutorialFolder = EYELOOP_SHARED_DATA_DIR "/handeye/visp-3.5-tutorial";
const std::string kMoveItSamples =
    EYELOOP_SHARED_DATA_DIR "/handeye/moveit-eye-to-hand/pose_samples.json";

// The message of the InputError that `action` throws; a test failure if it throws none.
std::string InputErrorMessage(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError was thrown";
  return "<no InputError>";
}

std::string ReadText(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary);
  file << text;
  ASSERT_TRUE(file.good()) << path;
}

// aMb from a ViSP theta-u pose vector, computed with Eigen (independently of ViSP).
Eigen::Isometry3d PoseFromThetaU(double tx, double ty, double tz, double tux, double tuy,
                                 double tuz) {
  const Eigen::Vector3d theta_u(tux, tuy, tuz);
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
  aMb.linear() = Eigen::AngleAxisd(theta_u.norm(), theta_u.normalized()).toRotationMatrix();
  aMb.translation() = Eigen::Vector3d(tx, ty, tz);
  return aMb;
}

Eigen::Isometry3d PoseFromVisp(const vpHomogeneousMatrix& visp_aMb) {
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 4; ++c) aMb.matrix()(r, c) = visp_aMb[r][c];
  }
  return aMb;
}

std::vector<Station> RandomStations(std::mt19937& rng, int count) {
  std::vector<Station> stations(static_cast<size_t>(count));
  for (Station& station : stations) {
    station.fMe = test::RandomPose(rng, M_PI, 1.5);
    station.cMo = test::RandomPose(rng, M_PI, 1.0);
  }
  return stations;
}

// A CSV station line; `fMe_q` and `cMo_q` are (w, x, y, z) written as given.
std::string CsvLine(const Eigen::Vector3d& fMe_t, const Eigen::Vector4d& fMe_q,
                    const Eigen::Vector3d& cMo_t, const Eigen::Vector4d& cMo_q) {
  std::string line;
  char buffer[64];
  const auto append = [&](double value) {
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
    line += (line.empty() ? "" : ",") + std::string(buffer);
  };
  for (int i = 0; i < 3; ++i) append(fMe_t[i]);
  for (int i = 0; i < 4; ++i) append(fMe_q[i]);
  for (int i = 0; i < 3; ++i) append(cMo_t[i]);
  for (int i = 0; i < 4; ++i) append(cMo_q[i]);
  return line + "\n";
}

// Distinct valid station lines: station k has fMe translation (k, 0, 0).
std::string GoodCsvLine(int k) {
  const Eigen::Vector4d identity(1, 0, 0, 0);
  const Eigen::Vector4d quarter_turn_z(std::sqrt(0.5), 0, 0, std::sqrt(0.5));
  return CsvLine(Eigen::Vector3d(k, 0.25, -0.5), identity, Eigen::Vector3d(0.1, 0.2, 1.0 + k),
                 quarter_turn_z);
}

std::string Header() { return std::string(kStationsCsvHeader) + "\n"; }

// Every test works in its own fresh folder under ::testing::TempDir().
class StationIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = fs::path(::testing::TempDir()) / ("eyeloop_station_io_" + std::to_string(::getpid()) +
                                                "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }

  std::string Path(const std::string& name) const { return (folder_ / name).string(); }

  // Writes `text` as poses.csv and returns its path.
  std::string Csv(const std::string& text) const {
    const std::string path = Path("poses.csv");
    WriteText(path, text);
    return path;
  }

  std::string CsvError(const std::string& text) const {
    const std::string path = Csv(text);
    return InputErrorMessage([&] { ReadStationsCsv(path); });
  }

  // Writes pose_<kind>_<index>.yaml in `folder` for every index.
  static void WriteVispFiles(const std::string& folder, const std::string& kind,
                             const std::vector<int>& indices, std::mt19937& rng) {
    for (int index : indices) {
      WriteVispPose(folder + "/pose_" + kind + "_" + std::to_string(index) + ".yaml",
                    test::RandomPose(rng, M_PI, 1.0));
    }
  }

  std::vector<std::string> FolderContents() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path folder_;
};

// ---- Interchange CSV ----

TEST_F(StationIoTest, CsvRoundTripIsExactToOneEMinus15) {
  std::mt19937 rng(2024);
  const std::vector<Station> stations = RandomStations(rng, 25);
  const std::string path = Path("poses.csv");
  WriteStationsCsv(path, stations);
  const std::string text = ReadText(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), kStationsCsvHeader);

  const std::vector<Station> read = ReadStationsCsv(path);
  ASSERT_EQ(read.size(), stations.size());
  for (size_t i = 0; i < stations.size(); ++i) {
    EXPECT_TRUE(MatricesNear(read[i].fMe.matrix(), stations[i].fMe.matrix(), 1e-15)) << i;
    EXPECT_TRUE(MatricesNear(read[i].cMo.matrix(), stations[i].cMo.matrix(), 1e-15)) << i;
  }
  // Translations are stored as they are: %.17g gives back the same doubles. (Rotations pass
  // through a quaternion, so only the 1e-15 above holds for them.)
  for (size_t i = 0; i < stations.size(); ++i) {
    EXPECT_EQ(read[i].fMe.translation(), stations[i].fMe.translation()) << i;
    EXPECT_EQ(read[i].cMo.translation(), stations[i].cMo.translation()) << i;
  }
  // Writing over an existing file replaces it and leaves no temporary file behind.
  WriteStationsCsv(path, std::vector<Station>(stations.begin(), stations.begin() + 3));
  EXPECT_EQ(ReadStationsCsv(path).size(), 3u);
  EXPECT_EQ(FolderContents(), std::vector<std::string>{"poses.csv"});
}

TEST_F(StationIoTest, CsvAllowsCommentsBlankLinesSpacesAndCrLf) {
  const std::string path = Csv("# recorded by hand\n\n  # indented comment\n" + Header() +
                               GoodCsvLine(0) + "\r\n" + "# between stations\n   \n" +
                               " 1 , 0.25,-0.5,1,0,0,0,0.1,0.2,2,0.70710678118654757,0,"
                               "0,0.70710678118654757\r\n" +
                               GoodCsvLine(2));
  const std::vector<Station> stations = ReadStationsCsv(path);
  ASSERT_EQ(stations.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(MatricesNear(stations[k].fMe.translation(), Eigen::Vector3d(k, 0.25, -0.5), 0.0));
    EXPECT_TRUE(MatricesNear(stations[k].cMo.linear(),
                             Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix(),
                             4 * test::kEpsilon));
  }
}

TEST_F(StationIoTest, CsvNormalisesQuaternionsWithinTolerance) {
  const std::string path = Csv(Header() + GoodCsvLine(0) + GoodCsvLine(1) +
                               CsvLine(Eigen::Vector3d(5, 0, 0), Eigen::Vector4d(0, 0, 0, 1.0009),
                                       Eigen::Vector3d(0, 0, 1), Eigen::Vector4d(0.9991, 0, 0, 0)));
  const std::vector<Station> stations = ReadStationsCsv(path);
  ASSERT_EQ(stations.size(), 3u);
  EXPECT_TRUE(MatricesNear(stations[2].fMe.linear(),
                           Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix(), 0.0));
  EXPECT_TRUE(MatricesNear(stations[2].cMo.linear(), Eigen::Matrix3d::Identity(), 0.0));
}

TEST_F(StationIoTest, CsvCannotOpen) {
  const std::string path = Path("absent.csv");
  EXPECT_THAT(InputErrorMessage([&] { ReadStationsCsv(path); }),
              AllOf(HasSubstr(path), HasSubstr("cannot open file")));
  EXPECT_THAT(InputErrorMessage([&] { ReadStationsCsv(folder_.string()); }),
              AllOf(HasSubstr(folder_.string()), HasSubstr("cannot open file")));
}

TEST_F(StationIoTest, CsvMissingHeaderSaysWhatWasExpected) {
  EXPECT_THAT(
      CsvError(GoodCsvLine(0) + GoodCsvLine(1) + GoodCsvLine(2)),
      AllOf(HasSubstr("poses.csv:1: missing header"),
            HasSubstr(std::string("expected '") + kStationsCsvHeader + "' before the stations")));
}

TEST_F(StationIoTest, CsvWrongHeaderSaysWhatWasExpectedAndFound) {
  std::string header = kStationsCsvHeader;
  header.replace(header.find("cMo_qw"), 6, "cMo_qW");
  EXPECT_THAT(CsvError("# comment\n\n" + header + "\n" + GoodCsvLine(0)),
              AllOf(HasSubstr("poses.csv:3: wrong header"),
                    HasSubstr("expected '" + std::string(kStationsCsvHeader) + "'"),
                    HasSubstr("(column 11 is 'cMo_qW', expected 'cMo_qw')")));
  EXPECT_THAT(CsvError("fMe_tx,fMe_ty\n" + GoodCsvLine(0)),
              HasSubstr("poses.csv:1: wrong header; expected '" + std::string(kStationsCsvHeader) +
                        "', found 'fMe_tx,fMe_ty' (2 columns, expected 14)"));
}

TEST_F(StationIoTest, CsvEmptyFileHasNoHeader) {
  EXPECT_THAT(CsvError(""),
              AllOf(HasSubstr("poses.csv:1: no header line"), HasSubstr(kStationsCsvHeader)));
}

TEST_F(StationIoTest, CsvWrongColumnCountSaysHowMany) {
  std::string short_line = GoodCsvLine(1);
  short_line = short_line.substr(0, short_line.rfind(',')) + "\n";
  EXPECT_THAT(CsvError(Header() + GoodCsvLine(0) + short_line + GoodCsvLine(2)),
              HasSubstr("poses.csv:3: 13 columns, expected 14"));
  EXPECT_THAT(CsvError(Header() + GoodCsvLine(0) + GoodCsvLine(1) + "1,2\n"),
              HasSubstr("poses.csv:4: 2 columns, expected 14"));
}

TEST_F(StationIoTest, CsvFieldThatIsNotANumberIsQuotedWithItsColumn) {
  std::string line = GoodCsvLine(1);
  // Replace the 12th field (cMo_qx).
  size_t start = 0;
  for (int i = 0; i < 11; ++i) start = line.find(',', start) + 1;
  line.replace(start, line.find(',', start) - start, "abc");
  EXPECT_THAT(CsvError(Header() + GoodCsvLine(0) + GoodCsvLine(2) + line),
              HasSubstr("poses.csv:4: column cMo_qx: 'abc' is not a number"));
  EXPECT_THAT(CsvError(Header() + "0,0,,1,0,0,0,0,0,0,1,0,0,0\n"),
              HasSubstr("poses.csv:2: column fMe_tz is empty"));
  EXPECT_THAT(CsvError(Header() + "0,0,0.5.1,1,0,0,0,0,0,0,1,0,0,0\n"),
              HasSubstr("poses.csv:2: column fMe_tz: '0.5.1' is not a number"));
}

TEST_F(StationIoTest, CsvNanAndInfAreRejected) {
  EXPECT_THAT(CsvError(Header() + GoodCsvLine(0) + "0,0,nan,1,0,0,0,0,0,0,1,0,0,0\n"),
              HasSubstr("poses.csv:3: column fMe_tz is 'nan', not finite"));
  EXPECT_THAT(CsvError(Header() + "0,0,0,1,0,0,0,-inf,0,0,1,0,0,0\n"),
              HasSubstr("poses.csv:2: column cMo_tx is '-inf', not finite"));
  EXPECT_THAT(CsvError(Header() + "0,0,0,1,0,0,0,1e999,0,0,1,0,0,0\n"),
              HasSubstr("poses.csv:2: column cMo_tx: '1e999' is out of the range"));
}

TEST_F(StationIoTest, CsvQuaternionNormFarFromOneNamesThePose) {
  std::string text = Header();                          // line 1
  for (int k = 0; k < 12; ++k) text += GoodCsvLine(k);  // lines 2..13
  text += CsvLine(Eigen::Vector3d(20, 0, 0), Eigen::Vector4d(1, 0, 0, 0), Eigen::Vector3d(0, 0, 1),
                  Eigen::Vector4d::Zero());  // line 14
  EXPECT_THAT(CsvError(text), HasSubstr("poses.csv:14: cMo quaternion has norm 0"));
  EXPECT_THAT(CsvError(Header() + CsvLine(Eigen::Vector3d::Zero(), Eigen::Vector4d(0, 1.01, 0, 0),
                                          Eigen::Vector3d::Zero(), Eigen::Vector4d(1, 0, 0, 0))),
              HasSubstr("poses.csv:2: fMe quaternion has norm 1.01"));
}

TEST_F(StationIoTest, CsvDuplicateStationNamesBothLines) {
  EXPECT_THAT(CsvError(Header() + GoodCsvLine(0) + GoodCsvLine(1) + "# gap\n" + GoodCsvLine(2) +
                       GoodCsvLine(1)),
              HasSubstr("poses.csv:6: station identical to the one on line 3"));
  // The same rotation written with the opposite quaternion is the same station.
  const Eigen::Vector4d q(0.5, 0.5, 0.5, 0.5);
  const std::string a = CsvLine(Eigen::Vector3d(1, 2, 3), q, Eigen::Vector3d(4, 5, 6), q);
  const std::string b = CsvLine(Eigen::Vector3d(1, 2, 3), -q, Eigen::Vector3d(4, 5, 6), q);
  EXPECT_THAT(CsvError(Header() + a + GoodCsvLine(0) + b),
              HasSubstr("poses.csv:4: station identical to the one on line 2"));
  // 1e-9 apart is not a duplicate.
  const std::string c = CsvLine(Eigen::Vector3d(1, 2, 3 + 1e-9), q, Eigen::Vector3d(4, 5, 6), q);
  EXPECT_EQ(ReadStationsCsv(Csv(Header() + a + GoodCsvLine(0) + c)).size(), 3u);
}

TEST_F(StationIoTest, CsvFewerThanThreeStationsNamesTheCount) {
  EXPECT_THAT(
      CsvError(Header() + GoodCsvLine(0) + GoodCsvLine(1)),
      AllOf(HasSubstr("poses.csv:3:"), HasSubstr("after 2 station(s)"), HasSubstr("at least 3")));
  EXPECT_THAT(CsvError(Header()), HasSubstr("poses.csv:1: end of file after 0 station(s)"));
}

// ---- Robot-pose CSV (autocalibration: camera poses come from the images) ----

TEST_F(StationIoTest, RobotPosesCsvReadsFmeColumnsAndRefusesStationFilesAndDuplicates) {
  std::mt19937 rng(31);
  std::vector<Station> stations = RandomStations(rng, 4);
  WriteStationsCsv(Path("stations.csv"), stations);
  // A station CSV is not a robot-pose CSV: the header says which columns it expected.
  EXPECT_THAT(InputErrorMessage([&] { ReadRobotPosesCsv(Path("stations.csv")); }),
              HasSubstr(std::string("wrong header; expected '") + kRobotPosesCsvHeader));
  // The robot-pose form of the same stations: fMe's seven columns.
  std::vector<Eigen::Isometry3d> fMe;
  for (const Station& station : stations) fMe.push_back(station.fMe);
  WriteRobotPosesCsv(Path("robot_poses.csv"), fMe);
  const std::string text = ReadText(Path("robot_poses.csv"));
  EXPECT_EQ(text.substr(0, text.find('\n')), kRobotPosesCsvHeader);
  const size_t second_line = text.find('\n') + 1;
  const std::string first_line =
      text.substr(second_line, text.find('\n', second_line) + 1 - second_line);
  const std::vector<Eigen::Isometry3d> poses = ReadRobotPosesCsv(Path("robot_poses.csv"));
  ASSERT_EQ(poses.size(), stations.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_TRUE(MatricesNear(poses[i].matrix(), stations[i].fMe.matrix(), 1e-15)) << i;
  }
  // The same pose twice: no motion between them.
  EXPECT_THAT(InputErrorMessage([&] { ReadRobotPosesCsv(Csv(text + first_line)); }),
              HasSubstr("poses.csv:6: robot pose identical to the one on line 2"));
  EXPECT_THAT(InputErrorMessage([&] {
                ReadRobotPosesCsv(Csv(std::string(kRobotPosesCsvHeader) + "\n0,0,0,1,0,0,0,9\n"));
              }),
              HasSubstr("poses.csv:2: 8 columns, expected 7"));
  EXPECT_THAT(InputErrorMessage([&] {
                ReadRobotPosesCsv(Csv(std::string(kRobotPosesCsvHeader) + "\n0,0,0,1,0,0,0\n"));
              }),
              HasSubstr("after 1 robot pose(s); at least 3 are needed"));
}

TEST_F(StationIoTest, VispRobotPoseFolderReadsFPeFilesAloneInIndexOrder) {
  std::mt19937 rng(37);
  std::vector<Eigen::Isometry3d> written;
  for (int i : {2, 10, 1}) {
    written.push_back(test::RandomPose(rng, M_PI, 1.0));
    WriteVispPose(Path("pose_fPe_" + std::to_string(i) + ".yaml"), written.back());
  }
  WriteVispFiles(folder_.string(), "cPo", {1}, rng);  // ignored: no camera poses are needed
  const std::vector<Eigen::Isometry3d> poses = ReadVispRobotPoseFolder(folder_.string());
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_TRUE(PosesNear(poses[0], written[2], 1e-14, 1e-15));  // index 1
  EXPECT_TRUE(PosesNear(poses[1], written[0], 1e-14, 1e-15));  // index 2
  EXPECT_TRUE(PosesNear(poses[2], written[1], 1e-14, 1e-15));  // index 10
  WriteVispPose(Path("pose_fPe_11.yaml"), written[0]);
  EXPECT_THAT(InputErrorMessage([&] { ReadVispRobotPoseFolder(folder_.string()); }),
              HasSubstr("pose_fPe_11.yaml is identical to pose_fPe_2.yaml"));
  fs::remove_all(folder_);
  fs::create_directories(folder_);
  WriteVispFiles(folder_.string(), "cPo", {1, 2, 3}, rng);
  EXPECT_THAT(InputErrorMessage([&] { ReadVispRobotPoseFolder(folder_.string()); }),
              HasSubstr("no robot pose files"));
}

TEST_F(StationIoTest, CsvWriteRejectsInvalidPosesAndLeavesTheOldFileAlone) {
  std::mt19937 rng(5);
  const std::string path = Path("poses.csv");
  WriteStationsCsv(path, RandomStations(rng, 3));
  const std::string before = ReadText(path);
  std::vector<Station> bad = RandomStations(rng, 4);
  bad[2].cMo.linear() *= 2.0;
  EXPECT_THAT(InputErrorMessage([&] { WriteStationsCsv(path, bad); }),
              AllOf(HasSubstr(path), HasSubstr("station 2 cMo"), HasSubstr("not orthonormal")));
  EXPECT_EQ(ReadText(path), before);
  EXPECT_EQ(FolderContents(), std::vector<std::string>{"poses.csv"});
  EXPECT_THAT(InputErrorMessage([&] {
                WriteStationsCsv(Path("no_such_folder/poses.csv"), RandomStations(rng, 3));
              }),
              AllOf(HasSubstr("no_such_folder/poses.csv"), HasSubstr("cannot write")));
}

// ---- ViSP pose files ----

TEST_F(StationIoTest, VispTutorialFolderGivesEightStationsMatchingTheFiles) {
  if (!fs::is_directory(kVispTutorialFolder)) {
    GTEST_SKIP() << "no shared data at " << kVispTutorialFolder;
  }
  const std::vector<Station> stations = ReadVispPoseFolder(kVispTutorialFolder);
  ASSERT_EQ(stations.size(), 8u);
  // pose_fPe_1.yaml and pose_cPo_1.yaml, values copied from the files.
  const Eigen::Isometry3d fMe_1 =
      PoseFromThetaU(0.400422, -0.0262847, 0.365594, 3.12734, -0.0857978, -0.0168582);
  const Eigen::Isometry3d cMo_1 =
      PoseFromThetaU(0.117251, 0.0573678, 0.321768, 0.0286076, -0.107895, 3.06934);
  EXPECT_TRUE(MatricesNear(stations[0].fMe.matrix(), fMe_1.matrix(), 1e-12));
  EXPECT_TRUE(MatricesNear(stations[0].cMo.matrix(), cMo_1.matrix(), 1e-12));

  // Frames: with ViSP's own eMc (data README), fMo = fMe eMc cMo is the same at every station
  // (ViSP finds a 0.4 deg / 2.8 mm spread; from station 0 it is up to 1.06 deg / 2.9 mm); a
  // swapped or inverted pose would scatter it by far.
  const Eigen::Isometry3d eMc = PoseFromThetaU(0.05345567035, -0.009516983454, -0.04510223842,
                                               -0.0234728216, -0.07938837693, 1.574587196);
  const Eigen::Isometry3d fMo_0 = stations[0].fMe * eMc * stations[0].cMo;
  for (size_t i = 1; i < stations.size(); ++i) {
    EXPECT_TRUE(PosesNear(stations[i].fMe * eMc * stations[i].cMo, fMo_0, 2.0 * M_PI / 180, 0.01))
        << "station " << i;
  }
}

TEST_F(StationIoTest, VispFolderSortsIndicesNumericallyFromZero) {
  std::mt19937 rng(17);
  std::vector<Station> written(12);
  for (int i = 0; i < 12; ++i) {  // indices 0..11: lexicographic order would put 10 after 1
    written[i].fMe = test::RandomPose(rng, M_PI, 1.0);
    written[i].cMo = test::RandomPose(rng, M_PI, 1.0);
    WriteVispPose(Path("pose_fPe_" + std::to_string(i) + ".yaml"), written[i].fMe);
    WriteVispPose(Path("pose_cPo_" + std::to_string(i) + ".yaml"), written[i].cMo);
  }
  WriteText(Path("camera.xml"), "<not a pose file/>");  // other files are ignored
  WriteText(Path("pose_eMc.yaml"), "rows: 6\n");
  const std::vector<Station> stations = ReadVispPoseFolder(folder_.string());
  ASSERT_EQ(stations.size(), 12u);
  for (int i = 0; i < 12; ++i) {
    EXPECT_TRUE(PosesNear(stations[i].fMe, written[i].fMe, 1e-14, 1e-15)) << "index " << i;
    EXPECT_TRUE(PosesNear(stations[i].cMo, written[i].cMo, 1e-14, 1e-15)) << "index " << i;
  }
}

TEST_F(StationIoTest, VispFolderWithRPeFilesAndGapsFromOne) {
  std::mt19937 rng(19);
  WriteVispFiles(folder_.string(), "rPe", {1, 2, 5}, rng);
  WriteVispFiles(folder_.string(), "cPo", {1, 2, 5}, rng);
  const Eigen::Isometry3d rMe_5 = ReadVispPose(Path("pose_rPe_5.yaml"));
  const std::vector<Station> stations = ReadVispPoseFolder(folder_.string());
  ASSERT_EQ(stations.size(), 3u);
  EXPECT_TRUE(MatricesNear(stations[2].fMe.matrix(), rMe_5.matrix(), 0.0));
}

TEST_F(StationIoTest, VispFolderMissingCameraPoseNamesIndexAndFile) {
  std::mt19937 rng(23);
  WriteVispFiles(folder_.string(), "fPe", {1, 2, 3, 4}, rng);
  WriteVispFiles(folder_.string(), "cPo", {1, 2, 4}, rng);
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(folder_.string()); }),
              AllOf(HasSubstr(folder_.string()),
                    HasSubstr("unequal numbers of robot and camera poses (4 robot, 3 camera)"),
                    HasSubstr("index 3: pose_fPe_3.yaml has no pose_cPo_3.yaml")));
}

TEST_F(StationIoTest, VispFolderMissingRobotPoseNamesIndexAndFile) {
  std::mt19937 rng(29);
  WriteVispFiles(folder_.string(), "fPe", {1, 2, 3}, rng);
  WriteVispFiles(folder_.string(), "cPo", {1, 2, 3, 10}, rng);
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(folder_.string()); }),
              AllOf(HasSubstr("unequal numbers of robot and camera poses (3 robot, 4 camera)"),
                    HasSubstr("index 10: pose_cPo_10.yaml has no pose_fPe_10.yaml")));
}

TEST_F(StationIoTest, VispFolderWithBothFPeAndRPeIsAmbiguous) {
  std::mt19937 rng(31);
  WriteVispFiles(folder_.string(), "fPe", {1, 2, 3}, rng);
  WriteVispFiles(folder_.string(), "rPe", {1, 2, 3}, rng);
  WriteVispFiles(folder_.string(), "cPo", {1, 2, 3}, rng);
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(folder_.string()); }),
              AllOf(HasSubstr(folder_.string()), HasSubstr("pose_fPe_<i>.yaml (3 files)"),
                    HasSubstr("pose_rPe_<i>.yaml (3 files)"), HasSubstr("ambiguous")));
}

TEST_F(StationIoTest, VispFolderMissingEmptyOrNotAFolder) {
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(Path("absent")); }),
              AllOf(HasSubstr(Path("absent")), HasSubstr("folder does not exist")));
  WriteText(Path("file.txt"), "x");
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(Path("file.txt")); }),
              HasSubstr("file.txt: not a folder"));
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(folder_.string()); }),
              AllOf(HasSubstr(folder_.string()), HasSubstr("no ViSP pose files")));
}

TEST_F(StationIoTest, VispFolderTwoFilesForOneIndex) {
  std::mt19937 rng(37);
  WriteVispFiles(folder_.string(), "fPe", {1, 2, 3}, rng);
  WriteVispFiles(folder_.string(), "cPo", {1, 2, 3}, rng);
  fs::copy_file(Path("pose_cPo_1.yaml"), Path("pose_cPo_01.yaml"));
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(folder_.string()); }),
              HasSubstr("pose_cPo_01.yaml and pose_cPo_1.yaml both give index 1"));
}

TEST_F(StationIoTest, VispFolderUnparsableOrNonFiniteFileIsNamed) {
  std::mt19937 rng(41);
  WriteVispFiles(folder_.string(), "fPe", {1, 2, 3}, rng);
  WriteVispFiles(folder_.string(), "cPo", {1, 2, 3}, rng);
  WriteText(Path("pose_cPo_2.yaml"), "this is not yaml at all\n");
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(folder_.string()); }),
              AllOf(HasSubstr(Path("pose_cPo_2.yaml") + ":1:"), HasSubstr("'data:'")));
  WriteText(Path("pose_cPo_2.yaml"),
            "rows: 6\ncols: 1\ndata: \n  - [0.1]\n  - [nan]\n  - [0.3]\n  - [0]\n  - [0]\n"
            "  - [0]\n");
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(folder_.string()); }),
              HasSubstr(Path("pose_cPo_2.yaml") + ":5: value is 'nan', not finite"));
}

TEST_F(StationIoTest, VispFolderFewerThanThreeStations) {
  std::mt19937 rng(43);
  WriteVispFiles(folder_.string(), "fPe", {0, 1}, rng);
  WriteVispFiles(folder_.string(), "cPo", {0, 1}, rng);
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(folder_.string()); }),
              AllOf(HasSubstr(folder_.string()), HasSubstr("2 station(s); at least 3")));
}

TEST_F(StationIoTest, VispFolderDuplicateStationNamesBothIndices) {
  std::mt19937 rng(47);
  WriteVispFiles(folder_.string(), "fPe", {1, 2, 3, 4}, rng);
  WriteVispFiles(folder_.string(), "cPo", {1, 2, 3, 4}, rng);
  fs::copy_file(Path("pose_fPe_2.yaml"), Path("pose_fPe_4.yaml"),
                fs::copy_options::overwrite_existing);
  fs::copy_file(Path("pose_cPo_2.yaml"), Path("pose_cPo_4.yaml"),
                fs::copy_options::overwrite_existing);
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(folder_.string()); }),
              AllOf(HasSubstr("station 4 (pose_fPe_4.yaml, pose_cPo_4.yaml)"),
                    HasSubstr("identical to station 2")));
}

TEST_F(StationIoTest, VispPoseFileLayoutErrorsNameFileLineAndProblem) {
  const std::string path = Path("pose_cPo_7.yaml");
  const std::string good_head = "rows: 6\ncols: 1\ndata: \n";
  const auto error = [&](const std::string& text) {
    WriteText(path, text);
    return InputErrorMessage([&] { ReadVispPose(path); });
  };
  const std::string five = "  - [1]\n  - [2]\n  - [3]\n  - [0.1]\n  - [0.2]\n";
  EXPECT_THAT(error(good_head + five), HasSubstr("pose_cPo_7.yaml:8: 5 data values, expected 6"));
  EXPECT_THAT(error(good_head + five + "  - [0.3]\n  - [0.4]\n"),
              HasSubstr("pose_cPo_7.yaml:10: more than 6 data lines"));
  EXPECT_THAT(error(good_head + five + "  - [abc]\n"),
              HasSubstr("pose_cPo_7.yaml:9: value: 'abc' is not a number"));
  EXPECT_THAT(error(good_head + five + "  - [0.3]\n\n"),
              HasSubstr("pose_cPo_7.yaml:10: blank line in the data block"));
  EXPECT_THAT(error(good_head + five + "   - [0.3]\n"),
              HasSubstr("pose_cPo_7.yaml:9: '[' in column 6 but in column 5"));
  EXPECT_THAT(error(good_head + five + "  - [0.3, 0.4]\n"),
              HasSubstr("pose_cPo_7.yaml:9: '0.3, 0.4': more than one value"));
  EXPECT_THAT(error(good_head + five + "  - 0.3\n"),
              HasSubstr("pose_cPo_7.yaml:9: expected a data line"));
  EXPECT_THAT(error("rows: 3\ncols: 1\ndata: \n  - [1]\n  - [2]\n  - [3]\n"),
              HasSubstr("pose_cPo_7.yaml:1: rows: 3, cols: 1; a vpPoseVector file has rows: 6"));
  EXPECT_THAT(error("rows: six\ncols: 1\n"),
              HasSubstr("pose_cPo_7.yaml:1: expected 'rows: <count>'"));
  EXPECT_THAT(error("cols: 1\ndata: \n"), HasSubstr("pose_cPo_7.yaml:2: 'data:' before the"));
  EXPECT_THAT(error(""), HasSubstr("pose_cPo_7.yaml:1: end of file without a 'data:' line"));
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPose(Path("absent.yaml")); }),
              AllOf(HasSubstr("absent.yaml"), HasSubstr("cannot open file")));
  // Header lines before rows/cols (saveYAML can write them) and CR LF line ends are fine.
  WriteText(path, "note: hand made\r\nrows: 6\r\ncols: 1\r\ndata: \r\n" + five + "  - [0.3]\r\n");
  EXPECT_TRUE(MatricesNear(ReadVispPose(path).translation(), Eigen::Vector3d(1, 2, 3), 0.0));
}

TEST_F(StationIoTest, WriteVispPoseRoundTripsThroughVispLoadYaml) {
  std::mt19937 rng(53);
  for (int trial = 0; trial < 20; ++trial) {
    // Include rotations near a half turn, where theta-u extraction is delicate.
    const double angle = trial < 5 ? M_PI - 1e-6 * trial : M_PI * trial / 20.0;
    Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
    aMb.linear() = test::RandomRotation(rng, angle);
    aMb.translation() = test::RandomPose(rng, 0.0, 2.0).translation();
    const std::string path = Path("pose_fPe_" + std::to_string(trial) + ".yaml");
    WriteVispPose(path, aMb);

    vpPoseVector pose_vector;
    ASSERT_TRUE(vpPoseVector::loadYAML(path, pose_vector)) << path;
    ASSERT_EQ(pose_vector.getRows(), 6u);
    for (unsigned i = 0; i < 3; ++i) EXPECT_EQ(pose_vector[i], aMb.translation()[i]) << trial;
    EXPECT_TRUE(
        MatricesNear(PoseFromVisp(vpHomogeneousMatrix(pose_vector)).matrix(), aMb.matrix(), 1e-14))
        << "trial " << trial;
    EXPECT_TRUE(MatricesNear(ReadVispPose(path).matrix(), aMb.matrix(), 1e-14)) << trial;
  }
  EXPECT_EQ(FolderContents().size(), 20u);  // no temporary files left
}

TEST_F(StationIoTest, WriteVispPoseMatchesVispSaveYamlByteForByte) {
  // With values saveYAML prints exactly (6 significant digits) both files must be identical.
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
  aMb.translation() = Eigen::Vector3d(0.5, -0.25, 2.0);
  WriteVispPose(Path("ours.yaml"), aMb);
  const vpPoseVector visp_pose(0.5, -0.25, 2.0, 0.0, 0.0, 0.0);
  ASSERT_TRUE(vpPoseVector::saveYAML(Path("visp.yaml"), visp_pose));
  EXPECT_EQ(ReadText(Path("ours.yaml")), ReadText(Path("visp.yaml")));
}

TEST_F(StationIoTest, ReadVispPoseReadsWhatVispSaveYamlWrites) {
  const vpPoseVector visp_pose(0.400422, -0.0262847, 0.365594, 3.12734, -0.0857978, -0.0168582);
  ASSERT_TRUE(vpPoseVector::saveYAML(Path("visp.yaml"), visp_pose, "# a ViSP header line"));
  EXPECT_TRUE(MatricesNear(ReadVispPose(Path("visp.yaml")).matrix(),
                           PoseFromVisp(vpHomogeneousMatrix(visp_pose)).matrix(), 0.0));
}

TEST_F(StationIoTest, WriteVispPoseRejectsInvalidPoseAndBadPath) {
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = NAN;
  EXPECT_THAT(InputErrorMessage([&] { WriteVispPose(Path("p.yaml"), bad); }),
              AllOf(HasSubstr("p.yaml"), HasSubstr("non-finite")));
  EXPECT_FALSE(fs::exists(Path("p.yaml")));
  EXPECT_THAT(InputErrorMessage(
                  [&] { WriteVispPose(Path("absent/p.yaml"), Eigen::Isometry3d::Identity()); }),
              AllOf(HasSubstr("absent/p.yaml"), HasSubstr("cannot write")));
}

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

}  // namespace
}  // namespace eyeloop::io
