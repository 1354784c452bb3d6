// io/stations_csv.h: the interchange CSV and the robot-pose CSV, read back exactly, and every
// malformed file refused naming the file, the line and the problem.
#include "io/stations_csv.h"

#include "core/text.h"
#include "test_utilities/station_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace eyeloop::io {
namespace {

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

// ---- Strict reading (issue 13) ----

TEST_F(StationIoTest, CsvRefusesAHugeTranslationNamingFileLineAndColumn) {
  const std::string huge =
      CsvLine(Eigen::Vector3d(1, 0, 0), Eigen::Vector4d(1, 0, 0, 0), Eigen::Vector3d(0, 1e155, 1),
              Eigen::Vector4d(1, 0, 0, 0));
  EXPECT_THAT(CsvError(Header() + GoodCsvLine(0) + huge + GoodCsvLine(2) + GoodCsvLine(3)),
              HasSubstr("poses.csv:3: column cMo_ty: 1e+155 m is beyond the bound "
                        "|translation| <= 1e+06 m"));
  // Control: at the bound the station is read.
  const std::string at_bound =
      CsvLine(Eigen::Vector3d(1e6, 0, 0), Eigen::Vector4d(1, 0, 0, 0), Eigen::Vector3d(0, -1e6, 1),
              Eigen::Vector4d(1, 0, 0, 0));
  EXPECT_EQ(ReadStationsCsv(Csv(Header() + GoodCsvLine(0) + at_bound + GoodCsvLine(2))).size(), 3u);
}

TEST_F(StationIoTest, CsvAcceptsAByteOrderMarkAtTheStartOnly) {
  const std::string stations = GoodCsvLine(0) + GoodCsvLine(1) + GoodCsvLine(2);
  EXPECT_EQ(ReadStationsCsv(Csv(std::string(eyeloop::kUtf8ByteOrderMark) + Header() + stations)).size(), 3u);
  // Control: elsewhere it is a wrong header, and the message shows it escaped.
  EXPECT_THAT(CsvError("# comment\n" + std::string(eyeloop::kUtf8ByteOrderMark) + Header() + stations),
              HasSubstr("column 1 is '\\xEF\\xBB\\xBFfMe_tx', expected 'fMe_tx'"));
}

TEST_F(StationIoTest, CsvMessagesShowNulAndControlBytesEscaped) {
  const std::string message = CsvError(Header() + "1,2" + std::string(1, '\0') + "x,3\n");
  EXPECT_THAT(message, HasSubstr("columns, expected 14"));
  const std::string field_message =
      CsvError(Header() + "1" + std::string(1, '\0') + "5,0.25,-0.5,1,0,0,0,0.1,0.2,1,1,0,0,0\n");
  EXPECT_THAT(field_message, HasSubstr("column fMe_tx: '1\\x005' is not a number"));
  EXPECT_EQ(field_message.find('\0'), std::string::npos);
}

TEST_F(StationIoTest, CsvRefusesHexadecimalAndLooseNumbers) {
  for (const char* bad : {"0x10", "5abc", "1e", "--1", "inf"}) {
    std::string line = GoodCsvLine(1);
    line.replace(0, 1, bad);
    EXPECT_THAT(CsvError(Header() + GoodCsvLine(0) + line + GoodCsvLine(2)),
                HasSubstr("poses.csv:3: column fMe_tx")) << bad;
  }
}

TEST_F(StationIoTest, CsvRefusesAFolderAndAnEndlessFileByName) {
  EXPECT_THAT(InputErrorMessage([&] { ReadStationsCsv(folder_.string()); }),
              HasSubstr(folder_.string() + ": cannot open file: it is a folder"));
  EXPECT_THAT(InputErrorMessage([&] { ReadStationsCsv("/dev/zero"); }),
              HasSubstr("/dev/zero: larger than"));
}

}  // namespace
}  // namespace eyeloop::io
