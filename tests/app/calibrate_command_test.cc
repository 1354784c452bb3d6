// Runs build/bin/eyeloop calibrate (and demo) on station files written to a temporary folder.
#include "core/pose.h"
#include "io/easy_handeye_yaml.h"
#include "io/stations_csv.h"

#include "test_utilities/cli_fixture.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/pose_streams.h"
#include "test_utilities/random_poses.h"
#include "test_utilities/sim_log.h"

#include <gtest/gtest.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpPoseVector.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace eyeloop {
namespace {

using test::Pose;
using test::Rot;

class CalibrateCommandTest : public test::CliFixture {
 protected:
  CalibrateCommandTest() {
    eMc_ = Pose(Rot(1.3, {0.2, -0.4, 1.0}), {0.04, -0.03, 0.09});
    fMo_ = Pose(Rot(0.4, {0, 0, 1}), {0.6, 0.1, 0.0});
  }
  std::string WriteStations(const std::vector<Eigen::Isometry3d>& fMe, const std::string& name) {
    const std::string path = Path(name);
    io::WriteStationsCsv(path, test::StationsFromRobotPoses(fMe, eMc_, fMo_));
    return path;
  }
  // Six stations of a fixed camera fMc and a target eMo on the flange.
  void WriteEyeToHandStations(const Eigen::Isometry3d& fMc, const Eigen::Isometry3d& eMo,
                              const std::string& name) {
    std::vector<calib::Station> stations;
    for (const Eigen::Isometry3d& fMe : GeneralPoses(6)) {
      stations.push_back({fMe, fMc.inverse() * fMe * eMo});
    }
    io::WriteStationsCsv(Path(name), stations);
  }
  std::vector<Eigen::Isometry3d> GeneralPoses(int count) {
    std::vector<Eigen::Isometry3d> fMe;
    for (int i = 0; i < count; ++i) fMe.push_back(test::RandomPose(rng_, 1.0, 0.5));
    return fMe;
  }
  nlohmann::json ReadJson(const std::string& name) const {
    return nlohmann::json::parse(test::ReadTextFile(Path(name)));
  }
  std::mt19937 rng_{99};
  Eigen::Isometry3d eMc_, fMo_;
};

Eigen::Isometry3d PoseFromJson(const nlohmann::json& pose) {
  const std::vector<double> t = pose["translation"], q = pose["quaternion_wxyz"];
  return eyeloop::PoseFromTranslationQuaternion(Eigen::Vector3d(t[0], t[1], t[2]),
                                              Eigen::Vector4d(q[0], q[1], q[2], q[3]));
}

TEST_F(CalibrateCommandTest, ExactStationsGiveEMcInJsonAndVispYaml) {
  const std::string csv = WriteStations(GeneralPoses(8), "stations.csv");
  const test::CommandResult result =
      Run("calibrate", {csv, "--json", Path("out.json"), "--visp-yaml", Path("eMc.yaml")});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("verdict: full"), std::string::npos) << result.out;
  const nlohmann::json json = ReadJson("out.json");
  EXPECT_EQ(json["observability"], "full");
  EXPECT_EQ(json["method"], "eyeloop");
  EXPECT_EQ(json["inliers"].size(), 8u);
  EXPECT_TRUE(json["outliers"].empty());
  EXPECT_EQ(json["covariance"].size(), 6u);
  EXPECT_TRUE(test::PosesNear(PoseFromJson(json["eMc"]), eMc_, 1e-8, 1e-8));
  EXPECT_TRUE(test::PosesNear(PoseFromJson(json["fMo"]), fMo_, 1e-8, 1e-8));
  // Every station's residual, in the JSON and on the console.
  ASSERT_EQ(json["station_residuals"].size(), 8u);
  EXPECT_EQ(json["station_residuals"][7]["station"], 7);
  EXPECT_EQ(json["station_residuals"][7]["inlier"], true);
  EXPECT_LT(json["station_residuals"][7]["translation_mm"].get<double>(), 1e-6);
  EXPECT_NE(result.out.find("station residuals against the estimate"), std::string::npos);
  vpPoseVector pose;
  ASSERT_TRUE(vpPoseVector::loadYAML(Path("eMc.yaml"), pose));
  const vpHomogeneousMatrix eMc(pose);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(eMc[i][3], eMc_.translation()(i), 1e-9);
}

