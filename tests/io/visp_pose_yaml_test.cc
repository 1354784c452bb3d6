// io/visp_pose_yaml.h: ViSP's pose files and folders, against ViSP's own reader and writer.
#include "io/visp_pose_yaml.h"

#include "test_utilities/station_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace eyeloop::io {
namespace {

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
              AllOf(HasSubstr(folder_.string()), HasSubstr("pose_fPe_%d.yaml (3 files)"),
                    HasSubstr("pose_rPe_%d.yaml (3 files)"), HasSubstr("ambiguous"),
                    HasSubstr("give --robot-pattern PATTERN")));
  // A pattern chooses.
  EXPECT_EQ(ReadVispPoseFolder(folder_.string(), nullptr, {"pose_rPe_%d.yaml", ""}).size(), 3u);
}

// ViSP 3.7's apps prefix their files ("franka_pose_rPe_%d.yaml"): found as they are, and among
// several camera series the one of the robot's prefix is read.
TEST_F(StationIoTest, VispFolderWithAPrefixIsReadAsItIs) {
  std::mt19937 rng(37);
  std::vector<Station> written(4);
  for (int i = 0; i < 4; ++i) {
    written[i].fMe = test::RandomPose(rng, M_PI, 1.0);
    written[i].cMo = test::RandomPose(rng, M_PI, 1.0);
    WriteVispPose(Path("franka_pose_rPe_" + std::to_string(i + 1) + ".yaml"), written[i].fMe);
    WriteVispPose(Path("franka_pose_cPo_" + std::to_string(i + 1) + ".yaml"), written[i].cMo);
  }
  std::vector<long> indices;
  const std::vector<Station> stations = ReadVispPoseFolder(folder_.string(), &indices);
  ASSERT_EQ(stations.size(), 4u);
  EXPECT_EQ(indices, (std::vector<long>{1, 2, 3, 4}));
  EXPECT_TRUE(PosesNear(stations[3].cMo, written[3].cMo, 1e-14, 1e-15));
  EXPECT_EQ(ReadVispRobotPoseFolder(folder_.string()).size(), 4u);
  WriteVispFiles(folder_.string(), "cPo", {1, 2, 3, 4}, rng);  // another camera's series
  EXPECT_TRUE(PosesNear(ReadVispPoseFolder(folder_.string())[3].cMo, written[3].cMo, 1e-14, 1e-15));
}

TEST_F(StationIoTest, VispFolderPatternsAreGivenOrRefusedNamingTheFiles) {
  std::mt19937 rng(41);
  for (int i = 1; i <= 3; ++i) {
    WriteVispPose(Path("robot_" + std::to_string(i) + ".yml"), test::RandomPose(rng, M_PI, 1.0));
    WriteVispPose(Path("camera_" + std::to_string(i) + ".yml"), test::RandomPose(rng, M_PI, 1.0));
  }
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPoseFolder(folder_.string()); }),
              AllOf(HasSubstr("no ViSP pose files"),
                    HasSubstr("its files: camera_1.yml, camera_2.yml, camera_3.yml, "
                              "robot_1.yml")));
  EXPECT_EQ(ReadVispPoseFolder(folder_.string(), nullptr, {"robot_%d.yml", "camera_%d.yml"}).size(),
            3u);
  EXPECT_THAT(InputErrorMessage([&] {
                ReadVispPoseFolder(folder_.string(), nullptr, {"robot_%d.yml", "cam_%d.yml"});
              }),
              HasSubstr("no file matches --camera-pattern 'cam_%d.yml'; its files: camera_1.yml"));
  EXPECT_THAT(InputErrorMessage([&] {
                ReadVispPoseFolder(folder_.string(), nullptr, {"robot_1.yml", ""});
              }),
              HasSubstr("--robot-pattern: expected a file name with one %d"));
  EXPECT_THAT(InputErrorMessage([&] {
                ReadVispPoseFolder(folder_.string(), nullptr, {"a/%d.yml", ""});
              }),
              HasSubstr("--robot-pattern: expected a file name with one %d"));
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

TEST_F(StationIoTest, VispPoseFileRefusesAByteOrderMarkAndHugeTranslationsByName) {
  const std::string path = Path("pose_fPe_1.yaml");
  const std::string body = "rows: 6\ncols: 1\ndata: \n  - [0.1]\n  - [1e155]\n  - [0.3]\n"
                           "  - [0]\n  - [0]\n  - [0]\n";
  WriteText(path, body);
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPose(path); }),
              HasSubstr("pose_fPe_1.yaml:5: value ty: 1e+155 m is beyond the bound"));
  WriteText(path, "\xEF\xBB\xBF" "rows: 6\ncols: 1\ndata: \n  - [0.1]\n  - [0.2]\n  - [0.3]\n"
                  "  - [0]\n  - [0]\n  - [0]\n");
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPose(path); }),
              HasSubstr("pose_fPe_1.yaml:1: the file starts with a UTF-8 byte-order mark"));
  // Control: the same file without the mark is read.
  WriteText(path, "rows: 6\ncols: 1\ndata: \n  - [0.1]\n  - [0.2]\n  - [0.3]\n"
                  "  - [0]\n  - [0]\n  - [0]\n");
  EXPECT_EQ(ReadVispPose(path).translation().y(), 0.2);
  EXPECT_THAT(InputErrorMessage([&] { ReadVispPose(folder_.string()); }),
              HasSubstr("cannot open file: it is a folder"));
}

}  // namespace
}  // namespace eyeloop::io