TEST_F(CalibrateCommandTest, EveryMethodRuns) {
  const std::string csv = WriteStations(GeneralPoses(6), "stations.csv");
  for (const std::string method :
       {"linear", "subset-mean", "opencv-tsai", "opencv-park", "opencv-horaud", "opencv-andreff",
        "opencv-daniilidis", "visp"}) {
    const test::CommandResult result =
        Run("calibrate", {csv, "--method", method, "--json", Path("out.json")});
    ASSERT_EQ(result.exit_code, 0) << method << ": " << result.err;
    const nlohmann::json json = ReadJson("out.json");
    EXPECT_EQ(json["method"], method == "subset-mean" ? "subset-mean" : method);
    EXPECT_TRUE(test::PosesNear(PoseFromJson(json["eMc"]), eMc_, 1e-6, 1e-6)) << method;
    // ViSP's own printing must not reach eyeloop's output.
    EXPECT_EQ(result.out.find("VVS"), std::string::npos) << method;
  }
}

TEST_F(CalibrateCommandTest, PureTranslationsReportTheRotationOnlyAndRefuseTheYaml) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  const std::vector<Eigen::Isometry3d> fMe = {
      start, start * Pose(Eigen::Matrix3d::Identity(), {0.1, 0, 0}),
      start * Pose(Eigen::Matrix3d::Identity(), {0, 0.1, 0}),
      start * Pose(Eigen::Matrix3d::Identity(), {0, 0.05, 0.1})};
  const std::string csv = WriteStations(fMe, "translations.csv");
  const test::CommandResult result =
      Run("calibrate", {csv, "--json", Path("out.json"), "--visp-yaml", Path("eMc.yaml")});
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_NE(result.err.find("translation is not determined"), std::string::npos) << result.err;
  EXPECT_FALSE(std::filesystem::exists(Path("eMc.yaml")));
  const nlohmann::json json = ReadJson("out.json");
  EXPECT_EQ(json["observability"], "rotation_only");
  EXPECT_TRUE(json["eMc"]["translation"].is_null());
  EXPECT_FALSE(json["eMc"]["quaternion_wxyz"].is_null());
}

// A robot that reports one orientation while the camera turns: no rigid eMc explains the data,
// and no method, eyeloop's or a peer's, may call anything determined.
TEST_F(CalibrateCommandTest, DataNoRigidEMcExplainsAreInconsistentForEveryMethod) {
  std::vector<calib::Station> stations = test::StationsFromRobotPoses(GeneralPoses(8), eMc_, fMo_);
  for (calib::Station& station : stations) station.fMe.linear() = stations.front().fMe.linear();
  io::WriteStationsCsv(Path("never_rotates.csv"), stations);
  for (const std::string method : {"eyeloop", "linear", "opencv-tsai", "opencv-daniilidis", "visp"}) {
    const test::CommandResult result =
        Run("calibrate", {Path("never_rotates.csv"), "--method", method, "--json",
                          Path("out.json"), "--visp-yaml", Path("eMc.yaml")});
    EXPECT_EQ(result.exit_code, 3) << method << ": " << result.out << result.err;
    EXPECT_NE(result.out.find("inconsistent"), std::string::npos) << method << ": " << result.out;
    EXPECT_EQ(ReadJson("out.json")["observability"], "inconsistent") << method;
    EXPECT_FALSE(std::filesystem::exists(Path("eMc.yaml"))) << method;
  }
}

// Near-identical stations: OpenCV's tsai, horaud and daniilidis answered 107 km, "full".
TEST_F(CalibrateCommandTest, StationsWithoutMotionAreNotDeterminedByThePeersEither) {
  std::vector<Eigen::Isometry3d> fMe(6, test::RandomPose(rng_, 1.0, 0.5));
  for (size_t i = 0; i < fMe.size(); ++i) fMe[i].translation().x() += 1e-7 * i;
  const std::string csv = WriteStations(fMe, "still.csv");
  for (const std::string method : {"opencv-tsai", "opencv-horaud", "opencv-daniilidis"}) {
    const test::CommandResult result = Run(
        "calibrate", {csv, "--method", method, "--json", Path("out.json"), "--visp-yaml",
                      Path("eMc.yaml")});
    EXPECT_EQ(result.exit_code, 3) << method << ": " << result.out << result.err;
    EXPECT_NE(ReadJson("out.json")["observability"], "full") << method;
    EXPECT_FALSE(std::filesystem::exists(Path("eMc.yaml"))) << method;
  }
}

// Translations along one line determine nothing (RR-3507 Table 3.1 needs independent ones).
TEST_F(CalibrateCommandTest, TranslationsAlongOneLineExit3) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 4; ++i)
    fMe.push_back(start * Pose(Eigen::Matrix3d::Identity(), {0.05 * i, 0, 0}));
  const test::CommandResult result =
      Run("calibrate", {WriteStations(fMe, "line.csv"), "--json", Path("out.json")});
  EXPECT_EQ(result.exit_code, 3) << result.out << result.err;
  EXPECT_NE(result.out.find("unobservable"), std::string::npos) << result.out;
  const nlohmann::json json = ReadJson("out.json");
  EXPECT_EQ(json["observability"], "unobservable");
  EXPECT_TRUE(json["eMc"]["quaternion_wxyz"].is_null());
  EXPECT_NE(result.out.find("next: take at least 3 stations"), std::string::npos) << result.out;
  EXPECT_NE(json["advice"].get<std::string>().find("two different axes"), std::string::npos);
}

TEST_F(CalibrateCommandTest, BadInputExits2NamingFileAndLine) {
  std::ofstream(Path("bad.csv")) << "fMe_tx,fMe_ty,fMe_tz,fMe_qw,fMe_qx,fMe_qy,fMe_qz,cMo_tx,cMo_"
                                    "ty,cMo_tz,cMo_qw,cMo_qx,cMo_qy,cMo_qz\n"
                                 << "0,0,0,1,0,0,0,0,0,0.5,1,0,0,0\n"
                                 << "0,0,0,1,0,0,0,0,0,0.5,0,0,0,0\n";
  const test::CommandResult bad = Run("calibrate", {Path("bad.csv"), "--json", Path("out.json")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.csv:3"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(Path("out.json")));
  EXPECT_EQ(Run("calibrate", {Path("missing.csv")}).exit_code, 2);
  EXPECT_EQ(
      Run("calibrate", {WriteStations(GeneralPoses(4), "s.csv"), "--method", "nope"}).exit_code, 2);
  EXPECT_EQ(
      Run("calibrate", {WriteStations(GeneralPoses(4), "s.csv"), "--scale", "sideways"}).exit_code,
      2);
  EXPECT_EQ(Run("calibrate", {}).exit_code, 2);
}

TEST_F(CalibrateCommandTest, EyeToHandNamesFMcAndEMo) {
  const Eigen::Isometry3d fMc = Pose(Rot(2.0, {1, 1, 0}), {0.7, -0.2, 0.8});
  const Eigen::Isometry3d eMo = Pose(Rot(0.3, {0, 1, 0}), {0.0, 0.02, 0.1});
  WriteEyeToHandStations(fMc, eMo, "eth.csv");
  const test::CommandResult result =
      Run("calibrate", {Path("eth.csv"), "--eye-to-hand", "--json", Path("out.json")});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = ReadJson("out.json");
  ASSERT_TRUE(json.contains("fMc"));
  EXPECT_FALSE(json.contains("eMc"));
  EXPECT_TRUE(test::PosesNear(PoseFromJson(json["fMc"]), fMc, 1e-8, 1e-8));
  EXPECT_TRUE(test::PosesNear(PoseFromJson(json["eMo"]), eMo, 1e-8, 1e-8));
}

// --export: every format written, to files and to standard output; easy_handeye's file read back
// gives eMc (and the servo reads it: tests/app/handeye_file_test.cc); eye-to-hand exports fMc
// from the base frame.
TEST_F(CalibrateCommandTest, ExportsAreWrittenAndReadBack) {
  const std::string csv = WriteStations(GeneralPoses(8), "stations.csv");
  const test::CommandResult result =
      Run("calibrate", {csv, "--export", "easy-handeye=" + Path("eih.yaml"), "--export",
                        "ros-static-tf", "--export=matrix=" + Path("eMc.txt"), "--frames",
                        "panda_hand,camera_color_optical_frame"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("wrote " + Path("eih.yaml") + " (easy-handeye)"), std::string::npos);
  EXPECT_NE(result.out.find(" panda_hand camera_color_optical_frame\n"), std::string::npos)
      << result.out;
  const io::EasyHandeyeCalibration read = io::ReadEasyHandeyeYaml(Path("eih.yaml"));
  EXPECT_EQ(read.eye_on_hand, true);
  EXPECT_TRUE(test::PosesNear(read.transform, eMc_, 1e-8, 1e-8));
  EXPECT_NE(test::ReadTextFile(Path("eMc.txt")).find("panda_hand to camera_color_optical_frame"),
            std::string::npos);

  const Eigen::Isometry3d fMc = Pose(Rot(2.0, {1, 1, 0}), {0.7, -0.2, 0.8});
  const Eigen::Isometry3d eMo = Pose(Rot(0.3, {0, 1, 0}), {0.0, 0.02, 0.1});
  WriteEyeToHandStations(fMc, eMo, "eth.csv");
  const test::CommandResult eye_to_hand =
      Run("calibrate",
          {Path("eth.csv"), "--eye-to-hand", "--export", "easy-handeye=" + Path("eth.yaml")});
  ASSERT_EQ(eye_to_hand.exit_code, 0) << eye_to_hand.err;
  const io::EasyHandeyeCalibration base = io::ReadEasyHandeyeYaml(Path("eth.yaml"));
  EXPECT_EQ(base.eye_on_hand, false);
  EXPECT_TRUE(test::PosesNear(base.transform, fMc, 1e-8, 1e-8));
  EXPECT_NE(test::ReadTextFile(Path("eth.yaml")).find("robot_base_frame: base_link"),
            std::string::npos);
}

// The camera's mount frame instead of its optical frame: REP 103's optical rotation, or a file.
TEST_F(CalibrateCommandTest, TheCameraMountGivesTheMountFramesTransform) {
  const std::string csv = WriteStations(GeneralPoses(8), "stations.csv");
  const Eigen::Isometry3d mMc = Pose(Rot(1.1, {0.3, 1, 0}), {0.0, 0.0175, 0.001});
  const Eigen::Vector4d q = eyeloop::QuaternionWxyz(mMc.linear());
  std::ofstream(Path("mount.json"))
      << "{\"translation\": [0, 0.0175, 0.001], \"quaternion_wxyz\": [" << q(0) << ", " << q(1)
      << ", " << q(2) << ", " << q(3) << "]}\n";
  ASSERT_EQ(Run("calibrate", {csv, "--camera-mount", Path("mount.json"), "--export",
                              "easy-handeye=" + Path("mount.yaml")})
                .exit_code,
            0);
  EXPECT_TRUE(test::PosesNear(io::ReadEasyHandeyeYaml(Path("mount.yaml")).transform,
                              eMc_ * mMc.inverse(), 1e-6, 1e-6));
  EXPECT_NE(test::ReadTextFile(Path("mount.yaml")).find("tracking_base_frame: camera_link"),
            std::string::npos);
  ASSERT_EQ(Run("calibrate", {csv, "--camera-mount", "ros-optical", "--export",
                              "easy-handeye=" + Path("ros.yaml")})
                .exit_code,
            0);
  // REP 103: the optical frame's z is the body's x, its x the body's -y.
  const Eigen::Isometry3d eMm = io::ReadEasyHandeyeYaml(Path("ros.yaml")).transform;
  EXPECT_TRUE(test::MatricesNear(eMm.linear() * Eigen::Vector3d::UnitX(),
                                 eMc_.linear() * Eigen::Vector3d::UnitZ(), 1e-8));
  EXPECT_TRUE(test::MatricesNear(eMm.linear() * Eigen::Vector3d::UnitY(),
                                 -eMc_.linear() * Eigen::Vector3d::UnitX(), 1e-8));
}

TEST_F(CalibrateCommandTest, ExportsOfAnUndeterminedTransformAreRefused) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  const std::vector<Eigen::Isometry3d> fMe = {
      start, start * Pose(Eigen::Matrix3d::Identity(), {0.1, 0, 0}),
      start * Pose(Eigen::Matrix3d::Identity(), {0, 0.1, 0}),
      start * Pose(Eigen::Matrix3d::Identity(), {0, 0.05, 0.1})};
  const test::CommandResult result = Run("calibrate", {WriteStations(fMe, "translations.csv"),
                                                       "--export", "urdf=" + Path("eMc.urdf")});
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_NE(result.err.find("the data did not determine the translation"), std::string::npos)
      << result.err;
  EXPECT_FALSE(std::filesystem::exists(Path("eMc.urdf")));
}

TEST_F(CalibrateCommandTest, BadExportOptionsExit2WithTheReason) {
  const std::string csv = WriteStations(GeneralPoses(6), "stations.csv");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--export", "tf"}, "--export: unknown format 'tf'; one of ros-static-tf"},
      {{"--export", "urdf=a.txt", "--export", "matrix=a.txt"}, "two exports to 'a.txt'"},
      {{"--frames", "tool0"}, "--frames: expected PARENT,CHILD"},
      {{"--camera-mount", Path("none.yaml")}, "--camera-mount: "},
  };
  for (const auto& [options, message] : cases) {
    std::vector<std::string> arguments = {csv};
    arguments.insert(arguments.end(), options.begin(), options.end());
    const test::CommandResult result = Run("calibrate", arguments);
    EXPECT_EQ(result.exit_code, 2) << options[1];
    EXPECT_NE(result.err.find(message), std::string::npos) << result.err;
  }
}

// Two time-stamped pose streams (ETH's layout for the robot, eyeloop's for the camera) 40 ms
// apart: the offset and eMc in the JSON's "streams" section and estimate.
TEST_F(CalibrateCommandTest, TwoPoseStreamsGiveTheOffsetAndEMc) {
  test::StreamSimulation simulation;
  simulation.offset_s = 0.04;
  simulation.eMc = eMc_;
  simulation.fMo = Pose(Rot(2.8, {1, 0, 0}), {0.45, 0.0, 0.0});
  const test::SimulatedStreams streams = test::SimulateStreams(simulation);
  test::WriteStream(Path("robot.csv"), streams.robot, false);
  test::WriteStream(Path("camera.csv"), streams.camera, true);
  const test::CommandResult result =
      Run("calibrate", {"--robot-stream", Path("robot.csv"), "--camera-stream", Path("camera.csv"),
                        "--json", Path("out.json")});
  ASSERT_EQ(result.exit_code, 0) << result.err << result.out;
  EXPECT_NE(result.out.find("\ntime offset: 0.0"), std::string::npos) << result.out;
  const nlohmann::json json = ReadJson("out.json");
  EXPECT_NEAR(json["streams"]["time_offset"]["offset_s"].get<double>(), 0.04, 1e-3);
  EXPECT_EQ(json["streams"]["stations"], 60);
  EXPECT_TRUE(test::PosesNear(PoseFromJson(json["eMc"]), eMc_, 2e-3, 1e-3));
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"--robot-stream", Path("robot.csv")},
        std::vector<std::string>{Path("robot.csv"), "--robot-stream", Path("robot.csv"),
                                 "--camera-stream", Path("camera.csv")},
        std::vector<std::string>{Path("robot.csv"), "--stream-stations", "10"}}) {
    EXPECT_EQ(Run("calibrate", bad).exit_code, 2) << bad.back();
  }
}

TEST_F(CalibrateCommandTest, CommonScaleIsReported) {
  std::vector<calib::Station> stations = test::StationsFromRobotPoses(GeneralPoses(6), eMc_, fMo_);
  for (calib::Station& station : stations) station.cMo.translation() /= 3.0;
  io::WriteStationsCsv(Path("scaled.csv"), stations);
  const test::CommandResult result =
      Run("calibrate", {Path("scaled.csv"), "--scale", "common", "--json", Path("out.json")});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json json = ReadJson("out.json");
  EXPECT_NEAR(json["scale"].get<double>(), 3.0, 1e-8);
  EXPECT_TRUE(test::PosesNear(PoseFromJson(json["eMc"]), eMc_, 1e-8, 1e-8));
}

// --lcm-log: a simulated mission recorded with lcm::LogFile, its images stamped 20 ms late.
TEST_F(CalibrateCommandTest, LcmLogGivesEMcAndTheTimeOffset) {
  test::SimLogOptions sim_options;
  sim_options.image_stamp_delay_s = 0.020;
  const test::SimLog sim = test::WriteSimLog(Path("mission.lcm"), sim_options);
  const test::CommandResult result =
      Run("calibrate", {"--lcm-log", Path("mission.lcm"), "--sim-camera", "--estimate-time-offset",
                        "0.1", "--json", Path("out.json")});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_NE(result.out.find("time offset: -0.02"), std::string::npos) << result.out;
  const nlohmann::json json = ReadJson("out.json");
  EXPECT_EQ(json["observability"], "full");
  // The rotation about the tool's z axis is the weakest, 0.84 mrad 1-sigma for this log
  // (log_stations_test.cc): 3 mrad is its 3.5 sigma.
  EXPECT_TRUE(test::PosesNear(PoseFromJson(json["eMc"]), sim.true_eMc, 3e-3, 1e-3));
  const nlohmann::json& log = json["log"];
  EXPECT_EQ(log["images"].get<long>(), static_cast<long>(sim.images.size()));
  EXPECT_EQ(log["robot_states"].get<long>(), sim.robot_states);
  EXPECT_EQ(log["other_channel_events"].get<long>(), 1);
  EXPECT_EQ(json["stations"], log["images_with_tag"]);
  EXPECT_EQ(log["station_image_utimes"].size(), log["images_with_tag"].get<size_t>());
  const nlohmann::json& offset = log["time_offset"];
  EXPECT_TRUE(offset["estimated"].get<bool>());
  ASSERT_TRUE(offset["determined"].get<bool>()) << offset.dump();
  EXPECT_NEAR(offset["offset_s"].get<double>(), -0.020, 5e-4);
  EXPECT_GT(offset["sigma_s"].get<double>(), 0.0);
  EXPECT_LT(offset["sigma_s"].get<double>(), 5e-4);
  EXPECT_EQ(offset["search_range_s"].get<double>(), 0.1);

  // A known offset applied instead: the same answer, nothing estimated.
  const test::CommandResult applied =
      Run("calibrate", {"--lcm-log", Path("mission.lcm"), "--sim-camera", "--time-offset", "-0.02",
                        "--json", Path("applied.json")});
  ASSERT_EQ(applied.exit_code, 0) << applied.err;
  const nlohmann::json applied_json = ReadJson("applied.json");
  EXPECT_TRUE(test::PosesNear(PoseFromJson(applied_json["eMc"]), sim.true_eMc, 3e-3, 1e-3));
  EXPECT_EQ(applied_json["log"]["time_offset"]["applied_s"].get<double>(), -0.02);
  EXPECT_FALSE(applied_json["log"]["time_offset"]["estimated"].get<bool>());
  EXPECT_FALSE(applied_json["log"]["time_offset"].contains("offset_s"));
}

// --lcm-log with garbage after its first event: the command reads past it, warns with the
// counts and reports them; the control, the clean log, gives no warning.
TEST_F(CalibrateCommandTest, LcmLogWithGarbageIsReadPastItWithAWarning) {
  test::WriteSimLog(Path("mission.lcm"));
  const test::CommandResult clean =
      Run("calibrate", {"--lcm-log", Path("mission.lcm"), "--sim-camera"});
  ASSERT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_EQ(clean.err.find("unreadable"), std::string::npos) << clean.err;
  std::string bytes;
  {
    std::ifstream in(Path("mission.lcm"), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::ofstream(Path("garbage.lcm"), std::ios::binary)
      << bytes.substr(0, 4) << std::string(777, '\x5a') << bytes.substr(4);
  const test::CommandResult result = Run(
      "calibrate", {"--lcm-log", Path("garbage.lcm"), "--sim-camera", "--json", Path("out.json")});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.err.find("warning: " + Path("garbage.lcm") + ": 1 unreadable region, "),
            std::string::npos)
      << result.err;
  const nlohmann::json log = ReadJson("out.json")["log"];
  EXPECT_EQ(log["unreadable"]["regions"], 1);
  EXPECT_GT(log["unreadable"]["bytes_skipped"].get<long>(), 777);
}

TEST_F(CalibrateCommandTest, StillRobotLogExits3WithTheOffsetUndetermined) {
  test::SimLogOptions sim_options;
  sim_options.duration_s = 1.0;
  sim_options.peak_angular_velocity.setZero();
  test::WriteSimLog(Path("still.lcm"), sim_options);
  const test::CommandResult result = Run(
      "calibrate", {"--lcm-log", Path("still.lcm"), "--intrinsics", "600,600,320,240", "--tag-size",
                    "0.08", "--estimate-time-offset", "0.1", "--json", Path("out.json")});
  EXPECT_EQ(result.exit_code, 3) << result.out << result.err;
  EXPECT_NE(result.out.find("\ntime offset not determined: it needs the hand-eye transform"),
            std::string::npos)
      << result.out;
  const nlohmann::json json = ReadJson("out.json");
  EXPECT_EQ(json["observability"], "unobservable");
  const nlohmann::json& offset = json["log"]["time_offset"];
  EXPECT_FALSE(offset["determined"].get<bool>());
  EXPECT_TRUE(offset["offset_s"].is_null());
  EXPECT_TRUE(offset["sigma_s"].is_null());
  EXPECT_NE(offset["message"].get<std::string>().find("not determined"), std::string::npos)
      << offset["message"];
}

TEST_F(CalibrateCommandTest, LcmLogUsageErrorsExit2WithTheReason) {
  const std::string csv = WriteStations(GeneralPoses(4), "s.csv");
  std::ofstream(Path("text.lcm")) << "not a log\n";
  const struct {
    std::vector<std::string> arguments;
    std::string message;
  } cases[] = {
      {{csv, "--lcm-log", Path("text.lcm"), "--sim-camera"}, "either INPUT or --lcm-log"},
      {{csv, "--tag-size", "0.08"}, "--tag-size applies only with --lcm-log"},
      {{csv, "--estimate-time-offset", "0.1"}, "--estimate-time-offset applies only"},
      {{"--lcm-log", Path("text.lcm")}, "needs the camera's intrinsics"},
      {{"--lcm-log", Path("text.lcm"), "--sim-camera", "--intrinsics", "600,600,320,240"},
       "exactly one of"},
      {{"--lcm-log", Path("text.lcm"), "--intrinsics", "600,600,320,240"}, "--tag-size M"},
      {{"--lcm-log", Path("text.lcm"), "--sim-camera", "--estimate-time-offset", "-1"},
       "--estimate-time-offset: the search range must be > 0"},
      {{"--lcm-log", Path("missing.lcm"), "--sim-camera"}, "missing.lcm: no such file"},
      {{"--lcm-log", Path("text.lcm"), "--sim-camera"}, "text.lcm: not an LCM log"},
  };
  for (const auto& [arguments, message] : cases) {
    const test::CommandResult result = Run("calibrate", arguments);
    EXPECT_EQ(result.exit_code, 2) << message << ": " << result.out << result.err;
    EXPECT_NE(result.err.find(message), std::string::npos) << result.err;
  }
}

// ---- Strict input (issue 13): every case exits 2 naming the option, file or line ----

TEST_F(CalibrateCommandTest, AnOptionMissingItsValueDoesNotSwallowTheNextOne) {
  const std::string csv = WriteStations(GeneralPoses(6), "s.csv");
  const test::CommandResult swallowed = Run("calibrate", {csv, "--json", "--keep-outliers"});
  EXPECT_EQ(swallowed.exit_code, 2) << swallowed.out << swallowed.err;
  EXPECT_NE(swallowed.err.find("--json needs a value FILE, found the option '--keep-outliers'"),
            std::string::npos)
      << swallowed.err;
  EXPECT_FALSE(std::filesystem::exists("--keep-outliers"));
  // Control: with a value the same command runs.
  EXPECT_EQ(Run("calibrate", {csv, "--json", Path("out.json"), "--keep-outliers"}).exit_code, 0);
}

TEST_F(CalibrateCommandTest, OutOfRangeCountsAreUsageErrors) {
  const std::string csv = WriteStations(GeneralPoses(6), "s.csv");
  const struct {
    std::vector<std::string> arguments;
    std::string message;
  } cases[] = {
      {{"--method", "subset-mean", "--subsets", "0"}, "--subsets: '0' is outside 2..100000"},
      {{"--method", "subset-mean", "--subsets", "1"}, "--subsets: '1' is outside 2..100000"},
      {{"--subsets", "4294967326"}, "--subsets: '4294967326' is outside"},
      {{"--subset-size", "4294967299"}, "--subset-size: '4294967299' is outside 3..1000"},
      {{"--seed", "4294967296"}, "--seed: '4294967296' is outside 0..4294967295"},
      {{"--seed", "0x10"}, "--seed: '0x10' is not an integer"},
      {{"--method", "foo"},
       "--method: unknown method 'foo' (valid: eyeloop, linear, subset-mean, opencv-tsai"},
  };
  for (const auto& [options, message] : cases) {
    std::vector<std::string> arguments = {csv};
    arguments.insert(arguments.end(), options.begin(), options.end());
    const test::CommandResult result = Run("calibrate", arguments);
    EXPECT_EQ(result.exit_code, 2) << message << ": " << result.out << result.err;
    EXPECT_NE(result.err.find(message), std::string::npos) << result.err;
  }
  // Control: two subsets are enough to run.
  EXPECT_EQ(Run("calibrate", {csv, "--method", "subset-mean", "--subsets", "2"}).exit_code, 0);
}

TEST_F(CalibrateCommandTest, AHugeCoordinateIsNamedWithFileLineAndColumn) {
  const std::string csv = WriteStations(GeneralPoses(5), "s.csv");
  std::string text = test::ReadTextFile(csv);
  const size_t line_3 = text.find('\n', text.find('\n') + 1) + 1;
  text.replace(line_3, text.find(',', line_3) - line_3, "1e155");
  std::ofstream(Path("huge.csv")) << text;
  const test::CommandResult result = Run("calibrate", {Path("huge.csv")});
  EXPECT_EQ(result.exit_code, 2) << result.out << result.err;
  EXPECT_NE(result.err.find("huge.csv:3: column fMe_tx: 1e+155 m is beyond the bound"),
            std::string::npos)
      << result.err;
}

TEST_F(CalibrateCommandTest, AnImplausibleTimeOffsetRangeIsAUsageError) {
  std::ofstream(Path("text.lcm")) << "not a log\n";
  const test::CommandResult result =
      Run("calibrate", {"--lcm-log", Path("text.lcm"), "--sim-camera", "--estimate-time-offset",
                        "1e300"});
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find("--estimate-time-offset: the search range must be at most 1 s"),
            std::string::npos)
      << result.err;
  const test::CommandResult offset = Run(
      "calibrate", {"--lcm-log", Path("text.lcm"), "--sim-camera", "--time-offset", "1e300"});
  EXPECT_EQ(offset.exit_code, 2);
  EXPECT_NE(offset.err.find("--time-offset: '1e300' is outside [-1, 1] s"), std::string::npos)
      << offset.err;
  // Control: a plausible range passes the option checks and reaches the log.
  EXPECT_NE(Run("calibrate", {"--lcm-log", Path("text.lcm"), "--sim-camera",
                              "--estimate-time-offset", "0.1"})
                .err.find("text.lcm: not an LCM log"),
            std::string::npos);
}

TEST_F(CalibrateCommandTest, ANonUtf8FileNameStillGivesTheJsonReport) {
  test::SimLogOptions sim_options;
  sim_options.duration_s = 1.0;
  sim_options.peak_angular_velocity.setZero();
  const std::string log = Path("still\xE9.lcm");
  test::WriteSimLog(log, sim_options);
  const test::CommandResult result =
      Run("calibrate", {"--lcm-log", log, "--sim-camera", "--json", Path("out.json")});
  EXPECT_EQ(result.exit_code, 3) << result.out << result.err;  // a still robot: nothing determined
  const nlohmann::json json = ReadJson("out.json");
  EXPECT_EQ(json["log"]["file"], Path("still\xEF\xBF\xBD.lcm"));  // U+FFFD for the bad byte
}

TEST_F(CalibrateCommandTest, HelpExits0) {
  for (const std::string command : {"calibrate", "demo", "poses", "servo", "simrobot"}) {
    const test::CommandResult result = Run(command, {"--help"});
    EXPECT_EQ(result.exit_code, 0) << command;
    EXPECT_NE(result.out.find("usage: eyeloop " + command), std::string::npos) << result.out;
  }
}

}  // namespace
}  // namespace eyeloop
